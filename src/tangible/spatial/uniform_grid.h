// The uniform grid over the mesh's bounding box (paper Sec. 3.2, last step): which faces
// touch each cell, stored sparsely (only non-empty cells), and the segment walk of Sec. 3.3.1.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <span>

#include "tangible/core/types.h"

namespace tangible {

// One non-empty cell in the open-addressing hash table. key == kEmptyCellKey marks a free slot.
struct GridSlot {
  std::uint64_t key;    // linear cell index: ix + dims[0] * (iy + dims[1] * iz)
  std::uint32_t begin;  // first entry in cell_faces
  std::uint32_t count;  // number of faces
};
inline constexpr std::uint64_t kEmptyCellKey = ~std::uint64_t{0};

struct CellCoord {
  std::uint32_t x, y, z;
  friend bool operator==(const CellCoord&, const CellCoord&) = default;
};

class UniformGrid {
 public:
  struct Arrays {
    std::span<const GridSlot> slots;          // power-of-two capacity, load factor <= 0.5
    std::span<const std::uint32_t> cell_faces;  // face ids of each cell, increasing within a cell
    std::array<float, 3> origin{};            // min corner of cell (0, 0, 0)
    float cell_size = 0;
    std::array<std::uint32_t, 3> dims{};      // cells per axis
    std::uint32_t max_faces_per_cell = 0;
    std::uint32_t nonempty_cells = 0;
  };

  UniformGrid() = default;
  UniformGrid(const Arrays& arrays, std::shared_ptr<const void> owner)
      : a_(arrays), owner_(std::move(owner)) {}
  const Arrays& arrays() const { return a_; }

  Vec3f origin() const { return {a_.origin[0], a_.origin[1], a_.origin[2]}; }
  float cell_size() const { return a_.cell_size; }
  std::array<std::uint32_t, 3> dims() const { return a_.dims; }
  std::uint32_t max_faces_per_cell() const { return a_.max_faces_per_cell; }
  std::size_t bytes() const { return a_.slots.size_bytes() + a_.cell_faces.size_bytes(); }

  // The cell holding p; false when p is outside the grid. Points on the far faces of the
  // box belong to the last cell.
  bool cell_of(const Vec3f& p, CellCoord& out) const noexcept;

  // Faces touching a cell (empty span for an empty cell). No allocation.
  std::span<const FaceId> faces_in_cell(const CellCoord& c) const noexcept;

  // The min and max corners of a cell.
  Vec3f cell_min(const CellCoord& c) const noexcept;
  Vec3f cell_max(const CellCoord& c) const noexcept;

  // Visits, in order from p0 to p1, every cell the segment passes (3D DDA, Amanatides & Woo
  // 1987), clipped to the grid's box. visit(const CellCoord&, float t_enter, float t_exit)
  // gets the segment parameters (0..1) where the segment is inside that cell and returns
  // false to stop. Allocates nothing. Returns false if the visitor stopped the walk.
  template <typename Visitor>
  bool walk_segment(const Vec3f& p0, const Vec3f& p1, Visitor&& visit) const noexcept;

 private:
  Arrays a_;
  std::shared_ptr<const void> owner_;
};

struct GridBuildOptions {
  std::uint32_t max_faces_per_cell = 32;  // target bound; the cell size shrinks until it holds
  float cell_size = 0;                    // > 0: use exactly this size and skip the search
};

struct GridBuildReport {
  std::uint32_t iterations = 0;       // cell sizes tried
  bool bound_reached = true;          // false when a cell cannot get under the bound (e.g. a
                                      // vertex with more faces than the bound)
  double mean_faces_per_nonempty_cell = 0;
};

// Builds the grid over the faces (3 vertex ids each) of `positions` (3 floats per vertex).
// A face belongs to a cell when its triangle overlaps the closed cell box (exact separating
// axis test, which covers the paper's vertex-in-cell and edge-crosses-cell cases).
// Parallel (TBB); the result does not depend on the number of threads.
UniformGrid build_uniform_grid(std::span<const float> positions, std::span<const std::uint32_t> faces,
                               const GridBuildOptions& options, GridBuildReport* report = nullptr);

}  // namespace tangible

#include "tangible/spatial/uniform_grid_walk.inl"
