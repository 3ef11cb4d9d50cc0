#include "bench_stress.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "bench_inputs.h"
#include "markdown_table.h"
#include "tangible/collision/contact_detector.h"
#include "tangible/collision/pop_through_oracle.h"
#include "tangible/haptics/force_model.h"
#include "tangible/io/mesh_file.h"
#include "tangible/prep/haptic_model.h"
#include "tangible/sample/make_sample.h"
#include "trajectories.h"

namespace tangible::bench {

namespace {

struct PopRecord {
  std::string kind;
  std::uint64_t tick = 0;
  PopThroughCheck check;
  ContactReport report;
};

// The largest proxy step of a run, against the bound 1.5 x HIP step + 0.05 median edge.
struct ProxyStepRecord {
  std::uint64_t tick = 0;
  double hip_edges = 0, proxy_edges = 0, depth_edges = 0;
  std::string edges_before, edges_after;  // the edge classes of the faces before and after
  DetectPath path = DetectPath::kFree;
  std::string kind;
};

struct KindStats {
  std::string kind;
  std::uint64_t ticks = 0, contact_ticks = 0, pop_throughs = 0, nan_forces = 0, both_contact = 0, within_bound = 0;
  double max_hip_mm_per_tick = 0, max_depth_mm = 0;
  std::vector<double> ns;
  double within_percent() const {
    return both_contact > 0 ? 100.0 * static_cast<double>(within_bound) / static_cast<double>(both_contact) : 100.0;
  }
};

// Over the ticks in contact on both sides (all kinds of one mesh and preset together).
struct SlideStats {
  std::vector<float> proxy_edges, hip_edges, spring_ratio, turn_deg_per_mm;
  double max_unlimited_step_N = 0;
  ProxyStepRecord worst;
};

template <typename T>
T percentile(const std::vector<T>& sorted, double q) {
  if (sorted.empty()) return 0;
  return sorted[std::min(sorted.size() - 1, static_cast<std::size_t>(q * static_cast<double>(sorted.size())))];
}

// The EdgeFlag classes of a face's three edges, e.g. "convex+boundary"; "smooth" when none is set.
std::string edge_classes(const HapticMesh& m, PrimitiveRef p) {
  if (p.kind != PrimitiveKind::kFace || p.id >= m.face_count()) return to_string(p.kind);
  std::uint8_t flags = 0;
  for (std::uint32_t i = 0; i < 3; ++i) flags |= m.edge_flags(m.face_edge(p.id, i));
  std::string out;
  const std::pair<std::uint8_t, const char*> names[] = {{kEdgeBoundary, "boundary"},
                                                        {kEdgeNonManifold, "non-manifold"},
                                                        {kEdgeConvex, "convex"},
                                                        {kEdgeConcave, "concave"},
                                                        {kEdgeInconsistent, "inconsistent"}};
  for (const auto& [bit, name] : names)
    if (flags & bit) out += (out.empty() ? "" : "+") + std::string(name);
  return out.empty() ? "smooth" : out;
}

// Two faces on a smooth part: the same face, or normals within 10 degrees.
bool smooth_between(const HapticMesh& m, PrimitiveRef a, PrimitiveRef b) {
  if (a.kind != PrimitiveKind::kFace || b.kind != PrimitiveKind::kFace) return false;
  return a.id == b.id || m.face_normal(a.id).dot(m.face_normal(b.id)) > std::cos(10.0f * 3.14159265f / 180.0f);
}

// One trajectory through the detector and the force model as ServoWorld uses them (a preset at
// the device scale, 1 ms ticks), every tick judged by the oracle's path rule.
KindStats run_one(const HapticModel& model, const PopThroughOracle& oracle, const Trajectory& t,
                  const ForceParams& params, double sliding_mm, SlideStats& slide, std::vector<PopRecord>& pops) {
  KindStats s;
  s.kind = t.name;
  s.ns.reserve(t.hip.size());
  const HapticMesh& mesh = model.mesh;
  ContactDetector detector(mesh, model.grid, params.collision());
  ForceModel force(mesh, params);
  detector.reset(t.hip.front());
  const double scale = params.mm_per_world_unit;
  const double edge = static_cast<double>(mesh.median_edge_length());
  const double k = params.stiffness_N_per_mm;
  Vec3f last_proxy = t.hip.front(), last_hip = t.hip.front(), last_unlimited = Vec3f::Zero();
  bool last_contact = false;
  ContactReport last_report;
  for (std::size_t i = 1; i < t.hip.size(); ++i) {
    const Vec3f& hip = t.hip[i];
    const auto t0 = std::chrono::steady_clock::now();
    const ContactReport report = detector.detect(hip);
    const ForceSample fs = force.compute(report, 1e-3f);
    const auto t1 = std::chrono::steady_clock::now();
    s.ns.push_back(static_cast<double>(std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count()));
    ++s.ticks;
    s.contact_ticks += report.contact ? 1 : 0;
    if (report.contact) s.max_depth_mm = std::max(s.max_depth_mm, static_cast<double>(report.depth) * scale);
    const PopThroughCheck check = oracle.check_path(last_proxy, hip, report.contact, report.proxy);
    if (check.verdict != PopThrough::kNone) {
      ++s.pop_throughs;
      if (pops.size() < 20) pops.push_back({t.name, i, check, report});
    }
    if (fs.invalid || !fs.force_N.allFinite()) ++s.nan_forces;
    const double hip_world = static_cast<double>((hip - last_hip).norm());
    const double hip_mm = hip_world * scale;
    s.max_hip_mm_per_tick = std::max(s.max_hip_mm_per_tick, hip_mm);
    if (report.contact && last_contact) {
      const double proxy_world = static_cast<double>((report.proxy - last_proxy).norm());
      ++s.both_contact;
      if (proxy_world <= 1.5 * hip_world + 0.05 * edge) ++s.within_bound;
      slide.proxy_edges.push_back(static_cast<float>(proxy_world / edge));
      slide.hip_edges.push_back(static_cast<float>(hip_world / edge));
      const Vec3f unlimited = fs.unlimited_force_N.allFinite() ? fs.unlimited_force_N : Vec3f::Zero();
      const double spring_step = static_cast<double>((unlimited - last_unlimited).norm());
      if (hip_world > 1e-3 * edge) {
        slide.spring_ratio.push_back(static_cast<float>(spring_step / (k * hip_mm)));
        const double a = static_cast<double>(last_unlimited.norm()), b = static_cast<double>(unlimited.norm());
        if (a > 0 && b > 0 && smooth_between(mesh, last_report.primitive, report.primitive)) {
          const double cosine = static_cast<double>(last_unlimited.dot(unlimited)) / (a * b);
          slide.turn_deg_per_mm.push_back(
              static_cast<float>(std::acos(std::clamp(cosine, -1.0, 1.0)) * 180 / 3.14159265358979 / hip_mm));
        }
      }
      if (hip_mm < sliding_mm) slide.max_unlimited_step_N = std::max(slide.max_unlimited_step_N, spring_step);
      const double excess = proxy_world - 1.5 * hip_world;
      const double worst_excess = (slide.worst.proxy_edges - 1.5 * slide.worst.hip_edges) * edge;
      if (slide.worst.kind.empty() || excess > worst_excess)
        slide.worst = {i,
                       hip_world / edge,
                       proxy_world / edge,
                       static_cast<double>(report.depth) / edge,
                       edge_classes(mesh, last_report.primitive),
                       edge_classes(mesh, report.primitive),
                       report.path,
                       t.name};
    }
    last_proxy = report.proxy;
    last_hip = hip;
    last_unlimited = fs.unlimited_force_N.allFinite() ? fs.unlimited_force_N : Vec3f::Zero();
    last_contact = report.contact;
    last_report = report;
  }
  std::sort(s.ns.begin(), s.ns.end());
  return s;
}

// A size such as "5M": the monstree mesh subdivided to that many million faces (bench_inputs.h).
std::optional<double> millions_of(const std::string& which) {
  if (which.size() < 2 || which.back() != 'M') return std::nullopt;
  try {
    std::size_t used = 0;
    const double m = std::stod(which.substr(0, which.size() - 1), &used);
    if (used + 1 == which.size() && m > 0 && m <= 100) return m;
  } catch (const std::exception&) {}
  return std::nullopt;
}

// The mesh's preprocessed model, as `tangible prep` makes it (default options).
std::optional<HapticModel> stress_model(const std::string& which, const StressBenchOptions& o, std::string& label) {
  if (which == "monstree" || millions_of(which)) {
    if (!std::filesystem::exists(o.monstree_path)) {
      std::cout << fmt::format("monstree: skipped, {} is absent\n", o.monstree_path);
      return std::nullopt;
    }
    Expected<TriangleMesh> raw = read_mesh(o.monstree_path);
    if (!raw) {
      std::cerr << "tangible-bench: " << raw.error().message() << "\n";
      return std::nullopt;
    }
    if (const std::optional<double> millions = millions_of(which)) {
      Expected<HapticModel> model = benchmark_model(*raw, *millions, o.work_dir);
      if (!model) {
        std::cerr << "tangible-bench: " << model.error().message() << "\n";
        return std::nullopt;
      }
      label = "monstree " + which;
      return std::move(*model);
    }
    label = "monstree";
    return preprocess(*raw, PrepOptions{});
  }
  SampleOptions so;
  so.triangles = o.sample_triangles;
  so.seed = o.seed;
  const SampleScene scene = make_sample_scene(so);  // the mesh only: no photos are rendered
  label = "sample";
  return preprocess(scene.mesh, PrepOptions{});
}

}  // namespace

int run_stress_benchmark(const StressBenchOptions& options) {
  int exit_code = 0;
  std::cout << fmt::format(
      "# pop-through stress: {} ticks per mesh and preset, seed {}, ContactDetector + ForceModel as the servo loop "
      "runs them (1 ms ticks), every tick judged by PopThroughOracle::check_path (the proxy's path enters no face "
      "from its front and ends behind it); presets: {}\n\n",
      options.ticks, options.seed, fmt::join(options.presets, ", "));
  const auto right = [](const char* header) { return Column{header, Align::kRight}; };
  MarkdownTable rows({{"mesh"},
                      {"preset"},
                      {"trajectory"},
                      right("ticks"),
                      right("contact ticks"),
                      right("pop-throughs"),
                      right("NaN forces"),
                      right("max HIP mm/tick"),
                      right("max depth mm"),
                      right("proxy steps within bound %"),
                      right("p50 ns"),
                      right("p99 ns")});
  MarkdownTable slide_rows({{"mesh"},
                            {"preset"},
                            right("ticks"),
                            right("within bound %"),
                            right("proxy step p50 / p99 / p99.9 / max"),
                            right("HIP step p50 / p99.9"),
                            right("spring step / (k HIP step) p99 / p99.9"),
                            right("max spring step sliding N"),
                            right("turn deg/mm p50 / p99")});
  std::vector<std::string> worst, targets;
  std::vector<PopRecord> pops;
  for (const std::string& name : options.presets) {
    ForceParams probe;
    if (!ForceParams::from_name(name, probe)) {
      std::cerr << "tangible-bench: --presets takes god-object, smooth and paper, not " << name << "\n";
      return 2;
    }
  }
  for (const std::string& which : options.meshes) {
    if (which != "monstree" && which != "sample" && !millions_of(which)) {
      std::cerr << "tangible-bench: --meshes takes monstree, sample and sizes such as 5M, not " << which << "\n";
      return 2;
    }
    std::string label;
    const auto m0 = std::chrono::steady_clock::now();
    std::optional<HapticModel> model = stress_model(which, options, label);
    if (!model) {
      if (which != "sample" && !std::filesystem::exists(options.monstree_path)) continue;
      return 2;
    }
    const double prep_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - m0).count();
    const HapticMesh& mesh = model->mesh;
    const double scale = options.device_box_mm / static_cast<double>((mesh.bbox_max() - mesh.bbox_min()).norm());
    StressTrajectoryOptions topt;
    topt.mm_per_world_unit = scale;
    topt.seed = options.seed;
    const PopThroughOracle oracle(mesh);
    topt.enters_surface = [&](const Vec3f& from, const Vec3f& to) {
      return oracle.first_front_crossing(from, to) != kInvalidId;
    };
    std::vector<Trajectory> trajectories;
    {
      // Ticks shared out between the kinds this mesh has (8, or fewer without rims or ridges).
      topt.ticks = 1;
      const std::size_t kinds = make_stress_trajectories(mesh, topt).size();
      topt.ticks = static_cast<std::uint32_t>((options.ticks + kinds - 1) / kinds + 1);
      trajectories = make_stress_trajectories(mesh, topt);
    }
    std::cout << fmt::format(
        "{}: {} faces, {} boundary edges, median edge {:.3f} mm at {:.1f} mm per world unit; made and preprocessed "
        "in {:.1f} s\n",
        label, mesh.face_count(), model->report.topology.boundary_edges,
        static_cast<double>(mesh.median_edge_length()) * scale, scale, prep_s);
    std::cout.flush();
    for (const std::string& preset : options.presets) {
      ForceParams params;
      (void)ForceParams::from_name(preset, params);
      params.mm_per_world_unit = static_cast<float>(scale);
      KindStats total;
      SlideStats slide;
      std::vector<double> all_ns;
      for (const Trajectory& t : trajectories) {
        const std::size_t before = pops.size();
        const KindStats s = run_one(*model, oracle, t, params, options.sliding_mm_per_tick, slide, pops);
        for (std::size_t i = before; i < pops.size(); ++i) pops[i].kind = label + " " + preset + " " + pops[i].kind;
        std::vector<std::string> row = {label,
                                        preset,
                                        s.kind,
                                        fmt::format("{}", s.ticks),
                                        fmt::format("{}", s.contact_ticks),
                                        fmt::format("{}", s.pop_throughs),
                                        fmt::format("{}", s.nan_forces),
                                        fmt::format("{:.1f}", s.max_hip_mm_per_tick),
                                        fmt::format("{:.1f}", s.max_depth_mm),
                                        fmt::format("{:.2f}", s.within_percent()),
                                        fmt::format("{:.0f}", percentile(s.ns, 0.5)),
                                        fmt::format("{:.0f}", percentile(s.ns, 0.99))};
        rows.print_row(std::cerr, row);  // progress
        rows.add_row(std::move(row));
        total.ticks += s.ticks;
        total.contact_ticks += s.contact_ticks;
        total.pop_throughs += s.pop_throughs;
        total.nan_forces += s.nan_forces;
        total.both_contact += s.both_contact;
        total.within_bound += s.within_bound;
        total.max_hip_mm_per_tick = std::max(total.max_hip_mm_per_tick, s.max_hip_mm_per_tick);
        total.max_depth_mm = std::max(total.max_depth_mm, s.max_depth_mm);
        all_ns.insert(all_ns.end(), s.ns.begin(), s.ns.end());
      }
      std::sort(all_ns.begin(), all_ns.end());
      rows.add_row({fmt::format("**{}**", label), fmt::format("**{}**", preset), "**all**",
                    fmt::format("{}", total.ticks), fmt::format("{}", total.contact_ticks),
                    fmt::format("{}", total.pop_throughs), fmt::format("{}", total.nan_forces),
                    fmt::format("{:.1f}", total.max_hip_mm_per_tick), fmt::format("{:.1f}", total.max_depth_mm),
                    fmt::format("{:.2f}", total.within_percent()), fmt::format("{:.0f}", percentile(all_ns, 0.5)),
                    fmt::format("{:.0f}", percentile(all_ns, 0.99))});
      for (auto* v : {&slide.proxy_edges, &slide.hip_edges, &slide.spring_ratio, &slide.turn_deg_per_mm})
        std::sort(v->begin(), v->end());
      const double within = total.within_percent();
      slide_rows.add_row(
          {label, preset, fmt::format("{}", total.both_contact), fmt::format("{:.3f}", within),
           fmt::format("{:.3f} / {:.3f} / {:.3f} / {:.2f}", percentile(slide.proxy_edges, 0.5),
                       percentile(slide.proxy_edges, 0.99), percentile(slide.proxy_edges, 0.999),
                       slide.proxy_edges.empty() ? 0.0f : slide.proxy_edges.back()),
           fmt::format("{:.3f} / {:.3f}", percentile(slide.hip_edges, 0.5), percentile(slide.hip_edges, 0.999)),
           fmt::format("{:.2f} / {:.2f}", percentile(slide.spring_ratio, 0.99), percentile(slide.spring_ratio, 0.999)),
           fmt::format("{:.3f}", slide.max_unlimited_step_N),
           fmt::format("{:.2f} / {:.2f}", percentile(slide.turn_deg_per_mm, 0.5),
                       percentile(slide.turn_deg_per_mm, 0.99))});
      const ProxyStepRecord& w = slide.worst;
      if (!w.kind.empty())
        worst.push_back(fmt::format(
            "{} {}: the proxy step furthest past 1.5 x the HIP's: {} tick {}, proxy {:.3f} edges for a HIP step of "
            "{:.3f}, depth {:.2f} edges, faces {} -> {}, path {}",
            label, preset, w.kind, w.tick, w.proxy_edges, w.hip_edges, w.depth_edges, w.edges_before, w.edges_after,
            to_string(w.path)));
      if (params.response == CollisionResponse::kGodObject) {
        if (total.pop_throughs > 0 || total.nan_forces > 0) exit_code = 1;
        targets.push_back(
            fmt::format("{} {}: {} pop-throughs (target 0: {}); {:.3f} % of the proxy steps within the "
                        "bound (target 99.9 %: {})",
                        label, preset, total.pop_throughs, total.pop_throughs == 0 ? "met" : "NOT MET", within,
                        within >= 99.9 ? "met" : "not met"));
      }
    }
  }
  std::cout << "\n" << rows;
  std::cout << "\nTicks in contact on both sides, all trajectories: the share whose proxy step is at most 1.5 x the "
               "HIP's step + 0.05 median edge (target: 99.9 % for the god-object presets), proxy and HIP steps in "
               "median edges, the spring's step before the rate limit over k x the HIP's step (HIP steps over 1e-3 "
               "edge), the largest such step while the HIP moved under "
            << options.sliding_mm_per_tick
            << " mm, and the force's turn per mm of HIP motion where both ticks' faces lie within 10 degrees.\n\n"
            << slide_rows;
  std::cout << "\nTick cost: ContactDetector::detect + ForceModel::compute, steady_clock around both (the oracle is "
               "not counted). The paper preset can pop through (it is the paper's HIP criterion); the run fails on a "
               "pop-through or a NaN force of a god-object preset.\n";
  for (const std::string& w : worst) std::cout << w << "\n";
  std::cout << "\nTargets:\n";
  for (const std::string& t : targets) std::cout << "- " << t << "\n";
  for (const PopRecord& p : pops)
    std::cout << fmt::format("POP-THROUGH {} tick {}: {} (face {}), detector path {}, primitive {} {}, contact {}\n",
                             p.kind, p.tick, to_string(p.check.verdict), p.check.face, to_string(p.report.path),
                             to_string(p.report.primitive.kind), p.report.primitive.id, p.report.contact);
  if (exit_code != 0) std::cout << "FAILED (see above)\n";
  return exit_code;
}

}  // namespace tangible::bench
