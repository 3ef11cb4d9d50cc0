// HIP trajectories for the collision benchmark, in world units: slow and fast sliding just
// under the surface, and strikes from above, made by casting rays at the mesh.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "collide_methods.h"

namespace tangible::bench {

struct Trajectory {
  std::string name;
  double speed_mm_per_tick = 0;
  std::vector<Vec3f> hip;
};

struct TrajectoryOptions {
  double mm_per_world_unit = 1;  // device scale
  std::uint32_t ticks = 10000;   // per trajectory
  double slow_mm_per_tick = 0.25;
  double fast_mm_per_tick = 2.5;   // the Geomagic Touch's maximum
  double depth_mm = 0.5;           // how far under the surface sliding runs
  std::uint64_t seed = 1;
};

// The device scale that fits the mesh's bounding box into the Geomagic Touch's usable
// 160 x 120 x 70 mm workspace.
double touch_scale_mm_per_unit(const HapticMesh& mesh);

// "slide-slow", "slide-fast" and "strikes"; "from above" is against the mesh's area-weighted
// mean normal.
std::vector<Trajectory> make_trajectories(const HapticModel& model, const EmbreeRayCaster& caster,
                                          const TrajectoryOptions& options);

}  // namespace tangible::bench
