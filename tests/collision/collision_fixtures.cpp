#include "collision_fixtures.h"

#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>

namespace tangible::test {
namespace {

// Quads from positions; exactly equal positions share one vertex, so vertex ids are stable
// through cleaning (nothing left to weld).
class Builder {
 public:
  std::uint32_t vertex(const Vec3f& p) {
    const std::array<float, 3> key{p.x() + 0.0f, p.y() + 0.0f, p.z() + 0.0f};
    auto [it, inserted] = index_.try_emplace(key, mesh_.vertex_count());
    if (inserted) mesh_.positions.insert(mesh_.positions.end(), key.begin(), key.end());
    return it->second;
  }
  void triangle(const Vec3f& a, const Vec3f& b, const Vec3f& c) {
    const std::uint32_t ia = vertex(a), ib = vertex(b), ic = vertex(c);
    mesh_.faces.insert(mesh_.faces.end(), {ia, ib, ic});
  }
  // Corners at (u, v) = (0,0), (1,0), (1,1), (0,1): front where du x dv points.
  void quad(const Vec3f& p00, const Vec3f& p10, const Vec3f& p11, const Vec3f& p01) {
    triangle(p00, p10, p11);
    triangle(p00, p11, p01);
  }
  TriangleMesh take() { return std::move(mesh_); }

 private:
  TriangleMesh mesh_;
  std::map<std::array<float, 3>, std::uint32_t> index_;
};

float lerp(float a, float b, std::uint32_t i, std::uint32_t n) {
  return i == n ? b : a + (b - a) * static_cast<float>(i) / static_cast<float>(n);
}

}  // namespace

HapticModel make_model(const TriangleMesh& raw, std::uint32_t faces_per_cell) {
  PrepOptions options;
  options.grid.max_faces_per_cell = faces_per_cell;
  options.max_hole_edges = 0;  // the fixtures' holes and rims are the geometry under test
  return preprocess(raw, options);
}

TriangleMesh make_sheet(std::uint32_t n, float x0, float y0, float size, float z, std::int32_t hole_lo,
                        std::int32_t hole_hi) {
  Builder b;
  auto p = [&](std::uint32_t i, std::uint32_t j) {
    return Vec3f(lerp(x0, x0 + size, i, n), lerp(y0, y0 + size, j, n), z);
  };
  for (std::uint32_t i = 0; i < n; ++i)
    for (std::uint32_t j = 0; j < n; ++j) {
      const auto si = static_cast<std::int32_t>(i), sj = static_cast<std::int32_t>(j);
      if (si >= hole_lo && si < hole_hi && sj >= hole_lo && sj < hole_hi) continue;
      b.quad(p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1));
    }
  return b.take();
}

TriangleMesh make_fan() {
  Builder b;
  const std::array<Vec3f, 8> rim{Vec3f(1, 0, 0),  Vec3f(1, 1, 0),   Vec3f(0, 1, 0),  Vec3f(-1, 1, 0),
                                 Vec3f(-1, 0, 0), Vec3f(-1, -1, 0), Vec3f(0, -1, 0), Vec3f(1, -1, 0)};
  for (std::size_t i = 0; i < 8; ++i) b.triangle(Vec3f::Zero(), rim[i], rim[(i + 1) % 8]);
  return b.take();
}

TriangleMesh make_slab(std::uint32_t n, float size, float thickness) {
  Builder b;
  const float zt = 0.5f * thickness, zb = -0.5f * thickness;
  auto top = [&](std::uint32_t i, std::uint32_t j) { return Vec3f(lerp(0, size, i, n), lerp(0, size, j, n), zt); };
  auto bot = [&](std::uint32_t i, std::uint32_t j) { return Vec3f(lerp(0, size, i, n), lerp(0, size, j, n), zb); };
  for (std::uint32_t i = 0; i < n; ++i)
    for (std::uint32_t j = 0; j < n; ++j) {
      b.quad(top(i, j), top(i + 1, j), top(i + 1, j + 1), top(i, j + 1));  // +z
      b.quad(bot(i, j), bot(i, j + 1), bot(i + 1, j + 1), bot(i + 1, j));  // -z
    }
  for (std::uint32_t i = 0; i < n; ++i) {
    b.quad(bot(i, 0), bot(i + 1, 0), top(i + 1, 0), top(i, 0));  // y = 0, -y
    b.quad(bot(i + 1, n), bot(i, n), top(i, n), top(i + 1, n));  // y = size, +y
    b.quad(bot(0, i + 1), bot(0, i), top(0, i), top(0, i + 1));  // x = 0, -x
    b.quad(bot(n, i), bot(n, i + 1), top(n, i + 1), top(n, i));  // x = size, +x
  }
  return b.take();
}

