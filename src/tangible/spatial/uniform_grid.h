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

// The hash that places a key in the table: home slot = grid_cell_hash(key) & (capacity - 1),
// then linear probing. Part of the stored layout (a cache of slots must use the same one).
// The splitmix64 finalizer (Steele, Lea and Flood 2014, constants of Stafford's Mix13).
inline std::uint64_t grid_cell_hash(std::uint64_t key) noexcept {
  key = (key ^ (key >> 30)) * 0xbf58476d1ce4e5b9ull;
  key = (key ^ (key >> 27)) * 0x94d049bb133111ebull;
  return key ^ (key >> 31);
}

// Coordinate of the k-th cell boundary plane on one axis: origin + k * cell_size, in double.
// Every cell-box computation (build, brute-force checks, walk) goes through this one formula,
// so cells tile the box without gaps or overlaps.
inline double grid_boundary(float origin, float cell_size, std::uint32_t k) noexcept {
  return static_cast<double>(origin) + static_cast<double>(k) * static_cast<double>(cell_size);
}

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

  // The min and max corners of a cell (the double bounds below, rounded to float).
  Vec3f cell_min(const CellCoord& c) const noexcept;
  Vec3f cell_max(const CellCoord& c) const noexcept;

  // The exact closed box of a cell, as the build tests faces against it.
  void cell_bounds(const CellCoord& c, Vec3d& lo, Vec3d& hi) const noexcept;

  // Linear cell index ix + dims[0] * (iy + dims[1] * iz), the GridSlot key.
  std::uint64_t cell_key(const CellCoord& c) const noexcept {
    return c.x + static_cast<std::uint64_t>(a_.dims[0]) * (c.y + static_cast<std::uint64_t>(a_.dims[1]) * c.z);
  }
  std::uint32_t nonempty_cells() const { return a_.nonempty_cells; }

  // Visits, in order from p0 to p1, every cell the segment passes (3D DDA, Amanatides & Woo
  // 1987), clipped to the grid's box. visit(const CellCoord&, float t_enter, float t_exit)
  // gets the segment parameters (0..1) where the segment is inside that cell and returns
  // false to stop. Allocates nothing. Returns false if the visitor stopped the walk.
  // Consecutive cells share a face and t_exit of one is t_enter of the next: through a cell
  // edge or corner the walk steps one axis at a time, visiting the cells between with
  // t_enter == t_exit. A zero-length segment inside the box visits its cell with (0, 1).
  template <typename Visitor>
  bool walk_segment(const Vec3f& p0, const Vec3f& p1, Visitor&& visit) const noexcept;

 private:
  Arrays a_;
  std::shared_ptr<const void> owner_;
};

struct GridBuildOptions {
  std::uint32_t max_faces_per_cell = 64;  // target bound (64: see docs/benchmarks.md); the cell size shrinks until it holds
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
// The box is that of the referenced vertices, padded so every vertex lies strictly inside.
// Without options.cell_size the size is searched (at most 8 sizes) for the largest that keeps
// every cell within max_faces_per_cell, or within the most faces sharing one vertex where that
// is more (bound_reached then says false). A given cell_size is used as is, except that cells
// per axis stay <= 2^21 and the (cell, face) pairs within 32-bit offsets.
// Parallel (TBB); the result, bytes included, does not depend on the number of threads.
UniformGrid build_uniform_grid(std::span<const float> positions, std::span<const std::uint32_t> faces,
                               const GridBuildOptions& options, GridBuildReport* report = nullptr);

}  // namespace tangible

#include "tangible/spatial/uniform_grid_walk.inl"
