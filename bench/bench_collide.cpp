#include "bench_collide.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numeric>
#include <thread>

#include <fmt/format.h>

#include "bench_inputs.h"
#include "bench_latency.h"
#include "collide_methods.h"
#include "markdown_table.h"
#include "paced_load.h"
#include "tangible/collision/contact_report.h"
#include "tangible/collision/pop_through_oracle.h"
#include "trajectories.h"

namespace tangible::bench {

namespace {

struct RunStats {
  double p50 = 0, p99 = 0, p999 = 0, max = 0;
  std::uint64_t ticks = 0, contact_ticks = 0, pop_throughs = 0;
  // Against the closest face (EmbreeRayCaster::behind_closest_face), judged after the run:
  std::uint64_t contact_in_front = 0;             // contact while the HIP is in front of its closest face
  std::uint64_t free_behind = 0;                  // no contact while the HIP is behind it
  std::vector<std::pair<double, TickWork>> work;  // ns and work of every tick (god-object and hybrid)
  double warm_p50 = 0, warm_p99 = 0;              // the warm-up's own time (warmed pacing)
  std::uint64_t woke_late = 0;                    // warmed pacing: ticks not warmed, the sleep ended past the deadline
  std::uint64_t skipped = 0;                      // warmed pacing: ticks not warmed, WarmGate said it would not fit
  std::uint64_t overran = 0;                      // warmed pacing: warm-ups that ran past the deadline
};

enum class Pacing { kBackToBack, kPaced, kPacedWarmed };
const char* to_string(Pacing p) {
  return p == Pacing::kBackToBack ? "back to back" : p == Pacing::kPaced ? "paced 1 kHz" : "paced, warmed";
}

// kPacedWarmed waits as the servo loop does (ServoConfig::spin_ns before each deadline it
// stops sleeping and spins) and warms the method there at the HIP extrapolated from the last
// two. In every pacing the clock starts when the wait returns: at the deadline, or later when
// the sleep (or, warmed, a warm-up) ran past it; that lateness is not in the tick's time.
RunStats run(CollisionMethod& method, const PopThroughOracle& oracle, const EmbreeRayCaster& judge,
             const std::vector<Vec3f>& hips, std::size_t ticks, Pacing pacing, std::int64_t spin_ns) {
  const bool paced = pacing != Pacing::kBackToBack;
  RunStats stats;
  std::vector<double> ns;
  ns.reserve(ticks);
  std::vector<char> contact;  // per tick, for the judge after the timed loop
  contact.reserve(ticks);
  stats.work.reserve(ticks);
  method.reset(hips[0]);
  Vec3f last_proxy = hips[0];
  MemoryStreamer streamer(paced);
  MillisecondTicks clock;
  std::vector<double> warm_ns;
  warm_ns.reserve(ticks);
  for (std::size_t i = 1; i < std::min(ticks, hips.size()); ++i) {
    if (pacing == Pacing::kPaced) clock.wait_next();
    if (pacing == Pacing::kPacedWarmed) {
      // As the loop: no warm-up before it has two positions.
      const Vec3f predicted = i >= 2 ? Vec3f(2 * hips[i - 1] - hips[i - 2]) : hips[i - 1];
      const std::int64_t warm = clock.wait_next_spinning(spin_ns, [&] {
        if (i >= 2) method.warm(predicted);
      });
      if (warm >= 0) warm_ns.push_back(double(warm));
    }
    const auto t0 = std::chrono::steady_clock::now();
    const MethodTick t = method.tick(hips[i]);
    const auto t1 = std::chrono::steady_clock::now();
    ns.push_back(double(std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count()));
    if (t.work.path >= 0) stats.work.emplace_back(ns.back(), t.work);
    stats.contact_ticks += t.contact ? 1 : 0;
    contact.push_back(t.contact ? 1 : 0);
    if (oracle.passes_through(last_proxy, hips[i], t.contact, t.proxy)) ++stats.pop_throughs;
    last_proxy = t.proxy;
  }
  for (std::size_t i = 0; i < contact.size(); ++i) {
    const bool behind = judge.behind_closest_face(hips[i + 1]);
    stats.contact_in_front += contact[i] && !behind ? 1 : 0;
    stats.free_behind += !contact[i] && behind ? 1 : 0;
  }
  std::sort(ns.begin(), ns.end());
  std::sort(warm_ns.begin(), warm_ns.end());
  stats.warm_p50 = percentile(warm_ns, 0.5);
  stats.warm_p99 = percentile(warm_ns, 0.99);
  stats.woke_late = clock.woke_late();
  stats.skipped = clock.skipped();
  stats.overran = clock.overran();
  stats.ticks = ns.size();
  stats.p50 = percentile(ns, 0.5);
  stats.p99 = percentile(ns, 0.99);
  stats.p999 = percentile(ns, 0.999);
  stats.max = ns.empty() ? 0 : ns.back();
  return stats;
}

// The ticks of one run by detector path: share, time, and the work behind it. `prefix`: the
// run's method, faces, pacing and trajectory cells.
void add_breakdown_rows(MarkdownTable& table, const std::vector<std::string>& prefix, const RunStats& stats) {
  for (int path = 0; path <= static_cast<int>(DetectPath::kInvalidInput); ++path) {
    std::vector<double> ns;
    double iterations = 0, cells = 0, tests = 0;
    for (const auto& [t, w] : stats.work) {
      if (w.path != path) continue;
      ns.push_back(t);
      iterations += w.iterations;
      cells += w.cells;
      tests += w.tests;
    }
    if (ns.empty()) continue;
    std::sort(ns.begin(), ns.end());
    const double n = double(ns.size());
    std::vector<std::string> row = prefix;
    for (std::string cell :
         {std::string(to_string(static_cast<DetectPath>(path))),
          fmt::format("{:.1f}", 100.0 * n / double(stats.work.size())), fmt::format("{:.0f}", percentile(ns, 0.5)),
          fmt::format("{:.0f}", percentile(ns, 0.99)), fmt::format("{:.1f}", iterations / n),
          fmt::format("{:.1f}", cells / n), fmt::format("{:.1f}", tests / n)})
      row.push_back(std::move(cell));
    table.add_row(std::move(row));
  }
}

// The slowest 0.1 % of one run's ticks (at least one): what its p99.9 and maximum are made of.
// Ticks with little work among them are the machine (an empty tick's tail), not the detector.
void add_slowest_row(MarkdownTable& table, const std::vector<std::string>& prefix, const RunStats& stats) {
  std::vector<std::size_t> order(stats.work.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  const std::size_t n = std::max<std::size_t>(1, order.size() / 1000);
  std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(n), order.end(),
                    [&](std::size_t a, std::size_t b) { return stats.work[a].first > stats.work[b].first; });
  std::array<int, static_cast<int>(DetectPath::kInvalidInput) + 1> paths{};
  double iterations = 0, cells = 0, tests = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const TickWork& w = stats.work[order[k]].second;
    if (w.path >= 0 && w.path < static_cast<int>(paths.size())) ++paths[static_cast<std::size_t>(w.path)];
    iterations += w.iterations;
    cells += w.cells;
    tests += w.tests;
  }
  std::string mix;
  for (std::size_t path = 0; path < paths.size(); ++path)
    if (paths[path] > 0)
      mix += fmt::format("{}{} {}", mix.empty() ? "" : ", ", to_string(static_cast<DetectPath>(path)), paths[path]);
  const double slow = double(n);
  std::vector<std::string> row = prefix;
  for (std::string cell : {fmt::format("{}", n), fmt::format("{:.0f}", stats.work[order[n - 1]].first), mix,
                           fmt::format("{:.1f}", iterations / slow), fmt::format("{:.1f}", cells / slow),
                           fmt::format("{:.1f}", tests / slow)})
    row.push_back(std::move(cell));
  table.add_row(std::move(row));
}

// One god-object row of the run, for the targets table.
struct GodRow {
  std::string method;
  std::uint32_t faces = 0;
  Pacing pacing = Pacing::kBackToBack;
  std::string trajectory;
  double p50 = 0, max = 0;
  std::uint64_t pop_throughs = 0;
};

// The god-object's targets, judged on this run's rows: p50 against the same step on Embree's
// queries (5x on slow slides, 2x on fast slides and strikes), its largest over smallest mesh
// p50 (at most 1.5x), the worst tick back to back on the largest mesh (under 200 us), and no
// pop-through.
std::string god_object_targets(const std::vector<GodRow>& rows) {
  if (rows.empty()) return {};
  const auto find = [&](const std::string& method, std::uint32_t faces, Pacing pacing,
                        const std::string& t) -> const GodRow* {
    for (const GodRow& r : rows)
      if (r.method == method && r.faces == faces && r.pacing == pacing && r.trajectory == t) return &r;
    return nullptr;
  };
  std::uint32_t smallest = ~0u, largest = 0;
  for (const GodRow& r : rows) {
    smallest = std::min(smallest, r.faces);
    largest = std::max(largest, r.faces);
  }
  MarkdownTable ratios({{"pacing"},
                        {"trajectory"},
                        {"faces", Align::kRight},
                        {"god-object p50 ns", Align::kRight},
                        {"on Embree p50 ns", Align::kRight},
                        {"Embree / grid", Align::kRight},
                        {"met"}});
  MarkdownTable scaling({{"pacing"}, {"trajectory"}, {"faces"}, {"p50 ratio", Align::kRight}, {"met"}});
  MarkdownTable worst({{"back to back"}, {"faces", Align::kRight}, {"max ns", Align::kRight}, {"met"}});
  std::uint64_t pops = 0;
  for (const GodRow& r : rows) pops += r.method == "god-object" ? r.pop_throughs : 0;
  for (Pacing pacing : {Pacing::kBackToBack, Pacing::kPaced, Pacing::kPacedWarmed})
    for (const char* t : {"slide-slow", "slide-fast", "strikes"}) {
      const double goal = std::string(t) == "slide-slow" ? 5.0 : 2.0;
      for (const GodRow& r : rows) {
        if (r.method != "god-object" || r.pacing != pacing || r.trajectory != t) continue;
        const GodRow* e = find("god-object-embree", r.faces, pacing, t);
        if (e == nullptr || !(r.p50 > 0)) continue;
        const double ratio = e->p50 / r.p50;
        ratios.add_row({to_string(pacing), t, fmt::format("{}", r.faces), fmt::format("{:.0f}", r.p50),
                        fmt::format("{:.0f}", e->p50), fmt::format("{:.2f}x", ratio),
                        ratio >= goal ? "met" : "not met"});
      }
      const GodRow* lo = find("god-object", smallest, pacing, t);
      const GodRow* hi = find("god-object", largest, pacing, t);
      if (lo != nullptr && hi != nullptr && lo->p50 > 0 && largest != smallest)
        scaling.add_row({to_string(pacing), t, fmt::format("{} / {}", largest, smallest),
                         fmt::format("{:.2f}x", hi->p50 / lo->p50), hi->p50 / lo->p50 <= 1.5 ? "met" : "not met"});
      if (pacing == Pacing::kBackToBack && hi != nullptr)
        worst.add_row(
            {t, fmt::format("{}", largest), fmt::format("{:.0f}", hi->max), hi->max < 200e3 ? "met" : "not met"});
    }
  std::string out =
      "\nThe god-object's targets in this run: p50 of the same step on Embree's queries over the grid's (goal: 5x on "
      "slide-slow, 2x on slide-fast and strikes), the grid's p50 on the largest mesh over the smallest (goal: at most "
      "1.5x), the worst tick back to back on the largest mesh (goal: under 200 us), pop-throughs by the path rule "
      "(goal: 0):\n\n" +
      ratios.str();
  if (!scaling.empty()) out += "\n" + scaling.str();
  if (!worst.empty()) out += "\n" + worst.str();
  out += fmt::format("\nGod-object pop-throughs in all rows: {} ({}).\n", pops, pops == 0 ? "met" : "NOT MET");
  return out;
}

// `text` as one word for /bin/sh (std::system): in single quotes, each ' as '\''.
std::string shell_quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// `text` as a gnuplot string constant: in single quotes, each ' doubled.
std::string gnuplot_quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

}  // namespace

