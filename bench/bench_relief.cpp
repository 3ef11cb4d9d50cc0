#include "bench_relief.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <optional>

#include <unistd.h>
#include <vector>

#include <fmt/format.h>

#include "markdown_table.h"
#include "tangible/core/file_io.h"
#include "tangible/io/mvei.h"
#include "tangible/prep/haptic_model.h"
#include "tangible/scene/relief.h"
#include "tangible/scene/scene_session.h"
#include "tangible/scene/view_model_cache.h"
#include "tangible/scene/view_relief.h"

namespace tangible::bench {
namespace {

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

std::string percent(double fraction) { return fmt::format("{:.1f} %", 100 * fraction); }

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// The machine's own cost for a grid of that many pixels: one pass writing a float per pixel
// from its neighbour (what no relief can do faster than).
double bare_pass_ms(std::size_t pixels) {
  std::vector<float> grid(pixels, 1.0f);
  const auto start = std::chrono::steady_clock::now();
  for (std::size_t i = 1; i < grid.size(); ++i) grid[i] = 0.5f * (grid[i] + grid[i - 1]);
  const double ms = ms_since(start);
  volatile float sink = grid.back();
  (void)sink;
  return ms;
}

// The machine's own cost for the cache's bytes: the files mapped with every page faulted in
// and summed once (what no loader that looks at every byte can beat).
double bare_read_ms(const std::vector<std::string>& paths) {
  const auto start = std::chrono::steady_clock::now();
  std::uint64_t sum = 0;
  for (const std::string& path : paths) {
    Expected<MappedFile> file = MappedFile::open(path, true);
    if (!file) continue;
    const std::span<const std::byte> bytes = file->bytes();
    for (std::size_t i = 0; i + 8 <= bytes.size(); i += 8) {
      std::uint64_t word;
      std::memcpy(&word, bytes.data() + i, 8);
      sum += word;
    }
  }
  const double ms = ms_since(start);
  volatile std::uint64_t sink = sum;
  (void)sink;
  return ms;
}

}  // namespace

int run_relief_benchmark(const ReliefBenchOptions& options) {
  Expected<SceneSession> session = SceneSession::open(options.scene);
  if (!session) {
    std::cerr << "tangible-bench relief: " << session.error().message() << "\n";
    return 2;
  }
  const HapticMesh::Arrays& a = session->model()->mesh.arrays();
  std::vector<Column> columns = {{"view", Align::kLeft},         {"grid", Align::kLeft},
                                 {"depth map", Align::kLeft},    {"mesh alone", Align::kRight},
                                 {"with relief", Align::kRight}, {"build", Align::kRight},
                                 {"bare pass", Align::kRight}};
  if (options.full_size) columns.push_back({"build at photo size", Align::kRight});
  if (options.preprocess) {
    columns.push_back({"view model with relief", Align::kRight});
    columns.push_back({"of it grid", Align::kRight});
    columns.push_back({"view model alone", Align::kRight});
    columns.push_back({"cached load", Align::kRight});
    columns.push_back({"bare read", Align::kRight});
  }
  MarkdownTable table(columns);
  table.print_header(std::cout);
  std::vector<double> builds, fulls, preps, grids, alones, loads, mesh_fractions, relief_fractions;
  namespace fs = std::filesystem;
  const fs::path work = fs::temp_directory_path() / ("tangible-bench-relief-" + std::to_string(::getpid()));
  if (options.preprocess) fs::create_directories(work);
  for (std::uint32_t i = 0; i < session->scene().views.size(); ++i) {
    const View& view = session->scene().views[i];
    if (!view.registered) continue;
    Expected<ViewState> state = session->select_view(i);
    if (!state) {
      std::cerr << "tangible-bench relief: " << state.error().message() << "\n";
      continue;
    }
    std::optional<DepthImage> depth;
    std::string depth_name = "none (fill)";
    if (session->scene().format == SceneFormat::kMve && !view.image_path.empty()) {
      const std::string path = depth_map_path(std::filesystem::path(view.image_path).parent_path().string());
      if (!path.empty()) {
        Expected<DepthImage> d = read_mvei_depth(path);
        if (!d) {
          std::cerr << "tangible-bench relief: " << d.error().message() << "\n";
          return 2;
        }
        depth = std::move(*d);
        depth_name = std::filesystem::path(path).filename().string();
      }
    }
    ReliefOptions relief_options;
    relief_options.depth_map_turns = view.upright_turns;
    const ViewCamera camera = ViewCamera::of_photo(view);
    auto start = std::chrono::steady_clock::now();
    Expected<Relief> relief =
        build_relief(camera, a.positions, a.faces, state->setup->faces, depth ? &*depth : nullptr, relief_options);
    const TriangleMesh mesh = relief ? relief_mesh(*relief) : TriangleMesh{};
    const double build_ms = ms_since(start);
    if (!relief) {
      std::cerr << "tangible-bench relief: view " << view.name << ": " << relief.error().message() << "\n";
      return 2;
    }
    std::vector<std::string> row = {view.name,
                                    fmt::format("{}x{}", relief->width, relief->height),
                                    depth_name,
                                    percent(mesh_tangible_fraction(*relief)),
                                    percent(relief_tangible_fraction(*relief)),
                                    fmt::format("{:.1f} ms", build_ms),
                                    fmt::format("{:.2f} ms", bare_pass_ms(relief->depth.size()))};
    builds.push_back(build_ms);
    mesh_fractions.push_back(mesh_tangible_fraction(*relief));
    relief_fractions.push_back(relief_tangible_fraction(*relief));
    if (options.full_size) {
      ReliefOptions full = relief_options;
      full.grid_width = view.camera.width;
      full.grid_height = view.camera.height;
      start = std::chrono::steady_clock::now();
      Expected<Relief> big =
          build_relief(camera, a.positions, a.faces, state->setup->faces, depth ? &*depth : nullptr, full);
      const TriangleMesh big_mesh = big ? relief_mesh(*big) : TriangleMesh{};
      const double full_ms = ms_since(start);
      row.push_back(big ? fmt::format("{:.0f} ms", full_ms) : "error: " + big.error().message());
      if (big) fulls.push_back(full_ms);
    }
    if (options.preprocess) {
      // The view's model as SceneSession builds it for --haptics view: the relief pressed into
      // the device's reach, then the view's faces and the relief preprocessed together; against
      // the view's faces alone (--relief off) in the same run.
      const ViewSetup& setup = *state->setup;
      PrepOptions prep;
      double grid_ms = 0;
      std::chrono::steady_clock::time_point step_start;
      std::string step;
      prep.on_step = [&](const std::string& name) {
        const auto now = std::chrono::steady_clock::now();
        if (step == "grid") grid_ms = std::chrono::duration<double, std::milli>(now - step_start).count();
        step = name;
        step_start = now;
      };
      start = std::chrono::steady_clock::now();
      Expected<Relief> pressed =
          build_view_relief(view, session->scene().format, setup, a.positions, a.faces, ReliefMode::kFill);
      if (!pressed) {
        std::cerr << "tangible-bench relief: " << pressed.error().message() << "\n";
        return 2;
      }
      const TriangleMesh pressed_mesh = relief_mesh(*pressed);
      std::vector<FaceId> full_face_of;
      const HapticModel model = submodel_of_faces(*session->model(), setup.faces, prep, &full_face_of, &pressed_mesh);
      const double model_ms = ms_since(start);
      // The same model written to the per-view cache and loaded back as SceneSession does
      // (the files and their checks; the triangles for the depth pass are taken from the model).
      const std::string base = (work / ("view-" + std::to_string(view.id))).string();
      const ViewModelFiles files{base + ".tgc", base + ".relief", {}};
      if (Status saved = save_view_model(files, model, full_face_of, *pressed); !saved) {
        std::cerr << "tangible-bench relief: " << saved.error().message() << "\n";
        return 2;
      }
      start = std::chrono::steady_clock::now();
      std::string why;
      std::optional<CachedViewModel> cached = load_view_model(files, view, session->model()->mesh.face_count(), why);
      const double load_ms = ms_since(start);
      if (!cached) {
        std::cerr << "tangible-bench relief: " << files.model << ": not loaded: " << why << "\n";
        return 2;
      }
      const double bare_read = bare_read_ms({files.model, files.relief});

      if (step == "grid") grid_ms = ms_since(step_start);  // the last step
      step.clear();
      start = std::chrono::steady_clock::now();
      const HapticModel alone = submodel_of_faces(*session->model(), setup.faces, PrepOptions{});
      const double alone_ms = ms_since(start);
      row.push_back(fmt::format("{:.0f} ms", model_ms));
      row.push_back(fmt::format("{:.0f} ms", grid_ms));
      row.push_back(fmt::format("{:.0f} ms", alone_ms));
      row.push_back(fmt::format("{:.1f} ms", load_ms));
      row.push_back(fmt::format("{:.1f} ms", bare_read));
      loads.push_back(load_ms);
      preps.push_back(model_ms);
      grids.push_back(grid_ms);
      alones.push_back(alone_ms);
      (void)model, (void)alone;
    }
    table.print_row(std::cout, std::move(row));
  }
  std::vector<std::string> summary = {"median",
                                      "",
                                      "",
                                      percent(median(mesh_fractions)),
                                      percent(median(relief_fractions)),
                                      fmt::format("{:.1f} ms", median(builds)),
                                      ""};
  if (options.full_size) summary.push_back(fmt::format("{:.0f} ms", median(fulls)));
  if (options.preprocess) {
    summary.push_back(fmt::format("{:.0f} ms", median(preps)));
    summary.push_back(fmt::format("{:.0f} ms", median(grids)));
    summary.push_back(fmt::format("{:.0f} ms", median(alones)));
    summary.push_back(fmt::format("{:.1f} ms", median(loads)));
    summary.push_back("");
  }
  table.print_row(std::cout, std::move(summary));
  const double worst =
      relief_fractions.empty() ? 0 : *std::min_element(relief_fractions.begin(), relief_fractions.end());
  std::cout << fmt::format(
      "\ntargets: every view >= 99 % tangible with the relief: {} (lowest {}); relief build < 1 s: {}\n",
      worst >= 0.99 ? "met" : "not met", percent(worst),
      !builds.empty() && *std::max_element(builds.begin(), builds.end()) < 1000 ? "met" : "not met");
  if (!preps.empty()) {
    const double slowest = *std::max_element(preps.begin(), preps.end());
    const double slowest_load = *std::max_element(loads.begin(), loads.end());
    std::cout << fmt::format(
        "view model with relief < 1 s: {} (slowest {:.0f} ms); cached load < 50 ms: {} (slowest "
        "{:.1f} ms)\n",
        slowest < 1000 ? "met" : "not met", slowest, slowest_load < 50 ? "met" : "not met", slowest_load);
  }
  std::error_code ec;
  fs::remove_all(work, ec);
  return 0;
}

}  // namespace tangible::bench
