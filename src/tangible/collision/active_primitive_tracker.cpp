#include "tangible/collision/active_primitive_tracker.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "tangible/collision/closest_feature.h"

namespace tangible {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Vec3d pos(const HapticMesh& m, VertexId v) { return m.position(v).cast<double>(); }

// Strict order of Algorithm 1's choice: (distance, kind face < edge < vertex, id).
bool better(double d, PrimitiveRef p, double best_d, PrimitiveRef best) {
  if (d != best_d) return d < best_d;
  if (p.kind != best.kind) return static_cast<int>(p.kind) < static_cast<int>(best.kind);
  return p.id < best.id;
}

// The projection criterion for a polygon and its squared plane distance, with the same edge
// functions as project_onto_triangle_plane (so the same inside decisions), stopping at the
// first edge the projection is outside of.
bool inside_projection(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c, double& d2) {
  const Vec3d n = (b - a).cross(c - a);
  const double n2 = n.squaredNorm();
  if (!(n2 > 0) || !std::isfinite(n2)) return false;
  if ((c - b).cross(p - b).dot(n) < 0 || (a - c).cross(p - c).dot(n) < 0 || (b - a).cross(p - a).dot(n) < 0)
    return false;
  const double s = (p - a).dot(n);
  d2 = s * s / n2;
  return true;
}

}  // namespace

ActivePrimitiveTracker::ActivePrimitiveTracker(const HapticMesh& mesh) : mesh_(&mesh), seen_(kMaxIterations + 1) {}

bool ActivePrimitiveTracker::is_valid(PrimitiveRef p) const noexcept {
  switch (p.kind) {
    case PrimitiveKind::kFace: return p.id < mesh_->face_count();
    case PrimitiveKind::kEdge: return p.id < mesh_->edge_count();
    case PrimitiveKind::kVertex: return p.id < mesh_->vertex_count();
    case PrimitiveKind::kNone: break;
  }
  return false;
}

// Squared distance: the tracker compares squares (same order, no square roots per candidate).
double ActivePrimitiveTracker::distance_to(PrimitiveRef p, const Vec3d& hip) const noexcept {
  const HapticMesh& m = *mesh_;
  switch (p.kind) {
    case PrimitiveKind::kFace:
      return closest_point_on_triangle(hip, pos(m, m.face_vertex(p.id, 0)), pos(m, m.face_vertex(p.id, 1)),
                                       pos(m, m.face_vertex(p.id, 2)))
          .distance_squared;
    case PrimitiveKind::kEdge:
      return closest_point_on_segment(hip, pos(m, m.edge_vertex(p.id, 0)), pos(m, m.edge_vertex(p.id, 1)))
          .distance_squared;
    case PrimitiveKind::kVertex: return (hip - pos(m, p.id)).squaredNorm();
    case PrimitiveKind::kNone: break;
  }
  return kInf;
}

// One pass of the repeat-until body of Fig. 8: polygons of A first, then lines and vertices.
ActivePrimitiveTracker::Candidate ActivePrimitiveTracker::select(PrimitiveRef cur, const Vec3d& hip) const noexcept {
  const HapticMesh& m = *mesh_;
  Candidate best{{}, kInf};

  auto consider_face = [&](FaceId f) {
    const PrimitiveRef p{PrimitiveKind::kFace, f};
    double d = 0;
    if (!inside_projection(hip, pos(m, m.face_vertex(f, 0)), pos(m, m.face_vertex(f, 1)), pos(m, m.face_vertex(f, 2)),
                           d))
      return;
    if (better(d, p, best.distance, best.ref)) best = {p, d};
  };
  std::span<const FaceId> around;
  switch (cur.kind) {
    case PrimitiveKind::kFace: consider_face(cur.id); break;
    case PrimitiveKind::kEdge: around = m.faces_of_edge(cur.id); break;
    case PrimitiveKind::kVertex: around = m.faces_of_vertex(cur.id); break;
    case PrimitiveKind::kNone: return best;
  }
  for (const FaceId f : around) consider_face(f);
  if (best.ref.kind != PrimitiveKind::kNone) return best;

  auto consider_edge = [&](EdgeId e) {
    const PrimitiveRef p{PrimitiveKind::kEdge, e};
    const SegmentPoint sp = closest_point_on_segment(hip, pos(m, m.edge_vertex(e, 0)), pos(m, m.edge_vertex(e, 1)));
    if (!sp.inside) return;
    const double d = sp.distance_squared;
    if (better(d, p, best.distance, best.ref)) best = {p, d};
  };
  auto consider_vertex = [&](VertexId v) {
    const PrimitiveRef p{PrimitiveKind::kVertex, v};
    const double d = (hip - pos(m, v)).squaredNorm();
    if (better(d, p, best.distance, best.ref)) best = {p, d};
  };
  auto consider_face_parts = [&](FaceId f) {
    for (std::uint32_t i = 0; i < 3; ++i) consider_edge(m.face_edge(f, i));
    for (std::uint32_t i = 0; i < 3; ++i) consider_vertex(m.face_vertex(f, i));
  };
  switch (cur.kind) {
    case PrimitiveKind::kFace: consider_face_parts(cur.id); break;
    case PrimitiveKind::kEdge:
      consider_edge(cur.id);
      consider_vertex(m.edge_vertex(cur.id, 0));
      consider_vertex(m.edge_vertex(cur.id, 1));
      break;
    case PrimitiveKind::kVertex: consider_vertex(cur.id); break;
    case PrimitiveKind::kNone: break;
  }
  for (const FaceId f : around) consider_face_parts(f);
  return best;
}