int run_collide_benchmark(const CollideBenchOptions& options) {
  namespace fs = std::filesystem;
  Expected<TriangleMesh> base = read_ply(options.base_mesh);
  if (!base) {
    std::cerr << "tangible-bench: " << base.error().message() << "\n";
    return 2;
  }
  // The plot's script is a file of the source tree (bench/collide_plot.gp): found before the
  // run, not after it.
  if (std::error_code ec; options.plot && !fs::is_regular_file(options.plot_script, ec)) {
    std::cerr << "tangible-bench: the gnuplot script " << options.plot_script
              << " is missing (give it with --plot-script, or skip the plot with --no-plot)\n";
    return 2;
  }
  fs::create_directories(options.out_dir);
  std::ofstream dat(fs::path(options.out_dir) / "collide.dat");
  dat << "# method faces pacing trajectory p50_ns p99_ns p999_ns max_ns pop_throughs\n";
  std::cout << fmt::format(
      "# collide benchmark: base {}, {} ticks back to back and {} paced at 1 kHz per trajectory; models {}\n\n",
      options.base_mesh, options.ticks_back_to_back, options.ticks_paced,
      options.huge_pages ? "copied onto huge pages" : "mapped from their caches");
  const auto right = [](const char* header) { return Column{header, Align::kRight}; };
  // Printed row by row as the runs end.
  const MarkdownTable runs({{"method"},
                            right("faces"),
                            {"pacing"},
                            {"trajectory"},
                            right("speed mm/tick"),
                            right("speed edges/tick"),
                            right("ticks"),
                            right("contact %"),
                            right("p50 ns"),
                            right("p99 ns"),
                            right("p99.9 ns"),
                            right("max ns"),
                            right("pop-throughs"),
                            right("contact, HIP in front"),
                            right("free, HIP behind")});
  runs.print_header(std::cout);
  MarkdownTable setup({right("faces"), right("built in ms"), {"what"}, right("model MiB"), right("MiB on huge pages")});
  MarkdownTable cold_rows({right("faces"), right("buffer MiB"), right("back to back p50 ns"), right("paced p50 ns"),
                           right("paced p90 ns"), right("warmed p50 ns")});
  MarkdownTable in_cold_loads(
      {{"method"}, right("faces"), {"trajectory"}, right("paced p50 ns"), right("in cold loads")});
  MarkdownTable warm_rows({{"method"},
                           right("faces"),
                           {"trajectory"},
                           right("tick p50 ns"),
                           right("warm-up p50 ns"),
                           right("warm-up p99 ns"),
                           right("woke past the deadline"),
                           right("skipped, no time"),
                           right("warm-up past the deadline")});
  MarkdownTable breakdown({{"method"},
                           right("faces"),
                           {"pacing"},
                           {"trajectory"},
                           {"path"},
                           right("% of ticks"),
                           right("p50 ns"),
                           right("p99 ns"),
                           right("iterations"),
                           right("leaves"),
                           right("tests")});
  MarkdownTable slowest({{"method"},
                         right("faces"),
                         {"pacing"},
                         {"trajectory"},
                         right("ticks"),
                         right("from ns"),
                         {"paths"},
                         right("iterations"),
                         right("leaves"),
                         right("tests")});
  std::vector<GodRow> god_rows;
  for (double millions : options.sizes_millions) {
    Expected<HapticModel> model = benchmark_model(*base, millions, options.work_dir,
                                                  options.huge_pages ? CacheMemory::kHugePages : CacheMemory::kMapped);
    if (!model) {
      std::cerr << "tangible-bench: " << model.error().message() << "\n";
      return 2;
    }
    const std::uint32_t faces = model->mesh.face_count();
    TrajectoryOptions topt;
    topt.mm_per_world_unit = touch_scale_mm_per_unit(model->mesh);
    topt.ticks = std::max(options.ticks_back_to_back, options.ticks_paced) + 1;
    const EmbreeRayCaster caster(*model);
    const std::vector<Trajectory> trajectories = make_trajectories(*model, caster, topt);
    const PopThroughOracle oracle(model->mesh);
    std::vector<std::unique_ptr<CollisionMethod>> methods;
    methods.push_back(make_empty_tick_method());
    const auto built_at = std::chrono::steady_clock::now();
    methods.push_back(make_god_object_method(*model));
    const double built_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - built_at).count();
    methods.push_back(make_god_object_embree_method(*model));
    methods.push_back(make_hybrid_method(*model));
    // A loaded cache's arrays lie in one block, from the positions (its first section) to the
    // grid's sub-cell offsets (its last).
    const auto* first = reinterpret_cast<const std::byte*>(model->mesh.arrays().positions.data());
    const std::span<const std::uint32_t> last_array = model->grid.arrays().sub_offsets;
    const auto* last = reinterpret_cast<const std::byte*>(last_array.data() + last_array.size());
    const bool one_block = first < last && std::uint64_t(last - first) <= 2 * model->report.bytes_total;
    setup.add_row({fmt::format("{}", faces), fmt::format("{:.0f}", built_ms), "god-object: clear blocks",
                   fmt::format("{:.0f}", double(model->report.bytes_total) / (1 << 20)),
                   one_block ? fmt::format("{:.0f}", huge_mib_in(first, last)) : std::string("-")});
    if (millions <= options.brute_force_max_millions) methods.push_back(make_brute_force_method(*model));
    methods.push_back(make_embree_method(*model));
    if (millions <= options.grid_scan_max_millions)
      methods.push_back(
          make_grid_scan_method(*model, static_cast<float>(topt.fast_mm_per_tick / topt.mm_per_world_unit)));
    const double edge_mm = model->mesh.median_edge_length() * topt.mm_per_world_unit;
    // This machine's cold load over as many bytes as the model holds, in the same run: the
    // paced rows below divided by it.
    ColdLoadCost cold;
    if (options.paced) {
      LatencyBenchOptions lo;
      lo.paced_chains = 1000;
      lo.back_to_back_chains = 50;
      const std::size_t bytes = model->mesh.bytes() + model->grid.bytes();
      cold = measure_cold_load(bytes, false, lo);
      cold_rows.add_row({fmt::format("{}", faces), fmt::format("{:.0f}", double(bytes) / (1 << 20)),
                         fmt::format("{:.0f}", cold.back_to_back_p50), fmt::format("{:.0f}", cold.paced_p50),
                         fmt::format("{:.0f}", cold.paced_p90), fmt::format("{:.0f}", cold.warmed_p50)});
    }
    for (Pacing pacing : {Pacing::kBackToBack, Pacing::kPaced, Pacing::kPacedWarmed}) {
      const bool paced = pacing != Pacing::kBackToBack;
      if (paced && !options.paced) continue;
      if (pacing == Pacing::kPacedWarmed && options.warm_spin_us <= 0) continue;
      const char* dat_pacing = pacing == Pacing::kBackToBack ? "b2b" : pacing == Pacing::kPaced ? "paced" : "warmed";
      for (auto& method : methods) {
        const std::string name = method->name();
        const bool brute = name == "brute-force";
        const bool empty = name == "empty-tick";  // its times only: it reports no contact
        // Brute force and the grid scan take longer than the spin: not run warmed.
        if (pacing == Pacing::kPacedWarmed && (brute || name == "grid-scan")) continue;
        for (const Trajectory& t : trajectories) {
          if (t.hip.size() < 2) continue;
          const std::size_t ticks = (paced ? options.ticks_paced : options.ticks_back_to_back) / (brute ? 10 : 1);
          const RunStats s = run(*method, oracle, caster, t.hip, ticks + 1, pacing,
                                 static_cast<std::int64_t>(options.warm_spin_us * 1000.0));
          const auto count = [&](auto n) { return empty ? std::string("-") : fmt::format("{}", n); };
          const auto ns0 = [](double v) { return fmt::format("{:.0f}", v); };
          runs.print_row(std::cout, {name, fmt::format("{}", faces), to_string(pacing), t.name,
                                     fmt::format("{:.2f}", t.speed_mm_per_tick),
                                     fmt::format("{:.1f}", t.speed_mm_per_tick / edge_mm), fmt::format("{}", s.ticks),
                                     count(fmt::format("{:.0f}", 100.0 * double(s.contact_ticks) /
                                                                     double(std::max<std::uint64_t>(1, s.ticks)))),
                                     ns0(s.p50), ns0(s.p99), ns0(s.p999), ns0(s.max), count(s.pop_throughs),
                                     count(s.contact_in_front), count(s.free_behind)});
          std::cout.flush();
          if (pacing == Pacing::kPaced && cold.paced_p50 > 0)
            in_cold_loads.add_row(
                {name, fmt::format("{}", faces), t.name, ns0(s.p50), fmt::format("{:.1f}", s.p50 / cold.paced_p50)});
          if (pacing == Pacing::kPacedWarmed)
            warm_rows.add_row({name, fmt::format("{}", faces), t.name, ns0(s.p50), ns0(s.warm_p50), ns0(s.warm_p99),
                               fmt::format("{}", s.woke_late), fmt::format("{}", s.skipped),
                               fmt::format("{}", s.overran)});
          if (!s.work.empty()) {
            const std::vector<std::string> prefix = {name, fmt::format("{}", faces), to_string(pacing), t.name};
            add_breakdown_rows(breakdown, prefix, s);
            add_slowest_row(slowest, prefix, s);
          }
          if (name == "god-object" || name == "god-object-embree")
            god_rows.push_back({name, faces, pacing, t.name, s.p50, s.max, s.pop_throughs});
          dat << fmt::format("{} {} {} {} {:.0f} {:.0f} {:.0f} {:.0f} {}\n", name, faces, dat_pacing, t.name, s.p50,
                             s.p99, s.p999, s.max, s.pop_throughs);
        }
      }
    }
  }
  dat.close();
  std::cout << god_object_targets(god_rows);
  std::cout << "\nTimes are per tick (collision query plus proxy update), steady_clock around the call. Paced: one "
               "tick per 1 ms deadline while another thread streams through 512 MB. speed edges/tick: the speed in "
               "median edge lengths of that mesh. contact, HIP in front / free, HIP behind: ticks whose contact flag "
               "disagrees with the side of the mesh's closest face the HIP lies on (Embree's rtcPointQuery, judged "
               "after the run; a rough judge on an open, rough mesh, and the rule the baselines' proxy keeps "
               "contact by). empty-tick: a method that does nothing, timed the same way: the floor the clock, the "
               "call and the machine put under every row.\n";
  std::cout << "\nThe god-object's start-up per mesh (its constructor: the clear blocks, on top of the loaded "
               "model), and the model's memory (huge pages: what the kernel "
               "gave the mapping that holds the model's arrays, from /proc/self/smaps):\n\n"
            << setup;
  if (!cold_rows.empty())
    std::cout << "\nThis machine's cold load (tangible-bench latency, in this run): ns per load of a chain of "
                 "dependent loads at random over a buffer of the model's size, 4 KiB pages, paced as the rows "
                 "above (warmed: the chain walked first in the spin 100 us before the deadline, then timed from "
                 "it):\n\n"
              << cold_rows
              << "\nThe paced p50 of each row in those loads: about how many cold loads the tick waited for one "
                 "after another (a figure that carries over to another machine where the times do not):\n\n"
              << in_cold_loads;
  if (!warm_rows.empty())
    std::cout << fmt::format(
                     "\nThe warmed rows' warm-up (paced, warmed: as the servo loop waits, the last {:.0f} us before "
                     "each deadline spinning instead of asleep, and in that spin a tick at the HIP extrapolated from "
                     "the last two, its result thrown away; the tick is timed from the end of the wait as in the other "
                     "rows): its own time, the ticks not warmed because the sleep itself ended past the deadline or "
                     "WarmGate judged that a warm-up would not fit, and the warm-ups that ran past it (their "
                     "tick started late by the overrun, which its time does not count):\n\n",
                     options.warm_spin_us)
              << warm_rows;
  if (!breakdown.empty())
    std::cout << "\nThe ticks of the god-object and the hybrid detector by path (contact_report.h, DetectPath), with "
                 "the mean work per tick: iterations (the god-object's sub-steps, the hybrid detector's Algorithm 1 "
                 "passes), grid leaves walked and segment-triangle tests.\n\n"
              << breakdown;
  if (!slowest.empty())
    std::cout << "\nThe slowest 0.1 % of ticks per run of the same two (at least one; what p99.9 and max are made "
                 "of): how many, the fastest of them, their paths and their mean work as above. A slow tick with "
                 "little work is the machine (compare empty-tick's p99.9), not the detector.\n\n"
              << slowest;
  if (options.plot) {
    const fs::path gp(options.plot_script);
    const std::string data = (fs::path(options.out_dir) / "collide.dat").string();
    const std::string png = (fs::path(options.out_dir) / "collide.png").string();
    // The script gets the data and the image on the command line.
    const std::string command = "gnuplot -e " +
                                shell_quoted("dat=" + gnuplot_quoted(data) + "; out=" + gnuplot_quoted(png)) + " " +
                                shell_quoted(gp.string());
    const int rc = std::system(command.c_str());
    if (rc != 0) std::cerr << "tangible-bench: gnuplot failed (is gnuplot-nox installed?)\n";
  }
  return 0;
}

}  // namespace tangible::bench
