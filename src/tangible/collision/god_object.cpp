#include "tangible/collision/god_object.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tangible {
namespace {

// The proxy stays this far (median edges) in front of a face it stopped at.
constexpr double kOffsetEdges = 1e-3;
// The rounding margin of the segment test, in float steps of the coordinates: a segment start
// this little behind a face's plane still counts as on it, and a crossing this far outside a
// triangle still counts. The proxy is reported (and judged) in float: a segment that passes a
// rim or a plane within that rounding is stopped, never let slip by.
constexpr double kRoundingSteps = 2;
// In contact the proxy moves at most kMaxStepRatio x the HIP's step + kStepSlackEdges median
// edges a tick. The slack is less a few float steps, so that the float proxy an observer sees
// keeps within it too; it keeps at least half, so that a proxy held back still follows a HIP at
// rest on a mesh whose edges are only a few hundred float steps of its coordinates.
constexpr double kMaxStepRatio = 1.5;
constexpr double kStepSlackEdges = 0.05;
// Shaded normals are used whole within 60 degrees of the face normal, faded out to 90.
constexpr double kFullShadingCosine = 0.5;

Vec3d corner(const HapticMesh& m, FaceId f, std::uint32_t i) { return m.position(m.face_vertex(f, i)).cast<double>(); }

double float_spacing_at(const Vec3f& lo, const Vec3f& hi) {
  const float r = std::max(lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff());
  return static_cast<double>(std::nextafter(r, std::numeric_limits<float>::infinity()) - r);
}

}  // namespace

GodObject::GodObject(const HapticMesh& mesh, const UniformGrid& grid, const GodObjectOptions& options)
    : mesh_(&mesh), grid_(&grid), options_(options), clear_(grid) {
  length_scale_ = std::max(static_cast<double>(mesh.median_edge_length()), 1e-30);
  const double spacing = float_spacing_at(mesh.bbox_min(), mesh.bbox_max());
  rounding_ = kRoundingSteps * spacing;
  // At least a few float steps of the coordinates, so the proxy reported in float stays in front.
  offset_ = std::max(kOffsetEdges * length_scale_, 8.0 * spacing);
  step_slack_ = std::max(kStepSlackEdges * length_scale_ - 8.0 * spacing, 0.5 * kStepSlackEdges * length_scale_);
}

void GodObject::reset(const Vec3f& hip) noexcept {
  started_ = true;
  in_contact_ = false;
  sliding_ = false;
  face_ = kInvalidId;
  proxy_ = hip.cast<double>();
  last_hip_ = hip;
}

Vec3d GodObject::face_normal(FaceId f) const noexcept {
  const Vec3d a = corner(*mesh_, f, 0);
  const Vec3d n = (corner(*mesh_, f, 1) - a).cross(corner(*mesh_, f, 2) - a);
  const double len = n.norm();
  return len > 0 ? Vec3d(n / len) : Vec3d::Zero();
}

GodObject::Plane GodObject::constraint_of(FaceId f, const Vec3d& unit_normal) const noexcept {
  return {unit_normal, unit_normal.dot(corner(*mesh_, f, 0)) + offset_};
}

