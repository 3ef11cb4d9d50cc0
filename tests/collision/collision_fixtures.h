// Meshes built in code for the collision and haptics tests, a brute-force closest-feature
// reference that shares no code with the tracker, and a tick loop judged by the oracle.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tangible/collision/contact_detector.h"
#include "tangible/collision/pop_through_oracle.h"
#include "tangible/prep/haptic_model.h"

namespace tangible::test {

// Preprocessed (clean, topology, grid with at most `faces_per_cell` per cell); holes left open.
HapticModel make_model(const TriangleMesh& raw, std::uint32_t faces_per_cell = 8);

// Square sheet [x0, x0 + size] x [y0, y0 + size] at height z, n x n squares of two
// triangles, front +z. Squares with (i, j) in [hole_lo, hole_hi) are left out.
TriangleMesh make_sheet(std::uint32_t n, float x0, float y0, float size, float z, std::int32_t hole_lo = -1,
                        std::int32_t hole_hi = -1);

// 8 triangles around (0,0,0) in z = 0 with rim (1,0),(1,1),(0,1),(-1,1),(-1,0),(-1,-1),(0,-1),(1,-1); front +z.
TriangleMesh make_fan();

// Closed slab [0, size]^2 x [-thickness/2, thickness/2], n x n squares on top and bottom,
// strips on the sides; outward normals.
TriangleMesh make_slab(std::uint32_t n, float size, float thickness);

// A knife fin: two sheets x = +-half_width * (1 - y / height) over z in [0, depth], meeting at
// the rim y = height (shared rim vertices), open at y = 0. n x n squares per side; outward
// normals (+x side and -x side).
TriangleMesh make_fin(std::uint32_t n, float height, float depth, float half_width);

// Two strips meeting at the line y = 0 (x in [0, length]): one in z = 0 for y in [-width, 0]
// (front +z), the other turning down (turn_deg > 0, convex ridge) or up (turn_deg < 0,
// concave crease) by |turn_deg| about the x axis. n squares along x, m across each strip.
TriangleMesh make_hinge(std::uint32_t n, std::uint32_t m, float length, float width, float turn_deg);

// Inside corner of a box: floor z = 0, walls x = 0 and y = 0, each [0,1]^2 in 2x2 squares,
// fronts facing into the positive octant.
TriangleMesh make_inside_corner();

// Three triangles sharing the edge (0,0,0)-(1,0,0), their third corners at angles 90, 210 and
// 330 degrees around the x axis.
TriangleMesh make_three_pages();

// A strip of `n` squares along x in z = 0, width 1 (for long descents).
TriangleMesh make_strip(std::uint32_t n);

EdgeId edge_between(const HapticMesh& mesh, VertexId a, VertexId b);
VertexId vertex_at(const HapticMesh& mesh, const Vec3f& p);  // kInvalidId if none

// Brute force over all faces: the closest point and the primitive it lies in (face interior,
// edge or vertex), from plane projections, segment and vertex distances computed here.
struct ReferenceFeature {
  PrimitiveRef primitive;
  Vec3d point = Vec3d::Zero();
  double distance = 0;
  double second_distance = 0;  // nearest distance to any face that does not contain `point`
};
ReferenceFeature brute_force_closest(const HapticMesh& mesh, const Vec3d& p);

// Runs `hips` through `detector`, asking the oracle at every tick. The first HIP resets.
// pop_throughs: ticks that fail PopThroughOracle::check; path_pop_throughs: ticks that fail
// check_path, the god-object's rule (the paper's proxy lies on the surface, so its chords over
// convex edges fail that one too).
struct RunStats {
  std::uint32_t ticks = 0, contact_ticks = 0, pop_throughs = 0, path_pop_throughs = 0, max_iterations = 0,
                max_cells = 0;
  std::string first_failure;  // tick and verdict of the first pop-through
};
RunStats run_and_judge(ContactDetector& detector, const PopThroughOracle& oracle, const std::vector<Vec3f>& hips);

}  // namespace tangible::test
