// The whole preprocessed structure of one mesh (Sec. 3.2): the HapticMesh, its uniform grid
// and the report of what preprocessing found; built from a mesh file or loaded from a .tgc cache.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "tangible/core/expected.h"
#include "tangible/mesh/build_haptic_mesh.h"
#include "tangible/mesh/clean.h"
#include "tangible/mesh/haptic_mesh.h"
#include "tangible/spatial/uniform_grid.h"

namespace tangible {

struct GridStats {
  std::array<std::uint32_t, 3> dims{};
  float cell_size = 0;
  std::uint32_t max_faces_per_cell = 0;
  std::uint32_t bound = 0;  // the max_faces_per_cell asked for
  bool bound_reached = true;
  std::uint32_t sizes_tried = 0;            // cell sizes the search counted (0 when loaded from a cache)
  double mean_faces_per_nonempty_cell = 0;  // over non-empty leaves
  std::uint32_t nonempty_cells = 0;         // top cells
  std::uint32_t refined_cells = 0;          // top cells cut into sub-cells
  std::uint32_t leaf_cells = 0;             // non-empty leaves (unrefined top cells and sub-cells)
  double finest_cell_size = 0;              // the smallest leaf's edge
  std::uint64_t bytes = 0;
};

struct PrepReport {
  CleanReport clean;
  TopologyReport topology;
  GridStats grid;
  std::uint64_t bytes_total = 0;                        // mesh + grid
  std::vector<std::pair<std::string, double>> seconds;  // per step, in order
};

struct HapticModel {
  HapticMesh mesh;
  UniformGrid grid;
  PrepReport report;
};

// f(name, span) for every array of a model, in the cache's section order: the mesh's, then
// the grid's. Const or not, as the two Arrays are.
template <typename MeshArrays, typename GridArrays, typename F>
void for_each_model_array(MeshArrays& mesh, GridArrays& grid, F&& f) {
  mesh.for_each_array(f);
  grid.for_each_array(f);
}
template <typename F>
void for_each_model_array(const HapticModel& m, F&& f) {
  for_each_model_array(m.mesh.arrays(), m.grid.arrays(), f);
}

struct PrepOptions {
  CleanOptions clean;
  bool orient = false;  // make orientation consistent per component
  // Boundary loops of at most this many edges are closed after the topology (fill_holes.h);
  // 0: none.
  std::uint32_t max_hole_edges = 32;
  GridBuildOptions grid;
  // Called at the start of each step with its name ("read", "clean", ...); may be empty.
  std::function<void(const std::string& step)> on_step;
};

// The report's figures that follow from the model's arrays (grid sizes and counts, bytes), set
// the same way after preprocessing and after loading a cache.
void set_derived_report(HapticModel& model);

// Clean, orient (if asked), build connectivity and normals, close small holes (and build the
// connectivity again when it did), build the grid.
HapticModel preprocess(const TriangleMesh& raw, const PrepOptions& options);

// A .tgc cache (by its magic) is loaded; any other file is read as a mesh and preprocessed.
Expected<HapticModel> load_haptic_model(const std::string& path, const PrepOptions& options);

}  // namespace tangible
