#include "tangible/scene/view_subset.h"

#include <algorithm>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <cmath>

namespace tangible {

Frustum view_frustum(const ViewCamera& camera, double z_near, double z_far) {
  const Intrinsics& k = camera.intrinsics();
  const double w = k.width, h = k.height;
  // Camera-space planes through the centre: u >= 0, u <= W, v >= 0, v <= H with
  // u = fx x / z + cx, multiplied by z > 0.
  Eigen::Vector4d local[6] = {
      {k.fx, 0, k.cx, 0},      {-k.fx, 0, w - k.cx, 0}, {0, k.fy, k.cy, 0},
      {0, -k.fy, h - k.cy, 0}, {0, 0, 1, -z_near},      {0, 0, -1, z_far},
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

std::vector<FaceId> faces_in_frustum(std::span<const float> positions, std::span<const std::uint32_t> faces,
                                     const Frustum& frustum, ViewSubsetStats* stats) {
  // Which planes each vertex is outside of, once per vertex.
  const std::size_t vertex_count = positions.size() / 3;
  std::vector<std::uint8_t> outcode(vertex_count);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, vertex_count, 1 << 14),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t v = r.begin(); v != r.end(); ++v) {
                        const Vec3d p(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]);
                        std::uint8_t code = 0;
                        for (std::uint32_t i = 0; i < frustum.count; ++i)
                          if (frustum.planes[i].head<3>().dot(p) + frustum.planes[i].w() < 0)
                            code |= static_cast<std::uint8_t>(1u << i);
                        outcode[v] = code;
                      }
                    });
  // Per face: a vertex inside takes it, a plane all three are outside of drops it, the rest are
  // clipped exactly. Blocks of faces in order, so the ids come out sorted.
  const std::size_t face_count = faces.size() / 3;
  const auto vertex = [&](std::uint32_t v) {
    return Vec3d(positions[3 * std::size_t{v}], positions[3 * std::size_t{v} + 1], positions[3 * std::size_t{v} + 2]);
  };
  constexpr std::size_t kBlock = 1 << 16;
  const std::size_t blocks = (face_count + kBlock - 1) / kBlock;
  std::vector<std::vector<FaceId>> taken(blocks);
  std::vector<ViewSubsetStats> block_stats(blocks);
  tbb::parallel_for(std::size_t{0}, blocks, [&](std::size_t b) {
    ViewSubsetStats& st = block_stats[b];
    std::vector<FaceId>& out = taken[b];
    const std::size_t end = std::min(face_count, (b + 1) * kBlock);
    for (std::size_t f = b * kBlock; f < end; ++f) {
      const std::uint32_t i0 = faces[3 * f], i1 = faces[3 * f + 1], i2 = faces[3 * f + 2];
      const std::uint8_t c0 = outcode[i0], c1 = outcode[i1], c2 = outcode[i2];
      if (c0 == 0 || c1 == 0 || c2 == 0) {
        ++st.faces_accepted;
        out.push_back(static_cast<FaceId>(f));
      } else if ((c0 & c1 & c2) != 0) {
        ++st.faces_rejected;
      } else {
        ++st.faces_tested;
        if (triangle_intersects_frustum(frustum, vertex(i0), vertex(i1), vertex(i2)))
          out.push_back(static_cast<FaceId>(f));
      }
    }
  });
  ViewSubsetStats total;
  std::size_t count = 0;
  for (std::size_t b = 0; b < blocks; ++b) {
    total.faces_accepted += block_stats[b].faces_accepted;
    total.faces_rejected += block_stats[b].faces_rejected;
    total.faces_tested += block_stats[b].faces_tested;
    count += taken[b].size();
  }
  std::vector<FaceId> out;
  out.reserve(count);
  for (const std::vector<FaceId>& block : taken) out.insert(out.end(), block.begin(), block.end());
  if (stats != nullptr) *stats = total;
  return out;
}

}  // namespace tangible
