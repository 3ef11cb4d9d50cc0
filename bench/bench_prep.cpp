// `tangible-bench prep`: reading and preprocessing throughput, cache load, memory, and the
// Assimp read of the same files, on meshes made from the real shared MVE mesh by 1-to-4
// subdivision (about 1 % of vertices split into exact duplicates, as reconstruction seams).
// Each measurement runs in a fresh child process so peak memory is its own.
#include "bench_prep.h"

#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "assimp_baseline.h"
#include "bench_inputs.h"
#include "markdown_table.h"
#include "tangible/io/mesh_file.h"
#include "tangible/mesh/generate.h"
#include "tangible/prep/cache.h"

extern char** environ;

namespace tangible::bench {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

double peak_rss_bytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_maxrss) * 1024.0;
}

// Runs `tangible-bench ARGS...` as a child and returns its one JSON line from stdout.
Expected<nlohmann::json> run_child(const std::vector<std::string>& args) {
  int pipe_fds[2];
  if (pipe(pipe_fds) != 0) return make_error("cannot create a pipe");
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_addclose(&actions, pipe_fds[0]);
  std::vector<std::string> argv_storage = {"/proc/self/exe"};
  argv_storage.insert(argv_storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_storage) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, "/proc/self/exe", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(pipe_fds[1]);
  if (rc != 0) {
    close(pipe_fds[0]);
    return make_error("cannot start a child process");
  }
  std::string out;
  char buffer[4096];
  ssize_t n;
  while ((n = read(pipe_fds[0], buffer, sizeof buffer)) > 0) out.append(buffer, static_cast<std::size_t>(n));
  close(pipe_fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    return make_error("child `" + args[0] + "` failed on " + (args.size() > 1 ? args[1] : std::string()));
  try {
    return nlohmann::json::parse(out);
  } catch (const std::exception& e) {
    return make_error(std::string("child printed no JSON: ") + e.what());
  }
}

}  // namespace

int child_prep_one(const std::string& input, const std::string& cache) {
  const auto start = Clock::now();
  Expected<TriangleMesh> raw = read_ply(input);
  if (!raw) {
    std::cerr << raw.error().message() << "\n";
    return 2;
  }
  const double read_s = seconds_since(start);
  HapticModel model = preprocess(*raw, {});
  const double total_s = seconds_since(start);
  raw = TriangleMesh{};
  const auto write_start = Clock::now();
  Status saved = save_cache(cache, model);
  if (!saved) {
    std::cerr << saved.error().message() << "\n";
    return 2;
  }
  nlohmann::json steps = nlohmann::json::object();
  for (const auto& [name, s] : model.report.seconds) steps[name] = s;
  std::cout << nlohmann::json{{"faces", model.mesh.face_count()},
                              {"faces_in", model.report.clean.faces_in},
                              {"read_s", read_s},
                              {"steps", steps},
                              {"total_s", total_s},
                              {"write_s", seconds_since(write_start)},
                              {"model_bytes", model.report.bytes_total},
                              {"grid_bytes", model.report.grid.bytes},
                              {"max_faces_per_cell", model.report.grid.max_faces_per_cell},
                              {"peak_rss", peak_rss_bytes()}}
                   .dump()
            << "\n";
  return 0;
}

int child_load_one(const std::string& cache) {
  const auto start = Clock::now();
  Expected<HapticModel> model = load_cache(cache);
  if (!model) {
    std::cerr << model.error().message() << "\n";
    return 2;
  }
  std::cout << nlohmann::json{{"load_s", seconds_since(start)},
                              {"faces", model->mesh.face_count()},
                              {"peak_rss", peak_rss_bytes()}}
                   .dump()
            << "\n";
  return 0;
}

int child_assimp_one(const std::string& input) {
  Expected<AssimpReadResult> result = read_with_assimp(input);
  if (!result) {
    std::cerr << result.error().message() << "\n";
    return 2;
  }
  std::cout
      << nlohmann::json{{"read_s", result->seconds}, {"faces", result->faces}, {"peak_rss", peak_rss_bytes()}}.dump()
      << "\n";
  return 0;
}

