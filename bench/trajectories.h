// HIP trajectories for the collision benchmark, in world units: slow and fast sliding just
// under the surface, and strikes from above, made by casting rays at the mesh.
#pragma once

#include <cstdint>
#include <functional>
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
  double fast_mm_per_tick = 2.5;  // the Geomagic Touch's maximum
  double depth_mm = 0.5;          // how far under the surface sliding runs
  std::uint64_t seed = 1;
};

// The device scale that fits the mesh's bounding box into the Geomagic Touch's usable
// 160 x 120 x 70 mm workspace.
double touch_scale_mm_per_unit(const HapticMesh& mesh);

// "slide-slow", "slide-fast" and "strikes"; "from above" is against the mesh's area-weighted
// mean normal.
std::vector<Trajectory> make_trajectories(const HapticModel& model, const EmbreeRayCaster& caster,
                                          const TrajectoryOptions& options);

// The pop-through stress trajectories (issue 8), in world units, continuous (no step longer
// than max_mm_per_tick at the device), reproducible for a seed.
struct StressTrajectoryOptions {
  double mm_per_world_unit = 1;  // device scale
  std::uint32_t ticks = 100000;  // per kind
  double max_mm_per_tick = 10;   // fastest HIP step
  double slow_mm_per_tick = 1;   // slides are drawn mostly below this, the rest up to the maximum
  std::uint64_t seed = 1;
  // True when the straight move from -> to enters the surface (crosses a front face). Moves
  // between segments go around such crossings (through points outside the mesh), so that a
  // slide starts from outside and not behind another part; empty: moves go straight.
  std::function<bool(const Vec3f& from, const Vec3f& to)> enters_surface;
};

// One trajectory per kind, each `ticks` long:
//  "sweep"     straight moves between random points of the (enlarged) bounding box, 2-10 mm/tick,
//              through the mesh wherever they go;
//  "strikes"   from 5-20 mm outside along a face normal, fast into the surface (0.5-5 mm deep),
//              held a few ticks, out again;
//  "slide"     pushed 0.2-3 mm under the surface and dragged along it (a straight walk over the
//              faces, unfolded across edges; the HIP follows the interpolated vertex normal);
//  "touches"   in along a face normal from 6 median edges out, pressed 1.5 edges deep and held
//              30 ticks, slid 40 edges along the face's plane and back, out again; 0.05-8 edges a tick;
//  "boundary"  along chains of kEdgeBoundary edges, under the face and swaying over the rim;
//  "holes"     across boundary edges, from over the face to over the hole or past the border;
//  "ridges"    across, along and into kEdgeConvex edges with the largest dihedral angles;
//  "dense"     slides and strikes on the smallest faces.
// Kinds that the mesh lacks (no boundary edges, no convex edges) are left out.
std::vector<Trajectory> make_stress_trajectories(const HapticMesh& mesh, const StressTrajectoryOptions& options);

}  // namespace tangible::bench