void ActivePrimitiveTracker::finish(PrimitiveRef p, const Vec3d& hip, TrackResult& r) const noexcept {
  const HapticMesh& m = *mesh_;
  r.primitive = p;
  switch (p.kind) {
    case PrimitiveKind::kFace: {
      const VertexId v0 = m.face_vertex(p.id, 0), v1 = m.face_vertex(p.id, 1), v2 = m.face_vertex(p.id, 2);
      const Vec3d a = pos(m, v0), b = pos(m, v1), c = pos(m, v2);
      r.normal = m.face_normal(p.id).cast<double>();
      r.support_vertices = {v0, v1, v2};
      const PlaneProjection pp = project_onto_triangle_plane(hip, a, b, c);
      if (pp.valid && pp.inside) {
        r.projection = pp.point;
        r.distance = std::abs(pp.signed_distance);
        r.support_weights = pp.barycentric;
        r.collision = pp.signed_distance <= 0;  // sign from (hip - a) . n in double
      } else {
        const TrianglePoint tp = closest_point_on_triangle(hip, a, b, c);
        r.projection = tp.point;
        r.distance = std::sqrt(tp.distance_squared);
        r.support_weights = tp.barycentric;
        const Vec3d n = (b - a).cross(c - a);
        r.collision = (tp.point - hip).dot(n) >= 0;
      }
      break;
    }
    case PrimitiveKind::kEdge: {
      const VertexId v0 = m.edge_vertex(p.id, 0), v1 = m.edge_vertex(p.id, 1);
      const Vec3d a = pos(m, v0), b = pos(m, v1);
      const SegmentPoint sp = closest_point_on_segment(hip, a, b);
      r.projection = sp.point;
      r.distance = std::sqrt(sp.distance_squared);
      r.normal = m.edge_normal(p.id).cast<double>();
      r.support_vertices = {v0, v1, kInvalidId};
      r.support_weights = {1 - sp.t, sp.t, 0};
      r.collision = ((a - hip) + sp.t * (b - a)).dot(r.normal) >= 0;
      break;
    }
    case PrimitiveKind::kVertex: {
      const Vec3d v = pos(m, p.id);
      r.projection = v;
      r.distance = (hip - v).norm();
      r.normal = m.vertex_normal(p.id).cast<double>();
      r.support_vertices = {p.id, kInvalidId, kInvalidId};
      r.support_weights = {1, 0, 0};
      r.collision = (v - hip).dot(r.normal) >= 0;
      break;
    }
    case PrimitiveKind::kNone: break;
  }
}

TrackResult ActivePrimitiveTracker::track(PrimitiveRef start, const Vec3f& hip_f,
                                          std::uint32_t max_iterations) noexcept {
  TrackResult r;
  if (!is_valid(start) || !hip_f.allFinite()) return r;
  const Vec3d hip = hip_f.cast<double>();

  Candidate current{start, distance_to(start, hip)};
  Candidate best = current;  // the closest primitive visited, for a stop that did not converge
  seen_.clear();
  seen_.insert(start);
  const std::uint32_t bound = max_iterations > 0 && max_iterations < kMaxIterations ? max_iterations : kMaxIterations;
  while (r.iterations < bound) {
    ++r.iterations;
    const Candidate choice = select(current.ref, hip);
    if (choice.ref.kind == PrimitiveKind::kNone || choice.ref == current.ref) {
      r.converged = true;
      break;
    }
    if (!seen_.insert(choice.ref)) {
      r.repeated = true;
      break;
    }
    current = choice;
    if (better(current.distance, current.ref, best.distance, best.ref)) best = current;
  }
  finish(r.converged ? current.ref : best.ref, hip, r);
  return r;
}

}  // namespace tangible
