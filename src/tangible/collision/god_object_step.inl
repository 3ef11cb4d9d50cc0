// GodObject::detect_with: one tick of the proxy (god_object.h says what it does), on any
// answer to "the first face this segment enters from its front".
#pragma once

#include <algorithm>

namespace tangible {

template <typename FirstHit>
ContactReport GodObject::detect_with(const Vec3f& hip, FirstHit&& first_hit) noexcept {
  ContactReport report;
  report.hip = hip;
  report.proxy_resolved = true;
  if (!hip.allFinite()) {
    report.path = DetectPath::kInvalidInput;
    report.proxy = proxy();
    return report;
  }
  if (!started_) {
    reset(hip);
    report.proxy = hip;
    return report;
  }
  const bool was_in_contact = in_contact_;
  const Vec3d hip_d = hip.cast<double>();
  const Vec3d start = proxy_;
  const double tiny = 1e-9 * length_scale_;
  Vec3d p = start, goal = hip_d, target = hip_d;
  Vec3d contact_normal = Vec3d::Zero();
  Plane planes[3];
  FaceId plane_faces[3] = {kInvalidId, kInvalidId, kInvalidId};
  int count = 0, moves = 0;
  Hit last;
  for (int step = 0; step < kMaxSubSteps; ++step) {
    if ((target - p).norm() <= tiny) break;
    ++report.iterations;
    Hit hit;
    // The face the proxy rests on, entered where the proxy is already within the offset of its
    // plane: the proxy does not move this sub-step, so no other face needs asking (it only
    // becomes the constraint first).
    const FaceId resting = last.face != kInvalidId ? last.face : face_;
    const bool stays = resting != kInvalidId && test_face(resting, p, target, hit) && stop_before(p, target, hit) == p;
    if (!stays && !first_hit(p, target, hit, report)) {
      p = target;
      ++moves;
      break;
    }
    const Vec3d from = p;
    const Vec3d stop = stop_before(p, target, hit);
    if (stop != p) ++moves;
    p = stop;
    const Vec3d n = face_normal(hit.face);
    if (last.face == kInvalidId) {
      // The first contact of the tick: with force shading, the goal becomes the HIP on the
      // shaded plane through the contact.
      contact_normal = n;
      if (options_.force_shading) {
        contact_normal = shaded_normal(hit, n);
        const Vec3d on_plane = from + hit.t * (target - from) + offset_ * n;
        goal = hip_d - (hip_d - on_plane).dot(contact_normal) * contact_normal;
      }
    }
    last = hit;
    const bool known = std::find(plane_faces, plane_faces + count, hit.face) != plane_faces + count;
    if (!known) {
      if (count == 3) break;  // three constraints hold the proxy where it is
      planes[count] = constraint_of(hit.face, n);
      plane_faces[count++] = hit.face;
    }
    const Vec3d frictionless = closest_feasible(goal, p, planes, count);
    target = friction(p, frictionless, (frictionless - hip_d).dot(contact_normal));
  }
  if (moves > 1) {
    // The tick's move as one checked segment.
    Hit hit;
    if (first_hit(start, p, hit, report)) p = stop_before(start, p, hit);
  }
  const bool contact = last.face != kInvalidId;
  // In contact, step 6. The report below still names the face the uncapped move stopped at.
  if (contact) p = capped_step(start, p, hip_d);
  // The proxy is kept as the float it is reported as: next tick's segments start exactly where
  // an observer of the reports sees it (a segment grazing a face amplifies any difference).
  // The offset is several float steps, so the rounding leaves it in front of the faces it
  // stopped at. A proxy the cap stopped short may lie nearer another face than the offset; the
  // rounding leaves it within the segment test's margin of that face's plane, which still
  // counts as in front.
  p = p.cast<float>().cast<double>();
  proxy_ = p;
  last_hip_ = hip;
  in_contact_ = contact;
  face_ = contact ? last.face : kInvalidId;
  if (!contact) sliding_ = false;

  report.contact = contact;
  report.proxy = p.cast<float>();
  report.path = contact ? (was_in_contact ? DetectPath::kTracked : DetectPath::kEntered)
                        : (was_in_contact ? DetectPath::kReleased : DetectPath::kFree);
  if (contact) {
    const HapticMesh& m = *mesh_;
    const Vec3d spring = p - hip_d;
    const double depth = spring.norm();
    report.primitive = {PrimitiveKind::kFace, last.face};
    report.primitive_normal = m.face_normal(last.face);
    report.depth = static_cast<float>(depth);
    report.normal = depth > 0 ? Vec3f((spring / depth).cast<float>()) : report.primitive_normal;
    for (std::uint32_t i = 0; i < 3; ++i) {
      report.support_vertices[i] = m.face_vertex(last.face, i);
      report.support_weights[i] = static_cast<float>(last.barycentric[static_cast<int>(i)]);
    }
  }
  return report;
}

template <typename FirstHit>
void GodObject::warm_with(const Vec3f& predicted_hip, FirstHit&& first_hit) noexcept {
  const bool started = started_, in_contact = in_contact_, sliding = sliding_;
  const FaceId face = face_;
  const Vec3d proxy = proxy_;
  const Vec3f last_hip = last_hip_;
  (void)detect_with(predicted_hip, first_hit);
  started_ = started;
  in_contact_ = in_contact;
  sliding_ = sliding;
  face_ = face;
  proxy_ = proxy;
  last_hip_ = last_hip;
}

}  // namespace tangible
