#include "tangible/prep/haptic_model.h"

#include <chrono>
#include <utility>

#include "tangible/io/mesh_file.h"
#include "tangible/mesh/fill_holes.h"
#include "tangible/mesh/vertex_order.h"
#include "tangible/prep/cache.h"

namespace tangible {

namespace {

class StepTimer {
 public:
  StepTimer(PrepReport& report, const PrepOptions& options) : report_(report), options_(options) {}
  void start(const std::string& step) {
    finish();
    step_ = step;
    start_ = std::chrono::steady_clock::now();
    if (options_.on_step) options_.on_step(step);
  }
  void finish() {
    if (step_.empty()) return;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    report_.seconds.emplace_back(step_, s);
    step_.clear();
  }

 private:
  PrepReport& report_;
  const PrepOptions& options_;
  std::string step_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace

void set_derived_report(HapticModel& model) {
  PrepReport& r = model.report;
  const UniformGrid::Arrays& g = model.grid.arrays();
  r.grid.dims = g.dims;
  r.grid.cell_size = g.cell_size;
  r.grid.max_faces_per_cell = g.max_faces_per_cell;
  r.grid.nonempty_cells = g.nonempty_cells;
  r.grid.refined_cells = g.refined_cells;
  r.grid.leaf_cells = g.leaf_cells;
  r.grid.finest_cell_size = model.grid.finest_cell_size();
  r.grid.bytes = model.grid.bytes();
  r.bytes_total = model.mesh.bytes() + r.grid.bytes;
}

HapticModel preprocess(const TriangleMesh& raw, const PrepOptions& options) {
  HapticModel model;
  PrepReport& report = model.report;
  StepTimer timer(report, options);

  timer.start("clean");
  CleanResult cleaned = clean_mesh(raw, options.clean);
  report.clean = cleaned.report;
  if (options.orient) {
    timer.start("orient");
    report.topology.faces_flipped = orient_consistently(cleaned.mesh);
  }
  // Before the topology: edges and vertex-face lists are numbered from the vertex ids.
  timer.start("vertex order");
  order_vertices_by_first_use(cleaned.mesh);
  timer.start("topology");
  const std::uint32_t flipped = report.topology.faces_flipped;
  model.mesh = build_haptic_mesh(std::move(cleaned.mesh), &report.topology);  // takes its arrays over
  report.topology.faces_flipped = flipped;
  cleaned = {};
  if (options.max_hole_edges > 0) {
    timer.start("holes");
    const HoleFill fill = find_small_holes(model.mesh, options.max_hole_edges);
    if (fill.holes > 0) {
      report.clean.holes_filled = fill.holes;
      report.clean.faces_added_filling_holes = static_cast<std::uint32_t>(fill.new_faces.size() / 3);
      report.clean.vertices_added_filling_holes = static_cast<std::uint32_t>(fill.new_positions.size() / 3);
      TriangleMesh filled = with_holes_filled(model.mesh, fill);
      model.mesh = {};
      order_vertices_by_first_use(filled);
      model.mesh = build_haptic_mesh(std::move(filled), &report.topology);
      report.topology.faces_flipped = flipped;
    }
  }

  timer.start("grid");
  GridBuildReport grid_report;
  model.grid = build_uniform_grid(model.mesh.arrays().positions, model.mesh.arrays().faces, options.grid, &grid_report);
  timer.finish();

  report.grid.bound = options.grid.max_faces_per_cell;
  report.grid.bound_reached = grid_report.bound_reached;
  report.grid.sizes_tried = grid_report.iterations;
  report.grid.mean_faces_per_nonempty_cell = grid_report.mean_faces_per_nonempty_cell;
  set_derived_report(model);
  return model;
}

Expected<HapticModel> load_haptic_model(const std::string& path, const PrepOptions& options) {
  if (is_cache_file(path)) return load_cache(path);
  PrepReport read_report;
  StepTimer timer(read_report, options);
  timer.start("read");
  Expected<TriangleMesh> raw = read_mesh(path);
  timer.finish();
  if (!raw) return raw.error();
  HapticModel model = preprocess(*raw, options);
  model.report.seconds.insert(model.report.seconds.begin(), read_report.seconds.begin(), read_report.seconds.end());
  return model;
}

}  // namespace tangible
