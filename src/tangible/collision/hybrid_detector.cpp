#include "tangible/collision/hybrid_detector.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "tangible/collision/closest_feature.h"
#include "tangible/collision/ray_triangle.h"

namespace tangible {

const char* to_string(DetectPath path) {
  switch (path) {
    case DetectPath::kFree: return "free";
    case DetectPath::kEntered: return "entered";
    case DetectPath::kTracked: return "tracked";
    case DetectPath::kKept: return "kept";
    case DetectPath::kConstrained: return "constrained";
    case DetectPath::kReleased: return "released";
    case DetectPath::kInvalidInput: return "invalid_input";
  }
  return "free";
}

namespace {

// A fresh report for the same tick that keeps the work counted so far.
ContactReport work_of(const ContactReport& r) {
  ContactReport out;
  out.hip = r.hip;
  out.iterations = r.iterations;
  out.walk_steps = r.walk_steps;
  out.cells_visited = r.cells_visited;
  out.faces_tested = r.faces_tested;
  out.seed_face = r.seed_face;
  out.foot_seeded = r.foot_seeded;
  out.iteration_bound_hit = r.iteration_bound_hit;
  out.rim_searched = r.rim_searched;
  return out;
}

Vec3f unit_or(const Vec3f& n, const Vec3f& fallback) {
  const float len = n.norm();
  return len > 1e-6f ? Vec3f(n / len) : fallback;
}

bool inside_box(const Vec3f& p, const Vec3f& lo, const Vec3f& hi) {
  return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
}

}  // namespace

HybridDetector::HybridDetector(const HapticMesh& mesh, const UniformGrid& grid, const DetectorOptions& options,
                               const SurfaceCells* surface_cells)
    : mesh_(&mesh), grid_(&grid), options_(options), tracker_(mesh, options.tracker), clear_(grid) {
  if (!(options_.foot_seed_trigger_edges > 0)) return;
  const float cell_size = options_.foot_cell_edges * mesh.median_edge_length();
  if (surface_cells != nullptr && !surface_cells->empty() && surface_cells->arrays().asked_cell_size == cell_size)
    surface_cells_ = *surface_cells;  // shares the model's arrays
  else
    surface_cells_ = SurfaceCells(mesh.arrays().positions, mesh.arrays().faces, cell_size);
}

void HybridDetector::reset(const Vec3f& hip) noexcept {
  started_ = true;
  in_contact_ = false;
  held_face_ = kInvalidId;
  last_rim_miss_ = {};
  active_ = {};
  proxy_ = hip;
  last_hip_ = hip;
  side_normal_ = Vec3f::Zero();
}

// Sec. 3.3.1: grid leaves along P0 -> P1 in order; stop at the first leaf with a hit inside it.
bool HybridDetector::walk(const Vec3f& p0, const Vec3f& p1, Side side, double t_min, double t_max, Entry& out,
                          ContactReport& report) const noexcept {
  const SegmentQuery q = make_segment_query(p0, p1);
  if (!q.valid || mesh_->face_count() == 0) return false;
  const HapticMesh& m = *mesh_;
  const double tol = options_.cell_t_tolerance;
  Entry best;
  best.t = std::numeric_limits<double>::infinity();
  std::uint32_t cells = 0, tests = 0;
  grid_->walk_segment(
      p0, p1,
      [&](const GridLeaf&, std::span<const FaceId> faces, float t_enter, float t_exit) {
        ++cells;
        const double lo = std::max(t_min, static_cast<double>(t_enter) - tol);
        const double hi = static_cast<double>(t_exit) + tol;
        for (const FaceId f : faces) {
          ++tests;
          SegmentHit hit;
          if (!intersect_segment_triangle(q, m.position(m.face_vertex(f, 0)), m.position(m.face_vertex(f, 1)),
                                          m.position(m.face_vertex(f, 2)), hit, t_min, t_max))
            continue;
          if ((side == Side::kFront && !hit.front) || (side == Side::kBack && hit.front)) continue;
          if (hit.t < lo || hit.t > hi) continue;
          if (hit.t < best.t || (hit.t == best.t && f < best.face)) best = {f, hit.t};
        }
        return best.face == kInvalidId;  // keep walking until a leaf yields a hit
      },
      [this](const CellCoord& c) { return clear_.clear_block_shift(c); });
  report.cells_visited += cells;
  report.faces_tested += tests;
  if (best.face == kInvalidId) return false;
  out = best;
  return true;
}

bool HybridDetector::track_into(PrimitiveRef start, const Vec3f& hip, const Vec3f* reference, ContactReport& report,
                                std::uint32_t max_iterations) noexcept {
  std::uint32_t bound = tracker_.options().max_iterations;
  if (max_iterations > 0) bound = std::min(bound, max_iterations);
  if (options_.tick_iterations > 0) {
    const std::uint32_t left =
        options_.tick_iterations > iterations_used_ ? options_.tick_iterations - iterations_used_ : 0;
    bound = std::min(bound, std::max(left, std::max(options_.constrained_iterations, 1u)));
  }
  const TrackResult r = tracker_.track(start, hip, reference, bound);
  iterations_used_ += r.iterations;
  report.iterations += r.iterations;
  report.iteration_bound_hit = report.iteration_bound_hit || (!r.converged && !r.repeated && r.iterations >= bound);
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

// A start near the HIP after a fast move, found through the grid instead of the faces in
// between: the first face hit from behind on the way from the HIP out along the side normal,
// as far as the last tick's depth plus seed_reach times the motion, at most seed_max_edges (the
// surface right above the HIP: a segment from inside the solid leaves it through a face it meets
// from behind, and the back of a thin wall, met from its front, is passed over). Algorithm 1
// from the seed, with the same side preference, still decides.
FaceId HybridDetector::grid_seed(const Vec3f& hip, ContactReport& report) const noexcept {
  const float length = std::min((proxy_ - last_hip_).norm() + options_.seed_reach * (hip - last_hip_).norm(),
                                options_.seed_max_edges * mesh_->median_edge_length());
  if (!side_normal_.allFinite() || !(length > 0)) return kInvalidId;
  Entry above;
  if (!walk(hip, hip + length * side_normal_, Side::kBack, 0.0, 1.0, above, report)) return kInvalidId;
  return faces_the_side(above.face) ? above.face : kInvalidId;
}

bool HybridDetector::faces_the_side(FaceId f) const noexcept {
  return mesh_->face_normal(f).dot(side_normal_) >= options_.seed_min_normal_dot;
}

// A start after a move, mostly in one hash probe: the face SurfaceCells keeps for the cube of
// the HIP's expected foot (the HIP out along the side normal by the last depth, at most
// seed_max_edges median edges), if it is turned less than acos(seed_min_normal_dot) from the
// side. Where the surface bent under a fast slide, the expected foot lies off it and its cube
// is empty: then, after a move across of more than foot_probe_trigger_edges (`far`), the next
// foot_seed_probes - 1 cubes along the side normal, nearest the expected foot first and, at
// the same distance, the one farther out first (one cube out, one in, two out, ...), are
// looked up together, and the first face turned to the side is the seed. Out first: where a
// second layer lies inside the surface (a reconstruction's doubled wall), a seed on it would
// take the proxy through the surface it is on. The walk and Algorithm 1 from the seed decide;
// the normal test keeps the back of a thin wall (turned the other way) from being a start.
FaceId HybridDetector::foot_seed(const Vec3f& hip, bool far) const noexcept {
  const float depth = (proxy_ - last_hip_).norm(), reach = options_.seed_max_edges * mesh_->median_edge_length();
  if (!side_normal_.allFinite() || !(depth <= reach)) return kInvalidId;
  // The expected foot's cube alone first: on a slow slide it is the one nearly every time,
  // and a batch with the others costs more (docs/experiments/2026-12-foot-seed-probes.md).
  const FaceId at_foot = surface_cells_.face_near(hip + depth * side_normal_);
  if (at_foot != kInvalidId && faces_the_side(at_foot)) return at_foot;
  if (!far) return kInvalidId;
  std::array<Vec3f, SurfaceCells::kMaxBatch> points;
  std::array<FaceId, SurfaceCells::kMaxBatch> faces;
  const std::size_t wanted = std::clamp<std::size_t>(options_.foot_seed_probes, 1, SurfaceCells::kMaxBatch + 1) - 1;
  const float step = surface_cells_.cell_size();
  std::size_t n = 0;
  for (std::size_t k = 1; n < wanted && k <= 2 * SurfaceCells::kMaxBatch; ++k) {
    const float along = depth + (k % 2 == 1 ? 1.0f : -1.0f) * static_cast<float>((k + 1) / 2) * step;
    if (along >= 0 && along <= reach) points[n++] = hip + along * side_normal_;
  }
  surface_cells_.faces_near(std::span(points.data(), n), std::span(faces.data(), n));
  for (std::size_t i = 0; i < n; ++i)
    if (faces[i] != kInvalidId && faces_the_side(faces[i])) return faces[i];
  return kInvalidId;
}

bool HybridDetector::track_from_seed(FaceId seed, bool at_foot, const Vec3f& hip, ContactReport& report,
                                     std::uint32_t max_iterations) noexcept {
  report.seed_face = seed;
  report.foot_seeded = at_foot;
  std::uint32_t steps = 0;
  const PrimitiveRef from_seed = tracker_.walk_toward({PrimitiveKind::kFace, seed}, hip, &side_normal_, &steps);
  report.walk_steps += steps;
  return track_into(from_seed, hip, &side_normal_, report, max_iterations);
}

// The contact branch's tracking: from the previous active primitive, or after a fast move from
// where the straight walk toward the HIP ends, or from a seed first (after a move across the
// surface of foot_seed_trigger_edges the face kept for the cube of the HIP's expected foot,
// after one of seed_trigger_edges the walk out along the side normal); when Algorithm 1 finds
// no collision from a seed, the next one, the straight walk and the previous primitive are
// tried as without it, so neither the walk nor a seed ends a contact by itself.
bool HybridDetector::track_contact(const Vec3f& hip, ContactReport& report, std::uint32_t max_iterations) noexcept {
  const float edge = mesh_->median_edge_length();
  const float trigger = options_.walk_trigger_edges * edge, seed_trigger = options_.seed_trigger_edges * edge;
  const float foot_trigger = options_.foot_seed_trigger_edges * edge;
  // The seeds are for a move across the surface: the HIP's foot moves with the motion's part
  // along the side, not with a push into it (a strike), after which the active primitive is
  // still where tracking starts best.
  const Vec3f moved = hip - last_hip_;
  const float moved2 = (moved - moved.dot(side_normal_) * side_normal_).squaredNorm();
  FaceId foot = kInvalidId;
  if (foot_trigger > 0 && moved2 > foot_trigger * foot_trigger) {
    const float probe_trigger = options_.foot_probe_trigger_edges * edge;
    foot = foot_seed(hip, moved2 > probe_trigger * probe_trigger);
    if (foot != kInvalidId && track_from_seed(foot, true, hip, report, max_iterations)) return true;
  }
  if (seed_trigger > 0 && moved2 > seed_trigger * seed_trigger) {
    const FaceId seed = grid_seed(hip, report);
    if (seed != kInvalidId && seed != foot && track_from_seed(seed, false, hip, report, max_iterations)) return true;
  }
  std::uint32_t steps = 0;
  PrimitiveRef start = active_;
  if (trigger > 0 && (hip - proxy_).squaredNorm() > trigger * trigger) {
    start = tracker_.walk_toward(active_, hip, &side_normal_, &steps);
    report.walk_steps += steps;
  }
  if (track_into(start, hip, &side_normal_, report, max_iterations)) return true;
  return start != active_ && track_into(active_, hip, &side_normal_, report, max_iterations);
}

bool HybridDetector::behind_face(FaceId f, const Vec3f& p) const noexcept {
  const HapticMesh& m = *mesh_;
  const Vec3d a = m.position(m.face_vertex(f, 0)).cast<double>();
  const Vec3d n =
      (m.position(m.face_vertex(f, 1)).cast<double>() - a).cross(m.position(m.face_vertex(f, 2)).cast<double>() - a);
  return (p.cast<double>() - a).dot(n) <= 0;
}

void HybridDetector::constrain_to_face(FaceId f, const Vec3f& hip, ContactReport& report,
                                       const Vec3f* at) const noexcept {
  const HapticMesh& m = *mesh_;
  const Vec3d h = hip.cast<double>();
  const TrianglePoint tp = closest_point_on_triangle(
      at != nullptr ? at->cast<double>() : h, m.position(m.face_vertex(f, 0)).cast<double>(),
      m.position(m.face_vertex(f, 1)).cast<double>(), m.position(m.face_vertex(f, 2)).cast<double>());
  report.contact = true;
  switch (tp.region) {
    case TriangleRegion::kInterior: report.primitive = {PrimitiveKind::kFace, f}; break;
    case TriangleRegion::kEdge: report.primitive = {PrimitiveKind::kEdge, m.face_edge(f, tp.index)}; break;
    case TriangleRegion::kVertex: report.primitive = {PrimitiveKind::kVertex, m.face_vertex(f, tp.index)}; break;
  }
  report.proxy = tp.point.cast<float>();
  report.primitive_normal = m.normal_of(report.primitive);
  const Vec3f fn = unit_or(m.face_normal(f), Vec3f::UnitZ());
  const double distance = (tp.point - h).norm();
  report.depth = static_cast<float>(distance);
  if (tp.region == TriangleRegion::kInterior || !(distance > 0)) {
    report.normal = fn;
    // On a face the depth is the plane distance (the same as |proxy - HIP| for the closest point).
    if (at != nullptr) report.depth = std::max(0.0f, (report.proxy - hip).dot(fn));
  } else {
    report.normal = ((tp.point - h) / distance).cast<float>();
  }
  for (int i = 0; i < 3; ++i) {
    report.support_vertices[i] = m.face_vertex(f, static_cast<std::uint32_t>(i));
    report.support_weights[i] = static_cast<float>(tp.barycentric[i]);
  }
}

// Guard step 5: whether the straight path from -> to crosses a front face before it ends. A
// crossing within end_tolerance_edges median edges of `to` is where it ends on the surface;
// one as close before `from` still counts: `from` is a proxy rounded to float, often a hair
// behind the face it lies on, and a path that starts there into that face goes behind it.
bool HybridDetector::path_blocked(const Vec3f& from, const Vec3f& to, ContactReport& report) const noexcept {
  const float length = (to - from).norm();
  if (!(length > 0)) return false;
  const float rounding = 8 * std::numeric_limits<float>::epsilon() * from.cwiseAbs().maxCoeff();
  const float near_end = std::max(options_.end_tolerance_edges * mesh_->median_edge_length(), rounding);
  const double end = static_cast<double>(near_end / length);
  if (!(end < 1)) return false;
  Entry crossing;
  return walk(from, to, Side::kFront, -end, 1 - end, crossing, report);
}

// Guard step 1 and 3: the first front crossing of P0 -> HIP starts (or keeps) the contact.
bool HybridDetector::enter(const Vec3f& p0, const Vec3f& hip, ContactReport& report) noexcept {
  Entry e;
  if (!walk(p0, hip, Side::kFront, -options_.start_t_tolerance, 1 + options_.start_t_tolerance, e, report))
    return false;
  const Vec3f face_normal = unit_or(mesh_->face_normal(e.face), Vec3f::UnitZ());
  if (track_into({PrimitiveKind::kFace, e.face}, hip, &face_normal, report) &&
      !path_blocked(p0, report.proxy, report)) {
    if (in_contact_ && hold_on_old_side(hip, report)) return true;
    report.path = in_contact_ ? DetectPath::kKept : DetectPath::kEntered;
    side_normal_ = unit_or(report.primitive_normal, face_normal);
  } else {  // tracking found no collision, or one behind a surface: held on the crossed face
    constrain_to_face(e.face, hip, report);
    if (path_blocked(p0, report.proxy, report)) {
      // Even the face's point closest to the HIP lies behind a surface seen from P0: hold the
      // proxy where P0 -> HIP crosses the face, which nothing lies in front of.
      const Vec3f crossing = p0 + static_cast<float>(std::clamp(e.t, 0.0, 1.0)) * (hip - p0);
      constrain_to_face(e.face, hip, report, &crossing);
    }
    report.path = DetectPath::kConstrained;
    side_normal_ = face_normal;  // the side we crossed from
    held_face_ = e.face;
  }
  return true;
}

// Guard step 6: in contact, a crossing that carries the proxy onto a sheet turned away from
// the side it was on (past min_normal_dot) and behind that side's plane is a fold of the mesh
// (two sheets of a reconstruction that cross or touch), not a wall the motion ran into (the
// far wall of a narrow groove lies in front of the near one): the proxy is held on the surface
// it was on, at the point of that face closest to the HIP.
bool HybridDetector::hold_on_old_side(const Vec3f& hip, ContactReport& report) noexcept {
  if (!side_normal_.allFinite() || !(side_normal_.squaredNorm() > 0.5f)) return false;
  const Vec3f n = unit_or(report.primitive_normal, report.normal);
  if (!(n.dot(side_normal_) < options_.tracker.min_normal_dot)) return false;
  const float behind = options_.end_tolerance_edges * mesh_->median_edge_length();
  if (!((report.proxy - proxy_).dot(side_normal_) < -behind)) return false;
  // The face of the old primitive that faces the old side most.
  FaceId best = kInvalidId, self = kInvalidId;
  float best_dot = options_.tracker.min_normal_dot;
  for (const FaceId f : mesh_->faces_around(active_, self)) {
    const float d = mesh_->face_normal(f).dot(side_normal_);
    if (d >= best_dot) {
      best_dot = d;
      best = f;
    }
  }
  // Only where the HIP is behind that face (as every later tick of the hold requires), and the
  // way there from the last proxy is clear.
  if (best == kInvalidId || !behind_face(best, hip)) return false;
  ContactReport held = work_of(report);
  constrain_to_face(best, hip, held);
  if (path_blocked(proxy_, held.proxy, held)) return false;
  held.path = DetectPath::kConstrained;
  report = held;
  held_face_ = best;
  return true;
}

// Guard step 4: from a rim, look for the surface right above the HIP.
void HybridDetector::reseat_from_rim(const Vec3f& hip, ContactReport& report) noexcept {
  if (!mesh_->on_rim(report.primitive) || !(report.depth > 0) || !side_normal_.allFinite()) return;
  // Whether the search finds a closer surface depends only on these four; a HIP held still
  // on a rim (a hand at rest, the encoders reading the same counts) asks the same question
  // every tick, and a walk of hundreds of grid leaves (a deep HIP on a fine mesh) need not
  // answer it again.
  const RimSearch search{hip, side_normal_, report.primitive, report.depth};
  if (last_rim_miss_ == search) return;
  report.rim_searched = true;
  const Vec3f up_end = hip + side_normal_ * report.depth;
  Entry above;
  if (!walk(hip, up_end, Side::kBack, 0.0, 1.0, above, report)) {
    last_rim_miss_ = search;
    return;
  }
  ContactReport candidate;
  const Vec3f side = side_normal_;
  if (!track_into({PrimitiveKind::kFace, above.face}, hip, &side, candidate) || !(candidate.depth < report.depth)) {
    report.iterations += candidate.iterations;
    last_rim_miss_ = search;
    return;
  }
  Entry crossing;
  const bool blocked = walk(proxy_, candidate.proxy, Side::kFront, 0.0, 1.0, crossing, candidate);
  candidate.cells_visited += report.cells_visited;
  candidate.faces_tested += report.faces_tested;
  candidate.iterations += report.iterations;
  candidate.iteration_bound_hit = candidate.iteration_bound_hit || report.iteration_bound_hit;
  candidate.walk_steps = report.walk_steps;
  candidate.seed_face = report.seed_face;
  candidate.foot_seeded = report.foot_seeded;
  if (blocked) {
    report.cells_visited = candidate.cells_visited;
    report.faces_tested = candidate.faces_tested;
    report.iterations = candidate.iterations;
    return;
  }
  candidate.hip = report.hip;
  candidate.path = report.path;
  candidate.rim_searched = true;
  candidate.reseated = true;
  report = candidate;
}

ContactReport HybridDetector::finish(ContactReport report) noexcept {
  if (!report.contact) {
    report.primitive = {};
    report.proxy = report.hip;
    report.depth = 0;
    report.normal = Vec3f::Zero();
    report.primitive_normal = Vec3f::Zero();
    report.support_vertices = {kInvalidId, kInvalidId, kInvalidId};
    report.support_weights = {0, 0, 0};
  }
  if (report.path != DetectPath::kConstrained) held_face_ = kInvalidId;
  in_contact_ = report.contact;
  active_ = report.primitive;
  proxy_ = report.proxy;
  last_hip_ = report.hip;
  return report;
}

void HybridDetector::warm(const Vec3f& predicted_hip) noexcept {
  const TickState saved{started_, in_contact_, active_, proxy_, last_hip_, side_normal_, held_face_, last_rim_miss_};
  [[maybe_unused]] const ContactReport thrown_away = detect(predicted_hip);
  started_ = saved.started;
  in_contact_ = saved.in_contact;
  active_ = saved.active;
  proxy_ = saved.proxy;
  last_hip_ = saved.last_hip;
  side_normal_ = saved.side_normal;
  held_face_ = saved.held_face;
  last_rim_miss_ = saved.last_rim_miss;
}

ContactReport HybridDetector::detect(const Vec3f& hip) noexcept {
  ContactReport report;
  report.hip = hip;
  iterations_used_ = 0;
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

  if (!options_.guard) {  // Fig. 5 as written
    if (in_contact_) {
      report.path = track_into(active_, hip, nullptr, report) ? DetectPath::kTracked : DetectPath::kReleased;
      return finish(report);
    }
    Entry e;
    if (inside_box(hip, mesh_->bbox_min(), mesh_->bbox_max()) &&
        walk(last_hip_, hip, Side::kAny, 0.0, 1.0, e, report) &&
        track_into({PrimitiveKind::kFace, e.face}, hip, nullptr, report))
      report.path = DetectPath::kEntered;
    return finish(report);
  }

  if (in_contact_) {
    const bool held = held_face_ != kInvalidId;
    if (held ? track_into(active_, hip, &side_normal_, report, options_.constrained_iterations)
             : track_contact(hip, report, 0)) {
      report.path = DetectPath::kTracked;
      reseat_from_rim(hip, report);
      side_normal_ = unit_or(report.primitive_normal, report.normal);
      return finish(report);
    }
    if (held && behind_face(held_face_, hip)) {
      constrain_to_face(held_face_, hip, report);
      report.path = DetectPath::kConstrained;
      return finish(report);
    }
    if (!enter(proxy_, hip, report)) report.path = DetectPath::kReleased;
    return finish(report);
  }
  // Free space: the proxy is the HIP. Far from every face the motion needs no walk.
  if (!clear_.segment_is_clear(proxy_, hip)) enter(proxy_, hip, report);  // path stays kFree when nothing is crossed
  return finish(report);
}

}  // namespace tangible
