#include "tangible/scene/view_subset.h"

#include <algorithm>
#include <cmath>

namespace tangible {

Frustum view_frustum(const ViewCamera& camera, double z_near, double z_far) {
  const Intrinsics& k = camera.intrinsics();
  const double w = k.width, h = k.height;
  // Camera-space planes through the centre: u >= 0, u <= W, v >= 0, v <= H with
  // u = fx x / z + cx, multiplied by z > 0.
  Eigen::Vector4d local[6] = {
      {k.fx, 0, k.cx, 0},
      {-k.fx, 0, w - k.cx, 0},
      {0, k.fy, k.cy, 0},
      {0, -k.fy, h - k.cy, 0},
      {0, 0, 1, -z_near},
      {0, 0, -1, z_far},
  };
  Frustum out;
  out.count = std::isfinite(z_far) ? 6u : 5u;
  const Eigen::Matrix3d& r = camera.camera_R_world();
  const Vec3d& t = camera.camera_t_world();
  for (std::uint32_t i = 0; i < out.count; ++i) {
    // n_c . (R x + t) + d = (R^T n_c) . x + (n_c . t + d); normalised for readable distances.
    const Vec3d n_camera = local[i].head<3>();
    const Vec3d n_world = r.transpose() * n_camera;
    const double d = n_camera.dot(t) + local[i].w();
    const double norm = n_world.norm();
    out.planes[i] << n_world / norm, d / norm;
  }
  return out;
}

bool triangle_intersects_frustum(const Frustum& frustum, const Vec3d& a, const Vec3d& b, const Vec3d& c) {
  // Each plane cuts at most one corner off, so a convex polygon of n vertices stays within n + 1.
  std::array<Vec3d, 9> poly{a, b, c}, next{};
  std::size_t n = 3;
  for (std::uint32_t i = 0; i < frustum.count; ++i) {
    const Eigen::Vector4d& pl = frustum.planes[i];
    std::size_t m = 0;
    for (std::size_t j = 0; j < n; ++j) {
      const Vec3d& p = poly[j];
      const Vec3d& q = poly[(j + 1) % n];
      const double dp = pl.head<3>().dot(p) + pl.w();
      const double dq = pl.head<3>().dot(q) + pl.w();
      if (dp >= 0) next[m++] = p;
      if ((dp >= 0) != (dq >= 0)) next[m++] = p + (q - p) * (dp / (dp - dq));
    }
    if (m == 0) return false;
    std::swap(poly, next);
    n = m;
  }
  return true;
}

BoxSide classify_box(const Frustum& frustum, const Vec3d& lo, const Vec3d& hi) {
  bool inside = true;
  for (std::uint32_t i = 0; i < frustum.count; ++i) {
    const Vec3d n = frustum.planes[i].head<3>();
    // The box corners farthest along and against the normal.
    const Vec3d far_in(n.x() >= 0 ? hi.x() : lo.x(), n.y() >= 0 ? hi.y() : lo.y(), n.z() >= 0 ? hi.z() : lo.z());
    const Vec3d far_out(n.x() >= 0 ? lo.x() : hi.x(), n.y() >= 0 ? lo.y() : hi.y(), n.z() >= 0 ? lo.z() : hi.z());
    if (n.dot(far_in) + frustum.planes[i].w() < 0) return BoxSide::kOutside;
    if (n.dot(far_out) + frustum.planes[i].w() < 0) inside = false;
  }
  return inside ? BoxSide::kInside : BoxSide::kCrossing;
}

std::vector<FaceId> faces_in_frustum(const UniformGrid& grid, std::span<const float> positions,
                                     std::span<const std::uint32_t> faces, const Frustum& frustum,
                                     ViewSubsetStats* stats) {
  ViewSubsetStats local;
  std::vector<FaceId> out;
  const auto& a = grid.arrays();
  const std::uint64_t dx = a.dims[0], dy = a.dims[1];
  const auto vertex = [&](std::uint32_t v) {
    return Vec3d(positions[3 * std::size_t{v}], positions[3 * std::size_t{v} + 1], positions[3 * std::size_t{v} + 2]);
  };
  for (const GridSlot& slot : a.slots) {
    if (slot.key == kEmptyCellKey) continue;
    ++local.cells_visited;
    const CellCoord cell{static_cast<std::uint32_t>(slot.key % dx), static_cast<std::uint32_t>((slot.key / dx) % dy),
                         static_cast<std::uint32_t>(slot.key / (dx * dy))};
    Vec3d lo, hi;
    grid.cell_bounds(cell, lo, hi);
    const BoxSide side = classify_box(frustum, lo, hi);
    if (side == BoxSide::kOutside) continue;
    const std::span<const std::uint32_t> cell_faces = a.cell_faces.subspan(slot.begin, slot.count);
    if (side == BoxSide::kInside) {
      ++local.cells_inside;
      out.insert(out.end(), cell_faces.begin(), cell_faces.end());
      continue;
    }
    ++local.cells_crossing;
    for (const FaceId f : cell_faces) {
      ++local.faces_tested;
      if (triangle_intersects_frustum(frustum, vertex(faces[3 * std::size_t{f}]), vertex(faces[3 * std::size_t{f} + 1]),
                                      vertex(faces[3 * std::size_t{f} + 2])))
        out.push_back(f);
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  if (stats != nullptr) *stats = local;
  return out;
}

}  // namespace tangible
