// Ids, small vectors and primitive references shared by every module.
// Indices are uint32 everywhere (DESIGN.md contracts); kInvalidId replaces -1.
#pragma once

#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products

namespace tangible {

using VertexId = std::uint32_t;
using EdgeId = std::uint32_t;
using FaceId = std::uint32_t;
inline constexpr std::uint32_t kInvalidId = 0xFFFFFFFFu;

using Vec3f = Eigen::Vector3f;
using Vec3d = Eigen::Vector3d;

// A primitive of the mesh: a face, an edge or a vertex (paper Sec. 3.2).
enum class PrimitiveKind : std::uint8_t { kNone = 0, kFace = 1, kEdge = 2, kVertex = 3 };

struct PrimitiveRef {
  PrimitiveKind kind = PrimitiveKind::kNone;
  std::uint32_t id = kInvalidId;

  friend bool operator==(const PrimitiveRef&, const PrimitiveRef&) = default;
};

// "none", "face", "edge", "vertex": the names used in TRACE.csv and JSON.
const char* to_string(PrimitiveKind kind);

}  // namespace tangible