TriangleMesh make_fin(std::uint32_t n, float height, float depth, float half_width) {
  Builder b;
  auto side = [&](float sign, std::uint32_t i, std::uint32_t k) {  // i along y, k along z
    const float y = lerp(0, height, i, n);
    const float x = i == n ? 0.0f : sign * half_width * (1.0f - y / height);
    return Vec3f(x, y, lerp(0, depth, k, n));
  };
  for (std::uint32_t i = 0; i < n; ++i)
    for (std::uint32_t k = 0; k < n; ++k) {
      // +x side: u = y, v = z. -x side: u = z, v = y.
      b.quad(side(1, i, k), side(1, i + 1, k), side(1, i + 1, k + 1), side(1, i, k + 1));
      b.quad(side(-1, i, k), side(-1, i, k + 1), side(-1, i + 1, k + 1), side(-1, i + 1, k));
    }
  return b.take();
}

TriangleMesh make_hinge(std::uint32_t n, std::uint32_t m, float length, float width, float turn_deg) {
  Builder b;
  const float th = turn_deg * 3.14159265358979f / 180.0f;
  const float cy = std::cos(th), sz = std::sin(th);
  auto p = [&](std::uint32_t i, std::uint32_t j) {  // j in [0, 2m]; j = m is the hinge line
    const float x = lerp(0, length, i, n);
    if (j <= m) return Vec3f(x, j == m ? 0.0f : -width + width * static_cast<float>(j) / static_cast<float>(m), 0.0f);
    const float s = width * static_cast<float>(j - m) / static_cast<float>(m);
    return Vec3f(x, s * cy, -s * sz);
  };
  for (std::uint32_t i = 0; i < n; ++i)
    for (std::uint32_t j = 0; j < 2 * m; ++j) b.quad(p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1));
  return b.take();
}

TriangleMesh make_inside_corner() {
  Builder b;
  const float h = 0.5f;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) {
      const float u0 = h * static_cast<float>(i), u1 = u0 + h, v0 = h * static_cast<float>(j), v1 = v0 + h;
      b.quad(Vec3f(u0, v0, 0), Vec3f(u1, v0, 0), Vec3f(u1, v1, 0), Vec3f(u0, v1, 0));  // floor, +z (u=x, v=y)
      b.quad(Vec3f(0, u0, v0), Vec3f(0, u1, v0), Vec3f(0, u1, v1), Vec3f(0, u0, v1));  // wall x=0, +x (u=y, v=z)
      b.quad(Vec3f(v0, 0, u0), Vec3f(v0, 0, u1), Vec3f(v1, 0, u1), Vec3f(v1, 0, u0));  // wall y=0, +y (u=z, v=x)
    }
  return b.take();
}

TriangleMesh make_three_pages() {
  Builder b;
  for (const float deg : {90.0f, 210.0f, 330.0f}) {
    const float a = deg * 3.14159265358979f / 180.0f;
    b.triangle(Vec3f(0, 0, 0), Vec3f(1, 0, 0), Vec3f(0.5f, std::cos(a), std::sin(a)));
  }
  return b.take();
}

TriangleMesh make_strip(std::uint32_t n) {
  Builder b;
  for (std::uint32_t i = 0; i < n; ++i) {
    const auto x = static_cast<float>(i);
    b.quad(Vec3f(x, 0, 0), Vec3f(x + 1, 0, 0), Vec3f(x + 1, 1, 0), Vec3f(x, 1, 0));
  }
  return b.take();
}

EdgeId edge_between(const HapticMesh& mesh, VertexId a, VertexId b) {
  for (EdgeId e = 0; e < mesh.edge_count(); ++e) {
    const VertexId v0 = mesh.edge_vertex(e, 0), v1 = mesh.edge_vertex(e, 1);
    if ((v0 == a && v1 == b) || (v0 == b && v1 == a)) return e;
  }
  return kInvalidId;
}

VertexId vertex_at(const HapticMesh& mesh, const Vec3f& p) {
  for (VertexId v = 0; v < mesh.vertex_count(); ++v)
    if (mesh.position(v) == p) return v;
  return kInvalidId;
}

