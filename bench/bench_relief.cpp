#include "bench_relief.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <vector>

#include <fmt/format.h>

#include "markdown_table.h"
#include "tangible/io/mvei.h"
#include "tangible/prep/haptic_model.h"
#include "tangible/scene/relief.h"
#include "tangible/scene/scene_session.h"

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
    columns.push_back({"preprocess", Align::kRight});
    columns.push_back({"of it grid", Align::kRight});
  }
  MarkdownTable table(columns);
  table.print_header(std::cout);
  std::vector<double> builds, fulls, preps, grids, mesh_fractions, relief_fractions;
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
      const HapticModel model = preprocess(mesh, prep);
      const double prep_ms = ms_since(start);
      if (step == "grid") grid_ms = ms_since(step_start);  // the last step
      row.push_back(fmt::format("{:.0f} ms", prep_ms));
      row.push_back(fmt::format("{:.0f} ms", grid_ms));
      preps.push_back(prep_ms);
      grids.push_back(grid_ms);
      (void)model;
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
  }
  table.print_row(std::cout, std::move(summary));
  const double worst =
      relief_fractions.empty() ? 0 : *std::min_element(relief_fractions.begin(), relief_fractions.end());
  std::cout << fmt::format(
      "\ntargets: every view >= 99 % tangible with the relief: {} (lowest {}); build < 1 s: {}\n",
      worst >= 0.99 ? "met" : "not met", percent(worst),
      !builds.empty() && *std::max_element(builds.begin(), builds.end()) < 1000 ? "met" : "not met");
  return 0;
}

}  // namespace tangible::bench
