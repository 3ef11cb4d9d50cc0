#include "tangible/collision/hybrid_detector.h"

#include <algorithm>
#include <limits>

#include "tangible/collision/ray_triangle.h"

namespace tangible {
namespace {

// A hit this far (in segment parameter) outside the leaf being walked still counts as in it:
// the DDA's leaf bounds and the triangle test round differently.
constexpr double kLeafTolerance = 1e-6;

Vec3f unit_or(const Vec3f& n, const Vec3f& fallback) {
  const float len = n.norm();
  return len > 1e-6f ? Vec3f(n / len) : fallback;
}

}  // namespace

HybridDetector::HybridDetector(const HapticMesh& mesh, const UniformGrid& grid)
    : mesh_(&mesh), grid_(&grid), tracker_(mesh) {}

void HybridDetector::reset(const Vec3f& hip) noexcept {
  started_ = true;
  in_contact_ = false;
  active_ = {};
  proxy_ = hip;
  last_hip_ = hip;
}

// Sec. 3.3.1: grid leaves along p0 -> p1 in order; stop at the first leaf with a hit inside it.
bool HybridDetector::first_hit(const Vec3f& p0, const Vec3f& p1, FaceId& face, ContactReport& report) const noexcept {
  const SegmentQuery q = make_segment_query(p0, p1);
  if (!q.valid || mesh_->face_count() == 0) return false;
  const HapticMesh& m = *mesh_;
  FaceId best = kInvalidId;
  double best_t = std::numeric_limits<double>::infinity();
  std::uint32_t cells = 0, tests = 0;
  grid_->walk_segment(p0, p1, [&](const GridLeaf&, std::span<const FaceId> faces, float t_enter, float t_exit) {
    ++cells;
    const double lo = static_cast<double>(t_enter) - kLeafTolerance, hi = static_cast<double>(t_exit) + kLeafTolerance;
    for (const FaceId f : faces) {
      ++tests;
      SegmentHit hit;
      if (!intersect_segment_triangle(q, m.position(m.face_vertex(f, 0)), m.position(m.face_vertex(f, 1)),
                                      m.position(m.face_vertex(f, 2)), hit))
        continue;
      if (hit.t < lo || hit.t > hi) continue;
      if (hit.t < best_t || (hit.t == best_t && f < best)) {
        best = f;
        best_t = hit.t;
      }
    }
    return best == kInvalidId;  // keep walking until a leaf yields a hit
  });
  report.cells_visited += cells;
  report.faces_tested += tests;
  face = best;
  return best != kInvalidId;
}

// Algorithm 1 from `start`, and the HIP criterion.
bool HybridDetector::track(PrimitiveRef start, const Vec3f& hip, ContactReport& report) noexcept {
  const TrackResult r = tracker_.track(start, hip);
  report.iterations += r.iterations;
  if (!r.collision) return false;
  report.contact = true;
  report.primitive = r.primitive;
  report.proxy = r.projection.cast<float>();
  report.depth = static_cast<float>(r.distance);
  report.primitive_normal = r.normal.cast<float>();
  const Vec3f pn = unit_or(report.primitive_normal, Vec3f::UnitZ());
  if (r.primitive.kind == PrimitiveKind::kFace) {
    report.normal = pn;
  } else {
    const Vec3d d = r.projection - hip.cast<double>();
    const double len = d.norm();
    report.normal = len > 0 ? Vec3f((d / len).cast<float>()) : pn;
  }
  report.support_vertices = r.support_vertices;
  for (int i = 0; i < 3; ++i) report.support_weights[i] = static_cast<float>(r.support_weights[i]);
  return true;
}

ContactReport HybridDetector::finish(ContactReport report) noexcept {
  if (!report.contact) {
    report.primitive = {};
    report.proxy = report.hip;
  }
  in_contact_ = report.contact;
  active_ = report.primitive;
  proxy_ = report.proxy;
  last_hip_ = report.hip;
  return report;
}

ContactReport HybridDetector::detect(const Vec3f& hip) noexcept {
  ContactReport report;
  report.hip = hip;
  if (!hip.allFinite()) {
    report.proxy = proxy_;
    report.path = DetectPath::kInvalidInput;
    return report;
  }
  if (!started_) {
    reset(hip);
    report.proxy = hip;
    return report;
  }
  if (in_contact_) {
    report.path = track(active_, hip, report) ? DetectPath::kTracked : DetectPath::kReleased;
    return finish(report);
  }
  // "Whether the HIP is inside the bounding box of the mesh ... the cell that the HIP is in":
  // the box the grid partitions, which pads the mesh's to whole cells.
  FaceId face = kInvalidId;
  CellCoord cell{};
  if (grid_->cell_of(hip, cell) && first_hit(last_hip_, hip, face, report) &&
      track({PrimitiveKind::kFace, face}, hip, report))
    report.path = DetectPath::kEntered;
  return finish(report);
}

void HybridDetector::warm(const Vec3f& predicted_hip) noexcept {
  const bool started = started_, in_contact = in_contact_;
  const PrimitiveRef active = active_;
  const Vec3f proxy = proxy_, last_hip = last_hip_;
  [[maybe_unused]] const ContactReport thrown_away = detect(predicted_hip);
  started_ = started;
  in_contact_ = in_contact;
  active_ = active;
  proxy_ = proxy;
  last_hip_ = last_hip;
}

}  // namespace tangible