ReferenceFeature brute_force_closest(const HapticMesh& mesh, const Vec3d& p) {
  ReferenceFeature best;
  best.distance = std::numeric_limits<double>::infinity();
  FaceId best_face = kInvalidId;
  auto corner = [&](FaceId f, std::uint32_t i) -> Vec3d {
    return mesh.position(mesh.face_vertex(f, i)).cast<double>();
  };
  auto closest_on_face = [&](FaceId f) {
    const Vec3d a = corner(f, 0), b = corner(f, 1), c = corner(f, 2);
    // Interior: barycentrics from the Gram system of the two edge vectors.
    const Vec3d e0 = b - a, e1 = c - a, w = p - a;
    const double d00 = e0.dot(e0), d01 = e0.dot(e1), d11 = e1.dot(e1), d20 = w.dot(e0), d21 = w.dot(e1);
    const double den = d00 * d11 - d01 * d01;
    Vec3d q = a;
    double dq = std::numeric_limits<double>::infinity();
    if (den > 0) {
      const double v = (d11 * d20 - d01 * d21) / den, t = (d00 * d21 - d01 * d20) / den;
      if (v >= 0 && t >= 0 && v + t <= 1) {
        q = a + v * e0 + t * e1;
        dq = (p - q).norm();
      }
    }
    const Vec3d ends[3][2] = {{a, b}, {b, c}, {c, a}};
    for (const auto& e : ends) {
      const Vec3d d = e[1] - e[0];
      const double s = std::clamp((p - e[0]).dot(d) / d.squaredNorm(), 0.0, 1.0);
      const Vec3d r = e[0] + s * d;
      if ((p - r).norm() < dq) {
        dq = (p - r).norm();
        q = r;
      }
    }
    return std::make_pair(q, dq);
  };
  for (FaceId f = 0; f < mesh.face_count(); ++f) {
    const auto [q, d] = closest_on_face(f);
    if (d < best.distance) {
      best.distance = d;
      best.point = q;
      best_face = f;
    }
  }
  if (best_face == kInvalidId) return best;
  const double scale = (mesh.bbox_max() - mesh.bbox_min()).cast<double>().norm();
  const double tol = 1e-9 * scale;
  // Classify where the closest point lies: a vertex, an edge of that face, or its interior.
  best.primitive = {PrimitiveKind::kFace, best_face};
  for (std::uint32_t i = 0; i < 3; ++i)
    if ((best.point - corner(best_face, i)).norm() <= tol) {
      best.primitive = {PrimitiveKind::kVertex, mesh.face_vertex(best_face, i)};
      break;
    }
  if (best.primitive.kind == PrimitiveKind::kFace)
    for (std::uint32_t i = 0; i < 3; ++i) {
      const Vec3d a = corner(best_face, i), b = corner(best_face, (i + 1) % 3);
      const Vec3d d = b - a;
      const double s = (best.point - a).dot(d) / d.squaredNorm();
      if ((best.point - (a + s * d)).norm() <= tol) {
        best.primitive = {PrimitiveKind::kEdge, mesh.face_edge(best_face, i)};
        break;
      }
    }
  best.second_distance = std::numeric_limits<double>::infinity();
  for (FaceId f = 0; f < mesh.face_count(); ++f) {
    const auto [q, d] = closest_on_face(f);
    if ((q - best.point).norm() <= tol) continue;  // the face holds the closest point
    best.second_distance = std::min(best.second_distance, d);
  }
  return best;
}

RunStats run_and_judge(ContactDetector& detector, const PopThroughOracle& oracle, const std::vector<Vec3f>& hips) {
  RunStats s;
  if (hips.empty()) return s;
  detector.reset(hips[0]);
  Vec3f last_proxy = hips[0];
  for (std::size_t i = 1; i < hips.size(); ++i) {
    const ContactReport r = detector.detect(hips[i]);
    ++s.ticks;
    s.contact_ticks += r.contact ? 1 : 0;
    s.max_iterations = std::max(s.max_iterations, r.iterations);
    s.max_cells = std::max(s.max_cells, r.cells_visited);
    const PopThroughCheck path = oracle.check_path(last_proxy, hips[i], r.contact, r.proxy);
    s.path_pop_throughs += path.verdict != PopThrough::kNone ? 1 : 0;
    const PopThroughCheck c = oracle.check(last_proxy, hips[i], r.contact, r.proxy);
    if (c.verdict != PopThrough::kNone) {
      if (s.pop_throughs == 0) {
        std::ostringstream out;
        out << "tick " << i << ": " << to_string(c.verdict) << " face " << c.face << ", path " << to_string(r.path)
            << ", primitive " << to_string(r.primitive.kind) << " " << r.primitive.id << ", hip ("
            << hips[i].transpose() << "), proxy (" << r.proxy.transpose() << "), last proxy (" << last_proxy.transpose()
            << ")";
        s.first_failure = out.str();
      }
      ++s.pop_throughs;
    }
    last_proxy = r.proxy;
  }
  return s;
}

}  // namespace tangible::test
