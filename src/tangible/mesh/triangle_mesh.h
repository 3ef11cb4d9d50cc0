// The raw triangle soup as read from a file, before any preprocessing.
// Positions as packed float triples, faces as packed uint32 triples (x0 y0 z0 x1 ...).
#pragma once

#include <cstdint>
#include <vector>

#include "tangible/core/types.h"

namespace tangible {

struct TriangleMesh {
  std::vector<float> positions;      // 3 floats per vertex
  std::vector<std::uint32_t> faces;  // 3 vertex ids per triangle, counter-clockwise = front

  std::uint32_t vertex_count() const { return static_cast<std::uint32_t>(positions.size() / 3); }
  std::uint32_t face_count() const { return static_cast<std::uint32_t>(faces.size() / 3); }
  Vec3f position(VertexId v) const { return {positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]}; }
};

}  // namespace tangible
