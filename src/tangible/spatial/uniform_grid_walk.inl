// UniformGrid::walk_segment: the cells a segment passes, in order (paper Sec. 3.3.1, Fig. 6).
// 3D DDA after J. Amanatides and A. Woo, "A Fast Voxel Traversal Algorithm for Ray Tracing",
// Eurographics 1987. Included at the end of uniform_grid.h; not a header of its own.
#pragma once

#include <limits>
#include <type_traits>

#include "tangible/spatial/aabb.h"

namespace tangible {

// Works in double and recomputes each axis's next crossing from the boundary plane itself
// (grid_boundary) instead of accumulating tDelta, so the cells agree with cell_bounds() and no
// drift builds up on long walks. Ties (the segment through a cell edge or corner) step one axis
// at a time, lowest axis first: the cells in between are visited with t_enter == t_exit, so
// consecutive cells are always 6-adjacent.
template <typename Visitor>
bool UniformGrid::walk_segment(const Vec3f& p0, const Vec3f& p1, Visitor&& visit) const noexcept {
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

  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::uint32_t cell[3];
  int step[3];
  double t_next[3];  // parameter where the segment leaves the current cell along each axis
  const double inv_size = 1.0 / static_cast<double>(a_.cell_size);
  for (int axis = 0; axis < 3; ++axis) {
    const double entry = start[axis] + t0 * d[axis];
    const double u = std::floor((entry - lo[axis]) * inv_size);
    std::uint32_t i = u <= 0.0 ? 0u : (u >= static_cast<double>(dims[axis] - 1) ? dims[axis] - 1 : static_cast<std::uint32_t>(u));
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

  // Each axis steps at most dims - 1 times before the walk leaves the box.
  const std::uint64_t max_cells = std::uint64_t{dims[0]} + dims[1] + dims[2];
  double t_enter = t0;
  for (std::uint64_t n = 0; n < max_cells; ++n) {
    int axis = 0;
    if (t_next[1] < t_next[axis]) axis = 1;
    if (t_next[2] < t_next[axis]) axis = 2;
    const double t_exit = std::max(t_enter, std::min(t_next[axis], t1));
    const CellCoord c{cell[0], cell[1], cell[2]};
    if constexpr (std::is_void_v<std::invoke_result_t<Visitor&, const CellCoord&, float, float>>) {
      visit(c, static_cast<float>(t_enter), static_cast<float>(t_exit));
    } else {
      if (!visit(c, static_cast<float>(t_enter), static_cast<float>(t_exit))) return false;
    }
    if (t_exit >= t1) return true;
    if (step[axis] > 0 ? cell[axis] + 1 >= dims[axis] : cell[axis] == 0) return true;  // rounding at the box
    cell[axis] = step[axis] > 0 ? cell[axis] + 1 : cell[axis] - 1;
    t_next[axis] = next_crossing(axis);
    t_enter = t_exit;
  }
  return true;
}

}  // namespace tangible
