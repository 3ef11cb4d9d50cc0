// UniformGrid::walk_segment: the leaves a segment passes, in order (paper Sec. 3.3.1, Fig. 6).
// 3D DDA after J. Amanatides and A. Woo, "A Fast Voxel Traversal Algorithm for Ray Tracing",
// Eurographics 1987, run over the top cells and, inside each refined cell, over its sub-cells.
// Included at the end of uniform_grid.h; not a header of its own.
#pragma once

#include <limits>
#include <type_traits>

#include "tangible/spatial/aabb.h"

namespace tangible {

inline const GridSlot* UniformGrid::find_slot(const CellCoord& c) const noexcept {
  if (a_.slots.empty() || c.x >= a_.dims[0] || c.y >= a_.dims[1] || c.z >= a_.dims[2]) return nullptr;
  const std::uint64_t key = cell_key(c);
  const std::uint64_t mask = a_.slots.size() - 1;
  for (std::uint64_t h = grid_cell_hash(key) & mask;; h = (h + 1) & mask) {
    const GridSlot& slot = a_.slots[h];
    if (slot.key == key) return &slot;
    if (slot.key == kEmptyCellKey) return nullptr;
  }
}

template <typename Visitor>
void UniformGrid::for_each_leaf(Visitor&& visit) const {
  const std::uint64_t nx = a_.dims[0], ny = a_.dims[1];
  for (const GridSlot& slot : a_.slots) {
    if (slot.key == kEmptyCellKey) continue;
    const CellCoord c{static_cast<std::uint32_t>(slot.key % nx), static_cast<std::uint32_t>(slot.key / nx % ny),
                      static_cast<std::uint32_t>(slot.key / nx / ny)};
    if ((slot.count & kRefinedCell) == 0) {
      visit(GridLeaf{c, 0, {0, 0, 0}}, a_.cell_faces.subspan(slot.begin, slot.count));
      continue;
    }
    const std::uint32_t level = slot.count & ~kRefinedCell;
    const std::uint32_t r = 1u << level;
    const std::uint32_t* offsets = a_.sub_offsets.data() + slot.begin;
    for (std::uint32_t z = 0, s = 0; z < r; ++z)
      for (std::uint32_t y = 0; y < r; ++y)
        for (std::uint32_t x = 0; x < r; ++x, ++s)
          if (offsets[s + 1] > offsets[s])
            visit(GridLeaf{c, level, {x, y, z}}, a_.cell_faces.subspan(offsets[s], offsets[s + 1] - offsets[s]));
  }
}

// Works in double and recomputes each axis's next crossing from the boundary plane itself
// (grid_boundary) instead of accumulating tDelta, so the leaves agree with leaf_bounds() and no
// drift builds up on long walks. Ties (the segment through an edge or corner) step one axis at
// a time, lowest axis first: the leaves in between are visited with t_enter == t_exit, so
// consecutive leaves always share a face. A sub-cell plane that coincides with a top plane is
// the same double (see grid_boundary), so the sub-walk of a refined cell ends exactly where
// the top walk leaves the cell, on the axis the top walk steps.
template <typename Visitor, typename ClearBlockShift>
bool UniformGrid::walk_segment(const Vec3f& p0, const Vec3f& p1, Visitor&& visit,
                               ClearBlockShift&& clear_block_shift) const noexcept {
  const auto& dims = a_.dims;
  if (dims[0] == 0 || dims[1] == 0 || dims[2] == 0) return true;
  const Vec3d start = p0.cast<double>();
  const Vec3d d = p1.cast<double>() - start;
  Vec3d lo;
  Vec3d hi;
  for (int axis = 0; axis < 3; ++axis) {
    lo[axis] = grid_boundary(a_.origin[axis], a_.cell_size, 0);
    hi[axis] = grid_boundary(a_.origin[axis], a_.cell_size, dims[axis]);
  }
  double t0 = 0.0;
  double t1 = 1.0;
  if (!clip_segment_to_box(start, d, lo, hi, t0, t1)) return true;

  const auto call = [&](const GridLeaf& leaf, std::span<const FaceId> faces, double te, double tx) -> bool {
    if constexpr (std::is_void_v<
                      std::invoke_result_t<Visitor&, const GridLeaf&, std::span<const FaceId>, float, float>>) {
      visit(leaf, faces, static_cast<float>(te), static_cast<float>(tx));
      return true;
    } else {
      return static_cast<bool>(visit(leaf, faces, static_cast<float>(te), static_cast<float>(tx)));
    }
  };

  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::uint32_t cell[3];
  int step[3];
  double t_next[3];  // parameter where the segment leaves the current cell along each axis
  const double inv_size = 1.0 / static_cast<double>(a_.cell_size);
  for (int axis = 0; axis < 3; ++axis) {
    const double entry = start[axis] + t0 * d[axis];
    const double u = std::floor((entry - lo[axis]) * inv_size);
    std::uint32_t i =
        u <= 0.0 ? 0u : (u >= static_cast<double>(dims[axis] - 1) ? dims[axis] - 1 : static_cast<std::uint32_t>(u));
    // Exact against the boundary planes; on a plane, take the cell the segment goes into.
    while (i > 0 && entry < grid_boundary(a_.origin[axis], a_.cell_size, i)) --i;
    while (i + 1 < dims[axis] && entry >= grid_boundary(a_.origin[axis], a_.cell_size, i + 1)) ++i;
    if (d[axis] < 0.0 && i > 0 && entry == grid_boundary(a_.origin[axis], a_.cell_size, i)) --i;
    cell[axis] = i;
    step[axis] = d[axis] > 0.0 ? 1 : (d[axis] < 0.0 ? -1 : 0);
  }
  const auto next_crossing = [&](int axis) {
    if (step[axis] == 0) return kInf;
    const std::uint32_t k = step[axis] > 0 ? cell[axis] + 1 : cell[axis];
    return (grid_boundary(a_.origin[axis], a_.cell_size, k) - start[axis]) / d[axis];
  };
  for (int axis = 0; axis < 3; ++axis) t_next[axis] = next_crossing(axis);
  const auto top_plane_t = [&](int axis, std::uint64_t k) {
    return (grid_boundary(a_.origin[axis], a_.cell_size, static_cast<std::uint32_t>(k)) - start[axis]) / d[axis];
  };
  // Through a clear block of 2^shift cells per axis: if the segment leaves it after t_enter, puts
  // the walk in the cell where it leaves (on each axis the cell whose span of times holds that
  // moment, the one before the plane on a tie, as the step-by-step walk has it there) and
  // returns true; sets `done` when the segment ends inside the block.
  const auto skip_block = [&](int shift, double& t_enter, bool& done) {
    double t_leave = kInf;
    std::uint64_t block_lo[3], block_hi[3];  // the block's cells on each axis, clipped to the grid
    for (int axis = 0; axis < 3; ++axis) {
      block_lo[axis] = (std::uint64_t{cell[axis]} >> shift) << shift;
      block_hi[axis] = std::min<std::uint64_t>(block_lo[axis] + (std::uint64_t{1} << shift), dims[axis]) - 1;
      if (step[axis] == 0) continue;
      t_leave = std::min(t_leave, top_plane_t(axis, step[axis] > 0 ? block_hi[axis] + 1 : block_lo[axis]));
    }
    if (t_leave >= t1) {
      done = true;
      return true;
    }
    if (!(t_leave > t_enter)) return false;
    for (int axis = 0; axis < 3; ++axis) {
      if (step[axis] == 0) continue;
      const auto t_in = [&](std::uint64_t j) { return top_plane_t(axis, step[axis] > 0 ? j : j + 1); };
      const auto t_out = [&](std::uint64_t j) { return top_plane_t(axis, step[axis] > 0 ? j + 1 : j); };
      // From here to the block's far side; the rounded position first, then exact in time.
      const std::uint64_t near = cell[axis], far = step[axis] > 0 ? block_hi[axis] : block_lo[axis];
      const std::uint64_t lo_i = std::min(near, far), hi_i = std::max(near, far);
      const double u = std::floor((start[axis] + t_leave * d[axis] - lo[axis]) * inv_size);
      std::uint64_t i = u <= static_cast<double>(lo_i)
                            ? lo_i
                            : (u >= static_cast<double>(hi_i) ? hi_i : static_cast<std::uint64_t>(u));
      const auto back = [&](std::uint64_t j) { return step[axis] > 0 ? j - 1 : j + 1; };
      const auto front = [&](std::uint64_t j) { return step[axis] > 0 ? j + 1 : j - 1; };
      while (i != near && t_in(i) >= t_leave) i = back(i);
      while (i != far && t_out(i) < t_leave) i = front(i);
      cell[axis] = static_cast<std::uint32_t>(i);
      t_next[axis] = next_crossing(axis);
    }
    t_enter = t_leave;
    return true;
  };

  // Each axis steps at most dims - 1 times before the walk leaves the box.
  const std::uint64_t max_cells = std::uint64_t{dims[0]} + dims[1] + dims[2];
  double t_enter = t0;
  // n counts the steps from cell to cell; a pass through a clear block is not one, and is always
  // followed by one (it ends in the block's last cell), so the loop ends too.
  for (std::uint64_t n = 0; n < max_cells;) {
    const int shift = clear_block_shift(CellCoord{cell[0], cell[1], cell[2]});
    if (shift >= 0) {
      bool done = false;
      if (skip_block(shift, t_enter, done)) {
        if (done) return true;
        continue;
      }
    }
    int axis = 0;
    if (t_next[1] < t_next[axis]) axis = 1;
    if (t_next[2] < t_next[axis]) axis = 2;
    const CellCoord c{cell[0], cell[1], cell[2]};
    const GridSlot* slot = shift >= 0 ? nullptr : find_slot(c);
    if (slot == nullptr || (slot->count & kRefinedCell) == 0) {
      const double t_exit = std::max(t_enter, std::min(t_next[axis], t1));
      const std::span<const FaceId> faces =
          slot == nullptr ? std::span<const FaceId>() : a_.cell_faces.subspan(slot->begin, slot->count);
      if (shift < 0 && !call(GridLeaf{c, 0, {0, 0, 0}}, faces, t_enter, t_exit))
        return false;  // a clear block's leaves are empty
      if (t_exit >= t1) return true;
      t_enter = t_exit;
    } else {
      // The sub-cells of this cell from t_enter on, by the same rules on the finer planes.
      const std::uint32_t level = slot->count & ~kRefinedCell;
      const std::uint32_t r = 1u << level;
      const std::uint32_t* offsets = a_.sub_offsets.data() + slot->begin;
      const double leaf_size = grid_leaf_size(a_.cell_size, level);
      const double inv_sub = 1.0 / leaf_size;
      std::uint64_t k[3];      // global sub-index on each axis
      std::uint64_t first[3];  // this cell's sub-indices: first[axis] .. first[axis] + r - 1
      double s_next[3];
      const auto plane_t = [&](int ax, std::uint64_t plane) {
        return (grid_leaf_boundary(a_.origin[ax], leaf_size, plane) - start[ax]) / d[ax];
      };
      const auto sub_next = [&](int ax) {
        if (step[ax] == 0) return kInf;
        return plane_t(ax, step[ax] > 0 ? k[ax] + 1 : k[ax]);
      };
      for (int ax = 0; ax < 3; ++ax) {
        first[ax] = std::uint64_t{cell[ax]} << level;
        const std::uint64_t last = first[ax] + r - 1;
        const double x = start[ax] + t_enter * d[ax];
        const double u = std::floor((x - lo[ax]) * inv_sub);
        std::uint64_t i = u <= static_cast<double>(first[ax])
                              ? first[ax]
                              : (u >= static_cast<double>(last) ? last : static_cast<std::uint64_t>(u));
        if (step[ax] == 0) {
          // Not moving on this axis: the half-open sub-cell holding the coordinate.
          while (i > first[ax] && x < grid_leaf_boundary(a_.origin[ax], leaf_size, i)) --i;
          while (i < last && x >= grid_leaf_boundary(a_.origin[ax], leaf_size, i + 1)) ++i;
        } else {
          // From the crossing times, not the rounded position: the sub-cell whose time span
          // holds t_enter. On a plane at t_enter it is the one before the plane (the walk then
          // crosses it with t_enter == t_exit, one axis at a time), except at the walk's start,
          // where, as for the top cells, it is the one the segment goes into.
          const bool at_start = n == 0;
          const std::uint64_t back_end = step[ax] > 0 ? first[ax] : last;
          const std::uint64_t front_end = step[ax] > 0 ? last : first[ax];
          const auto t_in = [&](std::uint64_t j) { return plane_t(ax, step[ax] > 0 ? j : j + 1); };
          const auto t_out = [&](std::uint64_t j) { return plane_t(ax, step[ax] > 0 ? j + 1 : j); };
          const auto back = [&](std::uint64_t j) { return step[ax] > 0 ? j - 1 : j + 1; };
          const auto front = [&](std::uint64_t j) { return step[ax] > 0 ? j + 1 : j - 1; };
          while (i != back_end && (at_start ? t_in(i) > t_enter : t_in(i) >= t_enter)) i = back(i);
          while (i != front_end && (at_start ? t_out(i) <= t_enter : t_out(i) < t_enter)) i = front(i);
        }
        k[ax] = i;
      }
      for (int ax = 0; ax < 3; ++ax) s_next[ax] = sub_next(ax);
      const std::uint32_t max_steps = 3 * r + 3;
      for (std::uint32_t m = 0; m < max_steps; ++m) {
        int a = 0;
        if (s_next[1] < s_next[a]) a = 1;
        if (s_next[2] < s_next[a]) a = 2;
        const double t_exit = std::max(t_enter, std::min(s_next[a], t1));
        const CellCoord sub{static_cast<std::uint32_t>(k[0] - first[0]), static_cast<std::uint32_t>(k[1] - first[1]),
                            static_cast<std::uint32_t>(k[2] - first[2])};
        const std::uint32_t s = sub.x + r * (sub.y + r * sub.z);
        if (!call(GridLeaf{c, level, sub}, a_.cell_faces.subspan(offsets[s], offsets[s + 1] - offsets[s]), t_enter,
                  t_exit))
          return false;
        if (t_exit >= t1) return true;
        t_enter = t_exit;
        const bool leaves_cell = step[a] > 0 ? k[a] == first[a] + r - 1 : k[a] == first[a];
        if (leaves_cell) {
          axis = a;  // the top walk's own choice too: the plane and its time are the same
          break;
        }
        k[a] = step[a] > 0 ? k[a] + 1 : k[a] - 1;
        s_next[a] = sub_next(a);
      }
    }
    if (step[axis] > 0 ? cell[axis] + 1 >= dims[axis] : cell[axis] == 0) return true;  // rounding at the box
    cell[axis] = step[axis] > 0 ? cell[axis] + 1 : cell[axis] - 1;
    t_next[axis] = next_crossing(axis);
    ++n;
  }
  return true;
}

}  // namespace tangible
