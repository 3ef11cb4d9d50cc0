// The two-level sparse grid over the mesh (paper Sec. 3.2, last step): which faces touch each
// leaf cell (a top cell, or a sub-cell of a refined top cell), and the segment walk of Sec. 3.3.1.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <span>

#include "tangible/core/array_list.h"
#include "tangible/core/types.h"

namespace tangible {

// One non-empty top cell in the open-addressing hash table. key == kEmptyCellKey marks a free
// slot. An unrefined cell's faces are cell_faces[begin, begin + count). A refined cell has
// count == kRefinedCell | level: it is cut into r^3 sub-cells, r = 2^level (1..5), whose faces
// are cell_faces[sub_offsets[begin + s], sub_offsets[begin + s + 1]) for sub-cell
// s = sx + r * (sy + r * sz) (r^3 + 1 offsets per refined cell).
struct GridSlot {
  std::uint64_t key;    // linear cell index: ix + dims[0] * (iy + dims[1] * iz)
  std::uint32_t begin;  // first entry in cell_faces, or in sub_offsets when refined
  std::uint32_t count;  // number of faces, or kRefinedCell | level
  friend bool operator==(const GridSlot&, const GridSlot&) = default;
};
inline constexpr std::uint64_t kEmptyCellKey = ~std::uint64_t{0};
inline constexpr std::uint32_t kRefinedCell = 1u << 31;
inline constexpr std::uint32_t kMaxRefinementLevel = 5;  // r <= 32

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

// The same for the sub-cells of refinement level L (r = 2^L per top cell): boundary K of the
// global sub-index on one axis (sub-cell K lies in top cell K / r) is origin + K * (cell_size / r).
// cell_size / r is exact in double, so boundary K * r is grid_boundary(k) bit for bit: the
// sub-cells tile each top cell exactly, and build, checks and walk all use this formula
// (grid_leaf_boundary with the leaf size computed once where many planes are needed).
inline double grid_leaf_size(float cell_size, std::uint32_t level) noexcept {
  return std::ldexp(static_cast<double>(cell_size), -static_cast<int>(level));
}
inline double grid_leaf_boundary(float origin, double leaf_size, std::uint64_t k) noexcept {
  return static_cast<double>(origin) + static_cast<double>(k) * leaf_size;
}
inline double grid_boundary(float origin, float cell_size, std::uint32_t level, std::uint64_t k) noexcept {
  return grid_leaf_boundary(origin, grid_leaf_size(cell_size, level), k);
}

struct CellCoord {
  std::uint32_t x, y, z;
  friend bool operator==(const CellCoord&, const CellCoord&) = default;
};

// A leaf of the grid: a top cell (level 0), or sub-cell `sub` (each 0..r-1) of a top cell refined
// at `level` (r = 2^level).
struct GridLeaf {
  CellCoord cell{0, 0, 0};
  std::uint32_t level = 0;
  CellCoord sub{0, 0, 0};
  friend bool operator==(const GridLeaf&, const GridLeaf&) = default;
};

// The grid's arrays, once: X(name, element type) (core/array_list.h).
#define TANGIBLE_UNIFORM_GRID_ARRAYS(X)                                               \
  X(slots, GridSlot)            /* power-of-two capacity, load factor <= 0.5 */       \
  X(cell_faces, std::uint32_t)  /* face ids of each leaf, increasing within a leaf */ \
  X(sub_offsets, std::uint32_t) /* r^3 + 1 offsets into cell_faces per refined cell */

class UniformGrid {
 public:
  struct Arrays {
    TANGIBLE_UNIFORM_GRID_ARRAYS(TANGIBLE_DECLARE_ARRAY)
    std::array<float, 3> origin{};         // min corner of top cell (0, 0, 0)
    float cell_size = 0;                   // top cells
    std::array<std::uint32_t, 3> dims{};   // top cells per axis
    std::uint32_t max_faces_per_cell = 0;  // in any leaf
    std::uint32_t nonempty_cells = 0;      // top cells in the table
    std::uint32_t refined_cells = 0;       // of those, refined ones
    std::uint32_t leaf_cells = 0;          // non-empty leaves
    std::uint32_t max_level = 0;           // finest refinement level (finest leaf cell_size / 2^max_level)

    TANGIBLE_FOR_EACH_ARRAY(TANGIBLE_UNIFORM_GRID_ARRAYS)
  };

  UniformGrid() = default;
  UniformGrid(const Arrays& arrays, std::shared_ptr<const void> owner) : a_(arrays), owner_(std::move(owner)) {}
  const Arrays& arrays() const { return a_; }

  Vec3f origin() const { return {a_.origin[0], a_.origin[1], a_.origin[2]}; }
  float cell_size() const { return a_.cell_size; }
  std::array<std::uint32_t, 3> dims() const { return a_.dims; }
  std::uint32_t max_faces_per_cell() const { return a_.max_faces_per_cell; }
  std::size_t bytes() const {
    std::size_t n = 0;
    a_.for_each_array([&](const char*, auto s) { n += s.size_bytes(); });
    return n;
  }
  double finest_cell_size() const { return grid_leaf_size(a_.cell_size, a_.max_level); }

