// The force sent to the device from a tick's contact (paper Sec. 3.4 and beyond): a spring
// from the HIP to the proxy, with optional force shading and Coulomb friction on the proxy.
#pragma once

#include <string>

#include "tangible/collision/contact_detector.h"
#include "tangible/core/types.h"
#include "tangible/mesh/haptic_mesh.h"

namespace tangible {

struct ForceParams {
  // Which collision response gives the proxy. With the god-object, force shading and friction
  // below act in the proxy step (GodObjectOptions) and the force is the spring to the proxy.
  CollisionResponse response = CollisionResponse::kGodObject;
  float stiffness_N_per_mm = 0.5f;  // spring constant at the device
  float max_force_N = 3.3f;         // clamp (Geomagic Touch peak force)
  float ramp_ms = 0.0f;             // force rises linearly over this time when a contact starts
  float mm_per_world_unit = 1.0f;   // device scale: 1 when the device frame is the world frame
  // Force shading (Morgenbesser & Srinivasan 1996): the direction is the vertex normals
  // interpolated at the proxy, instead of the face normal.
  bool force_shading = false;
  // Coulomb friction on the proxy (friction cone): mu_s holds the proxy still, mu_d while it
  // slides. 0 and 0: no friction.
  float static_friction = 0.0f;
  float dynamic_friction = 0.0f;
  // Force-rate limit: the force sent changes by at most this much per millisecond (0: none).
  // Where the proxy jumps (a deep HIP whose nearest feature changes sides, a held proxy let
  // go), the spring's direction can turn by 90 degrees in one tick; the limit spreads that over
  // a few ticks instead of kicking the hand. An honest spring reaches it only when the HIP
  // moves into the surface faster than rate / k (1.8 m/s at 0.9 N/ms and 0.5 N/mm).
  float max_force_rate_N_per_ms = 0.0f;

  // The default (ForceParams{}): the god-object's spring, no shading, no friction, no ramp.
  // The paper: its hybrid detector's proxy; spring along the face normal on a polygon, along
  // proxy - HIP on an edge or a vertex; no shading, no friction, no ramp.
  static ForceParams paper();
  // The god-object with force shading, friction (mu_s 0.3, mu_d 0.2), a 5 ms ramp and a
  // force-rate limit of 0.9 N/ms.
  static ForceParams smooth();
  // The preset named on the command line: "god-object" (the default), "smooth" or "paper";
  // false for any other name.
  static bool from_name(const std::string& name, ForceParams& out);

  // The detector options these parameters ask for.
  CollisionOptions collision() const;
};

struct ForceSample {
  Vec3f force_N = Vec3f::Zero();            // along the world axes; the caller rotates it into the device frame
  Vec3f proxy = Vec3f::Zero();              // where to draw the cursor: the detector's proxy, moved by friction
  float normal_N = 0;                       // magnitude of the spring part along the contact direction
  float tangential_N = 0;                   // magnitude of the friction part
  float ramp = 1;                           // 0..1, the ramp factor applied
  Vec3f unlimited_force_N = Vec3f::Zero();  // the force before the rate limit (after the clamp)
  bool contact = false;
  bool sticking = false;      // friction holds the proxy
  bool clamped = false;       // |force| was cut to max_force_N
  bool rate_limited = false;  // the force-rate limit cut this tick's change
  bool invalid = false;       // NaN or Inf in the input or the result: zero force
};

// One per servo thread. compute() is noexcept and allocates nothing.
// Direction of the spring part: on a face, the face normal (shading: the interpolated vertex
// normal at the proxy); on an edge or a vertex, proxy - HIP, so that at the rim of a hole
// the cursor is pulled back, never in (shading on an interior edge or vertex: interpolated
// normal, which keeps the force continuous across the face boundaries). The shaded direction
// is used whole within 60 degrees of the contact direction and blended out linearly in its
// cosine to 90 degrees, where it is not used: a switch there would turn the force by 90
// degrees in one tick.
// Magnitude: stiffness x penetration depth (Sec. 3.4: the distmin of Algorithm 1) in mm.
// Friction: the anchor is where the proxy stuck. The tangential spring is the part of
// anchor - HIP across the spring direction; while k |tangential| <= mu_s x normal force the
// anchor stays (sticking); beyond it, the anchor is pulled along so that the tangential
// force is mu_d x normal force, and it sticks again once inside mu_d (two cones, so that a
// slow slide does not stick and slip every few ticks). The force is the normal part plus
// k x tangential. Measuring from the HIP keeps the friction force continuous where the
// frictionless proxy steps.
// Then the clamp to max_force_N, then the force-rate limit (from the last tick's force, zero
// out of contact; leaving contact drops the force at once).
class ForceModel {
 public:
  // `mesh` (for vertex normals and edge flags) must outlive the model.
  ForceModel(const HapticMesh& mesh, const ForceParams& params);

  void reset() noexcept;  // forget friction and ramp state (e.g. after a mesh change)
  ForceSample compute(const ContactReport& contact, float dt_s) noexcept;

  const ForceParams& params() const { return params_; }

 private:
  bool shaded_direction(const ContactReport& c, const Vec3f& contact_dir, Vec3f& out) const noexcept;

  const HapticMesh* mesh_;
  ForceParams params_;
  bool was_in_contact_ = false;
  bool sliding_ = false;
  float contact_time_s_ = 0;
  Vec3f anchor_ = Vec3f::Zero();
  Vec3f last_force_ = Vec3f::Zero();  // the force sent last tick (zero out of contact)
};

}  // namespace tangible