int run_prep_benchmark(const PrepBenchOptions& options) {
  namespace fs = std::filesystem;
  fs::create_directories(options.work_dir);
  Expected<TriangleMesh> base = read_ply(options.base_mesh);
  if (!base) {
    std::cerr << "tangible-bench: " << base.error().message() << "\n";
    return 2;
  }
  std::cout << fmt::format("# prep benchmark: base {} ({} faces), {} repetitions, hardware threads {}\n\n",
                           options.base_mesh, base->face_count(), options.repetitions,
                           std::thread::hardware_concurrency());
  const auto right = [](const char* header) { return Column{header, Align::kRight}; };
  // Printed row by row as the sizes are measured.
  const MarkdownTable table({right("faces"), right("read Mtri/s"), right("clean Mtri/s"), right("topology Mtri/s"),
                             right("grid Mtri/s"), right("end-to-end Mtri/s"), right("end-to-end s"),
                             right("cache load Mtri/s"), right("load speedup"), right("Assimp read Mtri/s"),
                             right("read vs Assimp"), right("model B/tri"), right("peak prep B/tri"),
                             right("load RSS B/tri")});
  table.print_header(std::cout);
  for (double millions : options.sizes_millions) {
    const auto faces = static_cast<std::uint64_t>(std::llround(millions * 1e6));
    const std::string input = input_path(options.work_dir, faces);
    const std::string cache = cache_path(options.work_dir, faces);
    if (!fs::exists(input)) {
      Status made = make_input(*base, faces, input);
      if (!made) {
        std::cerr << "tangible-bench: " << made.error().message() << "\n";
        return 2;
      }
    }
    // Median of the repetitions for each figure (each repetition in fresh processes).
    std::vector<nlohmann::json> preps, loads, assimps;
    for (int r = 0; r < options.repetitions; ++r) {
      auto p = run_child({"child-prep", input, cache});
      auto l = p ? run_child({"child-load", cache}) : Expected<nlohmann::json>(p.error());
      auto a = options.assimp ? run_child({"child-assimp", input}) : Expected<nlohmann::json>(nlohmann::json::object());
      if (!p || !l || !a) {
        std::cerr << "tangible-bench: " << (!p ? p.error() : !l ? l.error() : a.error()).message() << "\n";
        return 1;
      }
      preps.push_back(*p);
      loads.push_back(*l);
      assimps.push_back(*a);
    }
    auto median = [](std::vector<double> v) {
      std::sort(v.begin(), v.end());
      return v.empty() ? 0.0 : v[v.size() / 2];
    };
    auto med = [&](const std::vector<nlohmann::json>& runs, auto get) {
      std::vector<double> v;
      for (const auto& j : runs) v.push_back(get(j));
      return median(v);
    };
    const double n = double(preps[0]["faces_in"].get<std::uint64_t>());
    const double read_s = med(preps, [](const auto& j) { return j["read_s"].template get<double>(); });
    auto step = [&](const char* name) {
      return med(preps, [&](const auto& j) {
        return j["steps"].contains(name) ? j["steps"][name].template get<double>() : 0.0;
      });
    };
    const double total_s = med(preps, [](const auto& j) { return j["total_s"].template get<double>(); });
    const double load_s = med(loads, [](const auto& j) { return j["load_s"].template get<double>(); });
    const double assimp_s =
        options.assimp ? med(assimps, [](const auto& j) { return j["read_s"].template get<double>(); }) : 0;
    const double faces_out = double(preps[0]["faces"].get<std::uint64_t>());
    const auto f1 = [](double v) { return fmt::format("{:.1f}", v); };
    const auto f2 = [](double v) { return fmt::format("{:.2f}", v); };
    const auto f0 = [](double v) { return fmt::format("{:.0f}", v); };
    table.print_row(std::cout,
                    {fmt::format("{:.2f}M", n / 1e6), f1(n / read_s / 1e6), f1(n / step("clean") / 1e6),
                     f1(n / step("topology") / 1e6), f1(n / step("grid") / 1e6), f2(n / total_s / 1e6), f2(total_s),
                     f1(faces_out / load_s / 1e6), fmt::format("{:.0f}x", total_s / load_s),
                     options.assimp ? f2(n / assimp_s / 1e6) : "-",
                     options.assimp ? fmt::format("{:.1f}x", assimp_s / read_s) : "-",
                     f0(preps[0]["model_bytes"].get<double>() / faces_out),
                     f0(med(preps, [](const auto& j) { return j["peak_rss"].template get<double>(); }) / n),
                     f0(med(loads, [](const auto& j) { return j["peak_rss"].template get<double>(); }) / faces_out)});
    std::cout.flush();
    if (!options.keep_files) {
      fs::remove(cache);
    }
  }
  std::cout
      << "\nread, clean, topology, grid: triangles per second of each step; end-to-end: read + all steps;"
         " load speedup: end-to-end time / cache load time; B/tri: bytes per triangle (model: the arrays;"
         " peak prep: peak RSS of the preprocessing process; load RSS: peak RSS of a process that loads the cache).\n";
  return 0;
}

}  // namespace tangible::bench