  // The top cell holding p; false when p is outside the grid. Points on the far faces of the
  // box belong to the last cell.
  bool cell_of(const Vec3f& p, CellCoord& out) const noexcept;

  // The leaf holding p (half-open sub-cells, as cell_of); false when p is outside the grid.
  bool leaf_of(const Vec3f& p, GridLeaf& out) const noexcept;

  // The refinement level of a top cell (0 when unrefined, empty or out of range).
  std::uint32_t level_of(const CellCoord& c) const noexcept;

  // Faces touching a leaf (empty span for an empty leaf or one that is not a leaf of this grid,
  // such as a refined cell asked as level 0). No allocation.
  std::span<const FaceId> faces_in_leaf(const GridLeaf& leaf) const noexcept;

  // The exact closed box of a leaf, from grid_boundary with its level.
  void leaf_bounds(const GridLeaf& leaf, Vec3d& lo, Vec3d& hi) const noexcept;

  // Calls visit(const GridLeaf&, std::span<const FaceId>) for every non-empty leaf, top cells in
  // slot order, sub-cells in index order.
  template <typename Visitor>
  void for_each_leaf(Visitor&& visit) const;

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

  // The slot of a top cell, or nullptr when the cell is empty or out of range.
  const GridSlot* find_slot(const CellCoord& c) const noexcept;

  // Visits, in order from p0 to p1, every leaf the segment passes (3D DDA, Amanatides & Woo
  // 1987, over the top cells and, inside a refined cell, over its sub-cells), clipped to the
  // grid's box. visit(const GridLeaf&, std::span<const FaceId> faces, float t_enter, float t_exit)
  // gets the leaf's faces and the segment parameters (0..1) where the segment is inside it, and
  // returns false to stop (or void). Empty leaves are visited too. Allocates nothing. Returns
  // false if the visitor stopped the walk. Consecutive leaves share (part of) a face and t_exit
  // of one is t_enter of the next: through an edge or corner the walk steps one axis at a
  // time, visiting the leaves between with t_enter == t_exit. A zero-length segment inside
  // the box visits its leaf with (0, 1).
  template <typename Visitor>
  bool walk_segment(const Vec3f& p0, const Vec3f& p1, Visitor&& visit) const noexcept {
    return walk_segment(p0, p1, visit, [](const CellCoord&) { return -1; });
  }
  // The same walk over a map of where the faces are not: clear_block_shift(top cell) >= 0 says
  // that the cell lies in an aligned block of 2^shift top cells per axis that holds no face
  // (ClearBlocks::clear_block_shift), < 0 that it may hold faces. The walk then goes through
  // such a block in one step, without visiting its empty leaves or probing the hash table for
  // them; every other leaf is visited as walk_segment does, with the same times.
  template <typename Visitor, typename ClearBlockShift>
  bool walk_segment(const Vec3f& p0, const Vec3f& p1, Visitor&& visit,
                    ClearBlockShift&& clear_block_shift) const noexcept;

 private:
  Arrays a_;
  std::shared_ptr<const void> owner_;
};

struct GridBuildOptions {
  std::uint32_t max_faces_per_cell =
      64;               // bound on faces per leaf (why 64: docs/experiments/2026-12-two-level-grid.md)
  float cell_size = 0;  // > 0: top cells of exactly this size (no estimate)
};

struct GridBuildReport {
  std::uint32_t iterations = 0;                 // top-level counting passes
  bool bound_reached = true;                    // false when a leaf cannot get under the bound (e.g. a
                                                // vertex with more faces than the bound)
  double mean_faces_per_nonempty_cell = 0;      // over non-empty leaves
  double mean_faces_per_nonempty_top_cell = 0;  // before refinement
};

// Builds the grid over the faces (3 vertex ids each) of `positions` (3 floats per vertex).
// A face belongs to a leaf when its triangle overlaps the closed leaf box (exact separating
// axis test, which covers the paper's vertex-in-cell and edge-crosses-cell cases).
// The box is that of the referenced vertices, padded so every vertex lies strictly inside.
// The top cell size comes from the typical face area (about max_faces_per_cell / 4 faces per
// non-empty top cell), or is options.cell_size (cells per axis stay <= 2^21 and the entries
// within 32-bit offsets). Every top cell over max_faces_per_cell is cut into r^3 sub-cells, the
// smallest power of two r <= 32 that brings every sub-cell within the bound; where no r does
// (faces sharing one vertex, coincident faces) the refinement stops and bound_reached is false.
// Parallel (TBB); the result, bytes included, does not depend on the number of threads.
UniformGrid build_uniform_grid(std::span<const float> positions, std::span<const std::uint32_t> faces,
                               const GridBuildOptions& options, GridBuildReport* report = nullptr);

}  // namespace tangible

#include "tangible/spatial/uniform_grid_walk.inl"