// p -> q enters face f from its front: p on or in front of the plane, q behind it, and the
// crossing inside the triangle (with a margin). Double throughout: the float corners are exact.
// Written on scalars: it runs for every face of every leaf a query walks, and most faces fail
// the plane tests, so those come first and the rest only for a crossing.
bool GodObject::test_face(FaceId f, const Vec3d& p, const Vec3d& q, Hit& hit) const noexcept {
  const HapticMesh& m = *mesh_;
  const float* ap = &m.arrays().positions[3 * static_cast<std::size_t>(m.face_vertex(f, 0))];
  const float* bp = &m.arrays().positions[3 * static_cast<std::size_t>(m.face_vertex(f, 1))];
  const float* cp = &m.arrays().positions[3 * static_cast<std::size_t>(m.face_vertex(f, 2))];
  const double ax = ap[0], ay = ap[1], az = ap[2];
  const double bx = bp[0] - ax, by = bp[1] - ay, bz = bp[2] - az;  // b - a
  const double cx = cp[0] - ax, cy = cp[1] - ay, cz = cp[2] - az;  // c - a
  const double nx = by * cz - bz * cy, ny = bz * cx - bx * cz, nz = bx * cy - by * cx;
  const double n2 = nx * nx + ny * ny + nz * nz;
  if (!(n2 > 0)) return false;
  const double dq = nx * (q.x() - ax) + ny * (q.y() - ay) + nz * (q.z() - az);
  if (!(dq < 0)) return false;
  const double dp = nx * (p.x() - ax) + ny * (p.y() - ay) + nz * (p.z() - az);
  const double n_len = std::sqrt(n2);
  if (!(dq < dp) || dp < -rounding_ * n_len) return false;
  const double t = dp > 0 ? dp / (dp - dq) : 0.0;
  // The crossing x, relative to a; l_i is twice the signed area of the sub-triangle opposite
  // corner i, times |n|.
  const double xx = p.x() + t * (q.x() - p.x()) - ax, xy = p.y() + t * (q.y() - p.y()) - ay,
               xz = p.z() + t * (q.z() - p.z()) - az;
  const auto triple = [&](double ux, double uy, double uz, double vx, double vy, double vz) {
    return (uy * vz - uz * vy) * nx + (uz * vx - ux * vz) * ny + (ux * vy - uy * vx) * nz;
  };
  const double l0 = triple(bx - xx, by - xy, bz - xz, cx - xx, cy - xy, cz - xz);
  const double l1 = triple(cx - xx, cy - xy, cz - xz, -xx, -xy, -xz);
  const double l2 = triple(-xx, -xy, -xz, bx - xx, by - xy, bz - xz);
  // l_i / (|n| |e_i|) is the distance of x inside edge i: the margin with the longest edge bounds them all.
  const double ab2 = bx * bx + by * by + bz * bz, ac2 = cx * cx + cy * cy + cz * cz;
  const double bc2 = (cx - bx) * (cx - bx) + (cy - by) * (cy - by) + (cz - bz) * (cz - bz);
  const double margin = -rounding_ * n_len * std::sqrt(std::max({ab2, bc2, ac2}));
  if (l0 < margin || l1 < margin || l2 < margin) return false;
  hit.face = f;
  hit.t = t;
  hit.barycentric = Vec3d(l0, l1, l2) / n2;
  return true;
}

// The first face p -> q enters from the front: the grid leaves along the segment in order,
// stopping once the best hit lies in the leaves already walked.
bool GodObject::first_front_hit(const Vec3d& p, const Vec3d& q, Hit& hit, ContactReport& report) const noexcept {
  const Vec3d d = q - p;
  const double length = d.norm();
  if (!(length > 0) || mesh_->face_count() == 0) return false;
  // The walk runs over the float segment, lengthened at both ends by a few float steps so that
  // it covers the double one; times are compared as distances from p.
  const double pad = offset_;
  const Vec3d u = d / length;
  const Vec3f pf = (p - pad * u).cast<float>(), qf = (q + pad * u).cast<float>();
  if (clear_.segment_is_clear(pf, qf)) return false;
  const double walked_length = length + 2 * pad;
  Hit best;
  best.t = std::numeric_limits<double>::infinity();
  std::uint32_t cells = 0, tests = 0;
  grid_->walk_segment(
      pf, qf,
      [&](const GridLeaf&, std::span<const FaceId> faces, float, float t_exit) {
        ++cells;
        for (const FaceId f : faces) {
          ++tests;
          Hit h;
          if (test_face(f, p, q, h) && (h.t < best.t || (h.t == best.t && f < best.face))) best = h;
        }
        if (best.face == kInvalidId) return true;
        const double exit_from_p = static_cast<double>(t_exit) * walked_length - pad;
        return !(best.t * length + pad <= exit_from_p);
      },
      [this](const CellCoord& c) { return clear_.clear_block_shift(c); });
  report.cells_visited += cells;
  report.faces_tested += tests;
  if (best.face == kInvalidId) return false;
  hit = best;
  return true;
}

// The proxy slides, it does not jump: in contact it moves at most kMaxStepRatio times the HIP's
// step (plus the slack), stopping short on the checked segment start -> p. Under a deep HIP the
// constraints' point nearest the goal can run far faster than the HIP, and jump where the proxy
// passes a ridge; the proxy then follows over the next ticks.
Vec3d GodObject::capped_step(const Vec3d& start, const Vec3d& p, const Vec3d& hip) const noexcept {
  const double cap = kMaxStepRatio * (hip - last_hip_.cast<double>()).norm() + step_slack_;
  const Vec3d move = p - start;
  const double length = move.norm();
  return length > cap ? Vec3d(start + (cap / length) * move) : p;
}

// Where p -> q, which enters hit.face, comes within the offset of that face's plane (p itself
// when it is already that close): a point of a segment already checked.
Vec3d GodObject::stop_before(const Vec3d& p, const Vec3d& q, const Hit& hit) const noexcept {
  const Vec3d n = face_normal(hit.face);
  const Vec3d a = corner(*mesh_, hit.face, 0);
  const double d0 = n.dot(p - a), d1 = n.dot(q - a);
  if (!(d0 > offset_) || !(d0 > d1)) return p;
  const double t = std::min((d0 - offset_) / (d0 - d1), hit.t);
  return p + std::max(0.0, t) * (q - p);
}

