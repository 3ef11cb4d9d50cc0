// The collision methods compared by `tangible-bench collide`, behind one small interface:
// the god-object on the grid and on Embree's queries; the paper's hybrid detector against
// brute force over all faces, Embree (BVH), and a grid scan in the manner of ActivePolygon,
// which keep a proxy and a contact flag the same way.
#pragma once

#include <memory>
#include <string>

#include "tangible/collision/contact_report.h"
#include "tangible/core/types.h"
#include "tangible/prep/haptic_model.h"

namespace tangible::bench {

// What a tick did, for the breakdown by path of the god-object and the hybrid detector (the
// baselines leave it empty).
struct TickWork {
  int path = -1;  // DetectPath, or -1
  std::uint32_t iterations = 0, cells = 0, tests = 0;
};

struct MethodTick {
  bool contact = false;
  Vec3f proxy = Vec3f::Zero();
  TickWork work;
};

class CollisionMethod {
 public:
  virtual ~CollisionMethod() = default;
  virtual const char* name() const = 0;
  virtual void reset(const Vec3f& hip) = 0;
  virtual MethodTick tick(const Vec3f& hip) = 0;
  // A tick at a predicted HIP whose result is thrown away, leaving the method's state as it was:
  // what the servo loop does in its spin before a deadline (HybridDetector::warm). The baselines
  // get the same, so that the warmed rows compare like with like; brute force and the grid scan
  // take longer than the spin and are not run warmed (this default does nothing).
  virtual void warm(const Vec3f& predicted_hip) { (void)predicted_hip; }
  // What the method built at start-up beyond the shared model, for the run's notes (or empty).
  virtual std::string built() const { return {}; }
};

// `model` must outlive the method. `max_travel` (world units) is the device's largest motion
// per tick, the search radius of the grid scan.
std::unique_ptr<CollisionMethod> make_hybrid_method(const HapticModel& model);
std::unique_ptr<CollisionMethod> make_brute_force_method(const HapticModel& model);
std::unique_ptr<CollisionMethod> make_embree_method(const HapticModel& model);
// The god-object on the grid, and the same step on Embree's segment queries.
std::unique_ptr<CollisionMethod> make_god_object_method(const HapticModel& model);
std::unique_ptr<CollisionMethod> make_god_object_embree_method(const HapticModel& model);
std::unique_ptr<CollisionMethod> make_grid_scan_method(const HapticModel& model, float max_travel);
// Does nothing and reports no contact: what the harness and the machine add to every tick (the
// clock, the virtual call, a process descheduled), the floor under the other rows' times.
std::unique_ptr<CollisionMethod> make_empty_tick_method();

// Embree queries for making trajectories and judging them (first hit along a ray, closest face).
class EmbreeRayCaster {
 public:
  explicit EmbreeRayCaster(const HapticModel& model);
  ~EmbreeRayCaster();
  EmbreeRayCaster(const EmbreeRayCaster&) = delete;
  EmbreeRayCaster& operator=(const EmbreeRayCaster&) = delete;
  // Nearest hit along origin + t * direction for t in (0, max_t]; false when none.
  bool cast(const Vec3f& origin, const Vec3f& direction, float max_t, float& t_hit, Vec3f& normal) const;
  // Whether p lies behind the face of the mesh closest to it (rtcPointQuery, no radius): a
  // rough judge of inside on an open, rough mesh, for counting contacts against it.
  bool behind_closest_face(const Vec3f& p) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tangible::bench
