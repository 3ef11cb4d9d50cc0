// Unit shapes for the cursor, the force line and the trace balls: positions (= normals for
// the sphere) as 3 floats per vertex and triangles as 3 ids each.
#pragma once

#include <cstdint>
#include <vector>

namespace tangible {

struct ShapeMesh {
  std::vector<float> positions;  // 3 per vertex
  std::vector<float> normals;    // 3 per vertex, unit
  std::vector<std::uint32_t> faces;
};

// The unit sphere about the origin, `rings` latitude bands and `segments` longitude bands.
ShapeMesh make_unit_sphere(std::uint32_t rings = 12, std::uint32_t segments = 24);
// The cylinder of radius 1 from z = 0 to z = 1, capped.
ShapeMesh make_unit_cylinder(std::uint32_t segments = 16);

}  // namespace tangible