// The point nearest `goal` in front of every plane: one of the goal, its projections onto one
// plane, onto the line of two, or the point of three (the optimum of this small convex problem
// is the nearest of those that are feasible). None feasible (parallel planes in rounding):
// `fallback`.
Vec3d GodObject::closest_feasible(const Vec3d& goal, const Vec3d& fallback, const Plane* planes,
                                  int count) const noexcept {
  const double eps = 1e-9 * length_scale_;
  const auto feasible = [&](const Vec3d& x) {
    for (int i = 0; i < count; ++i)
      if (planes[i].n.dot(x) < planes[i].d - eps) return false;
    return true;
  };
  Vec3d best = fallback;
  double best_d2 = std::numeric_limits<double>::infinity();
  const auto consider = [&](const Vec3d& x) {
    const double d2 = (x - goal).squaredNorm();
    if (d2 < best_d2 && feasible(x)) {
      best = x;
      best_d2 = d2;
    }
  };
  consider(goal);
  if (best_d2 == 0) return best;
  for (int i = 0; i < count; ++i) consider(goal - (planes[i].n.dot(goal) - planes[i].d) * planes[i].n);
  for (int i = 0; i < count; ++i)
    for (int j = i + 1; j < count; ++j) {
      const Plane &a = planes[i], &b = planes[j];
      const double c = a.n.dot(b.n), det = 1 - c * c;
      if (!(det > 1e-12)) continue;
      const double ra = a.n.dot(goal) - a.d, rb = b.n.dot(goal) - b.d;
      const double x = (ra - c * rb) / det, y = (rb - c * ra) / det;
      consider(goal - x * a.n - y * b.n);
    }
  if (count == 3) {
    const Vec3d &n0 = planes[0].n, &n1 = planes[1].n, &n2 = planes[2].n;
    const Vec3d c12 = n1.cross(n2), c20 = n2.cross(n0), c01 = n0.cross(n1);
    const double det = n0.dot(c12);
    if (std::abs(det) > 1e-9) consider((planes[0].d * c12 + planes[1].d * c20 + planes[2].d * c01) / det);
  }
  return best;
}

Vec3d GodObject::shaded_normal(const Hit& hit, const Vec3d& face_normal) const noexcept {
  const HapticMesh& m = *mesh_;
  Vec3d n = Vec3d::Zero();
  for (std::uint32_t i = 0; i < 3; ++i)
    n += hit.barycentric[static_cast<int>(i)] * m.vertex_normal(m.face_vertex(hit.face, i)).cast<double>();
  const double len = n.norm();
  if (!(len > 1e-9) || !std::isfinite(len)) return face_normal;
  n /= len;
  const double w = std::min(1.0, n.dot(face_normal) / kFullShadingCosine);
  if (!(w > 0)) return face_normal;
  const Vec3d blended = w * n + (1 - w) * face_normal;
  const double blended_len = blended.norm();
  return blended_len > 1e-9 ? Vec3d(blended / blended_len) : face_normal;
}

// The friction cone: `target` is where the proxy would slide to from p, `normal_depth` how far
// the HIP lies behind it along the contact normal.
Vec3d GodObject::friction(const Vec3d& p, const Vec3d& target, double normal_depth) noexcept {
  if (!(options_.static_friction > 0 || options_.dynamic_friction > 0) || !(normal_depth > 0)) return target;
  const Vec3d s = target - p;
  const double len = s.norm();
  const double mu = sliding_ ? options_.dynamic_friction : options_.static_friction;
  if (len <= mu * normal_depth) {
    sliding_ = false;
    return p;
  }
  sliding_ = true;
  const double lag = options_.dynamic_friction * normal_depth;
  return lag >= len ? p : Vec3d(target - (lag / len) * s);
}

ContactReport GodObject::detect(const Vec3f& hip) noexcept {
  return detect_with(hip, [this](const Vec3d& p, const Vec3d& q, Hit& hit, ContactReport& report) {
    return first_front_hit(p, q, hit, report);
  });
}

void GodObject::warm(const Vec3f& predicted_hip) noexcept {
  warm_with(predicted_hip, [this](const Vec3d& p, const Vec3d& q, Hit& hit, ContactReport& report) {
    return first_front_hit(p, q, hit, report);
  });
}

}  // namespace tangible
