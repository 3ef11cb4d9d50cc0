#include "tangible/haptics/force_model.h"

#include <algorithm>
#include <cmath>

namespace tangible {

ForceParams ForceParams::paper() {
  ForceParams p;
  p.response = CollisionResponse::kPaper;
  return p;
}

ForceParams ForceParams::smooth() {
  ForceParams p;
  p.force_shading = true;
  p.static_friction = 0.3f;
  p.dynamic_friction = 0.2f;
  p.ramp_ms = 5.0f;
  p.max_force_rate_N_per_ms = 0.9f;
  return p;
}

bool ForceParams::from_name(const std::string& name, ForceParams& out) {
  if (name == "god-object")
    out = ForceParams{};
  else if (name == "smooth")
    out = smooth();
  else if (name == "paper")
    out = paper();
  else
    return false;
  return true;
}

CollisionOptions ForceParams::collision() const {
  CollisionOptions o;
  o.response = response;
  o.god_object.force_shading = force_shading;
  o.god_object.static_friction = static_friction;
  o.god_object.dynamic_friction = dynamic_friction;
  return o;
}

ForceModel::ForceModel(const HapticMesh& mesh, const ForceParams& params) : mesh_(&mesh), params_(params) {}

void ForceModel::reset() noexcept {
  was_in_contact_ = false;
  sliding_ = false;
  contact_time_s_ = 0;
  anchor_ = Vec3f::Zero();
  last_force_ = Vec3f::Zero();
}

// Morgenbesser & Srinivasan 1996: the force direction follows the vertex normals
// interpolated at the proxy (Phong's idea applied to force).
bool ForceModel::shaded_direction(const ContactReport& c, const Vec3f& contact_dir, Vec3f& out) const noexcept {
  const HapticMesh& m = *mesh_;
  switch (c.primitive.kind) {
    case PrimitiveKind::kFace: break;
    case PrimitiveKind::kEdge:
      if (c.primitive.id >= m.edge_count() || m.on_rim(c.primitive)) return false;
      break;
    case PrimitiveKind::kVertex:
      if (c.primitive.id >= m.vertex_count() || m.on_rim(c.primitive)) return false;
      break;
    case PrimitiveKind::kNone: return false;
  }
  Vec3f n = Vec3f::Zero();
  for (int i = 0; i < 3; ++i) {
    const VertexId v = c.support_vertices[static_cast<std::size_t>(i)];
    if (v == kInvalidId || v >= m.vertex_count()) continue;
    n += c.support_weights[static_cast<std::size_t>(i)] * m.vertex_normal(v);
  }
  const float len = n.norm();
  if (!(len > 1e-6f) || !std::isfinite(len)) return false;
  n /= len;
  // Whole within 60 degrees of the contact direction, faded out linearly in the cosine to 90.
  constexpr float kFullShadingCosine = 0.5f;
  const float weight = std::min(1.0f, n.dot(contact_dir) / kFullShadingCosine);
  if (!(weight > 0)) return false;
  const Vec3f blended = weight * n + (1.0f - weight) * contact_dir;
  const float blended_len = blended.norm();
  if (!(blended_len > 1e-6f)) return false;
  out = blended / blended_len;
  return true;
}

ForceSample ForceModel::compute(const ContactReport& c, float dt_s) noexcept {
  ForceSample s;
  s.proxy = c.hip;
  if (!c.contact) {
    was_in_contact_ = false;
    contact_time_s_ = 0;
    last_force_.setZero();
    if (!c.hip.allFinite()) s.invalid = true;
    return s;
  }
  const ForceParams& p = params_;
  const bool params_ok = std::isfinite(p.stiffness_N_per_mm) && p.stiffness_N_per_mm >= 0 &&
                         std::isfinite(p.max_force_N) && p.max_force_N >= 0 && std::isfinite(p.mm_per_world_unit) &&
                         std::isfinite(p.ramp_ms) && std::isfinite(p.static_friction) &&
                         std::isfinite(p.dynamic_friction) && std::isfinite(p.max_force_rate_N_per_ms);
  if (!params_ok || !c.hip.allFinite() || !c.proxy.allFinite() || !c.normal.allFinite() || !std::isfinite(c.depth) ||
      !std::isfinite(dt_s)) {
    reset();
    s.invalid = true;
    s.proxy = c.proxy.allFinite() ? c.proxy : c.hip;
    return s;
  }

  // The contact direction: the report's, or failing that proxy - HIP.
  Vec3f dir = c.normal;
  if (!(std::abs(dir.squaredNorm() - 1.0f) < 1e-3f)) {
    const Vec3f d = c.proxy - c.hip;
    const float len = d.norm();
    dir = len > 0 ? Vec3f(d / len) : Vec3f::Zero();
  }
  Vec3f spring_dir = dir;
  if (p.force_shading && !c.proxy_resolved) {
    Vec3f shaded;
    if (shaded_direction(c, dir, shaded)) spring_dir = shaded;
  }

  const float n_per_world = p.stiffness_N_per_mm * p.mm_per_world_unit;  // N per world unit
  const float normal_N = n_per_world * std::max(0.0f, c.depth);

  // Friction on the proxy, measured from the HIP: the tangential part (to the spring
  // direction) of anchor - HIP. It does not depend on where the frictionless proxy lies, so
  // the step a proxy makes where Algorithm 1 changes face does not jerk the friction force.
  Vec3f offset = Vec3f::Zero();
  const bool friction = (p.static_friction > 0 || p.dynamic_friction > 0) && !c.proxy_resolved;
  if (friction && spring_dir.squaredNorm() > 0) {
    const float depth = std::max(0.0f, c.depth);
    const Vec3f base = c.hip + depth * spring_dir;  // the frictionless contact point along the spring
    if (!was_in_contact_) {
      anchor_ = base;
      sliding_ = false;
    }
    const Vec3f v = anchor_ - c.hip;
    offset = v - v.dot(spring_dir) * spring_dir;
    const float len = offset.norm();
    // Two cones: a stuck proxy breaks away at mu_s, a sliding one sticks again only inside
    // mu_d (otherwise a slow slide would stick and slip every few ticks).
    const float mu = sliding_ ? p.dynamic_friction : p.static_friction;
    if (n_per_world * len <= mu * normal_N) {
      s.sticking = true;
      sliding_ = false;
    } else if (len > 0) {
      offset *= std::min(1.0f, p.dynamic_friction * depth / len);
      anchor_ = base + offset;
      sliding_ = true;
    }
  }
  if (!was_in_contact_) contact_time_s_ = 0;
  contact_time_s_ += std::max(0.0f, dt_s);
  was_in_contact_ = true;
  s.ramp = p.ramp_ms > 0 ? std::min(1.0f, contact_time_s_ * 1000.0f / p.ramp_ms) : 1.0f;

  Vec3f force = s.ramp * (normal_N * spring_dir + n_per_world * offset);
  s.normal_N = s.ramp * normal_N;
  s.tangential_N = s.ramp * n_per_world * offset.norm();
  if (c.proxy_resolved && c.primitive_normal.squaredNorm() > 0) {
    // The god-object's spring split along the face it rests on: friction is its tangential part.
    const Vec3f spring = c.proxy - c.hip;
    const float along = spring.dot(c.primitive_normal);
    s.normal_N = s.ramp * n_per_world * std::max(0.0f, along);
    s.tangential_N = s.ramp * n_per_world * (spring - along * c.primitive_normal).norm();
  }
  const float mag = force.norm();
  if (!std::isfinite(mag)) {
    reset();
    s = ForceSample{};
    s.invalid = true;
    s.contact = true;
    s.proxy = c.proxy;
    return s;
  }
  if (mag > p.max_force_N) {
    force *= p.max_force_N / mag;
    s.clamped = true;
  }
  s.unlimited_force_N = force;
  if (p.max_force_rate_N_per_ms > 0) {
    const float max_step = p.max_force_rate_N_per_ms * std::max(0.0f, dt_s) * 1000.0f;
    const Vec3f change = force - last_force_;
    const float step = change.norm();
    if (step > max_step) {
      force = last_force_ + change * (max_step / step);
      s.rate_limited = true;
    }
  }
  last_force_ = force;
  s.force_N = force;
  s.proxy = c.proxy + offset;
  s.contact = true;
  return s;
}

}  // namespace tangible
