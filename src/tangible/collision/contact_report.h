// What a collision tick reports, whichever response computed it (god_object.h, hybrid_detector.h).
#pragma once

#include <array>
#include <cstdint>

#include "tangible/core/types.h"

namespace tangible {

// How a tick's result came about.
enum class DetectPath : std::uint8_t {
  kFree = 0,          // no contact before, none now
  kEntered = 1,       // no contact before, contact now
  kTracked = 2,       // contact before and now
  kReleased = 3,      // contact before, none now
  kInvalidInput = 4,  // the HIP was NaN or Inf: no contact reported, state left as it was
};
const char* to_string(DetectPath path);

struct ContactReport {
  bool contact = false;
  PrimitiveRef primitive;  // the active primitive (kNone in free space)
  Vec3f hip = Vec3f::Zero();
  Vec3f proxy = Vec3f::Zero();             // where the spring pulls the HIP to; the HIP in free space
  float depth = 0;                         // penetration, world units, >= 0: plane distance on a face,
                                           // |proxy - HIP| on an edge or vertex
  Vec3f normal = Vec3f::Zero();            // unit direction the spring pushes: the face normal on a
                                           // face, (proxy - HIP) / depth on an edge or a vertex
  Vec3f primitive_normal = Vec3f::Zero();  // the HapticMesh normal of the primitive
  // The proxy as a combination of mesh vertices (force shading): face corners with their
  // barycentrics, an edge's two ends, or the vertex; unused ids are kInvalidId.
  std::array<VertexId, 3> support_vertices{kInvalidId, kInvalidId, kInvalidId};
  std::array<float, 3> support_weights{};
  std::uint32_t iterations = 0;     // Algorithm 1 passes (paper) or proxy sub-steps (god-object)
  std::uint32_t cells_visited = 0;  // grid leaves walked this tick
  std::uint32_t faces_tested = 0;   // segment-triangle tests this tick
  // The god-object's report: the proxy already holds force shading and friction, so the
  // force is the spring to it (ForceModel adds neither again).
  bool proxy_resolved = false;
  DetectPath path = DetectPath::kFree;
};

}  // namespace tangible
