// The immutable, preprocessed mesh that the 1 kHz loop reads: geometry, normals and
// connectivity as flat arrays (CSR, 32-bit ids), owned or memory-mapped from a .tgc cache.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>

#include "tangible/core/types.h"
#include "tangible/mesh/conventions.h"

namespace tangible {

// Bits of HapticMesh::edge_flags().
enum EdgeFlag : std::uint8_t {
  kEdgeBoundary = 1 << 0,       // exactly one incident face: outer contour or hole
  kEdgeNonManifold = 1 << 1,    // three or more incident faces
  kEdgeConvex = 1 << 2,         // two faces, the surface bends away from the normals
  kEdgeConcave = 1 << 3,        // two faces, the surface bends toward the normals
  kEdgeInconsistent = 1 << 4,   // two faces that traverse the edge in the same direction
};

class HapticMesh {
 public:
  // Every array the mesh is made of. Sizes: V vertices, F faces, E edges.
  struct Arrays {
    std::span<const float> positions;               // 3V
    std::span<const float> vertex_normals;          // 3V, angle-weighted (eq. 1)
    std::span<const std::uint32_t> faces;           // 3F vertex ids
    std::span<const float> face_normals;            // 3F, unit
    std::span<const std::uint32_t> face_edges;      // 3F edge ids (conventions.h)
    std::span<const std::uint32_t> edges;           // 2E vertex ids, v0 < v1
    std::span<const float> edge_normals;            // 3E, mean of incident face normals
    std::span<const std::uint8_t> edge_flags;       // E, EdgeFlag bits
    std::span<const std::uint32_t> vertex_face_offsets;  // V + 1
    std::span<const std::uint32_t> vertex_faces;         // 3F
    std::span<const std::uint32_t> edge_face_offsets;    // E + 1
    std::span<const std::uint32_t> edge_faces;           // sum of edge valences
    // 3F: the face across each face's edge i (conventions.h), kInvalidId where that edge is a
    // boundary or non-manifold: one read per step for the straight walk over the faces.
    std::span<const std::uint32_t> face_neighbors;
    std::array<float, 3> bbox_min{};
    std::array<float, 3> bbox_max{};
    float median_edge_length = 0;
    std::uint32_t max_vertex_valence = 0;  // most faces around one vertex
    std::uint32_t max_edge_valence = 0;    // most faces on one edge
  };

  HapticMesh() = default;
  // `owner` keeps the memory behind `arrays` alive (vectors, or a mapped cache file).
  HapticMesh(const Arrays& arrays, std::shared_ptr<const void> owner)
      : a_(arrays), owner_(std::move(owner)) {}

  const Arrays& arrays() const { return a_; }

  std::uint32_t vertex_count() const { return static_cast<std::uint32_t>(a_.positions.size() / 3); }
  std::uint32_t face_count() const { return static_cast<std::uint32_t>(a_.faces.size() / 3); }
  std::uint32_t edge_count() const { return static_cast<std::uint32_t>(a_.edges.size() / 2); }

  Vec3f position(VertexId v) const { return load3(a_.positions, v); }
  Vec3f vertex_normal(VertexId v) const { return load3(a_.vertex_normals, v); }
  Vec3f face_normal(FaceId f) const { return load3(a_.face_normals, f); }
  Vec3f edge_normal(EdgeId e) const { return load3(a_.edge_normals, e); }
  VertexId face_vertex(FaceId f, std::uint32_t corner) const { return a_.faces[3 * f + corner]; }
  EdgeId face_edge(FaceId f, std::uint32_t i) const { return a_.face_edges[3 * f + i]; }
  VertexId edge_vertex(EdgeId e, std::uint32_t end) const { return a_.edges[2 * e + end]; }
  std::uint8_t edge_flags(EdgeId e) const { return a_.edge_flags[e]; }
  FaceId face_neighbor(FaceId f, std::uint32_t i) const { return a_.face_neighbors[3 * f + i]; }

  std::span<const FaceId> faces_of_vertex(VertexId v) const {
    return a_.vertex_faces.subspan(a_.vertex_face_offsets[v],
                                   a_.vertex_face_offsets[v + 1] - a_.vertex_face_offsets[v]);
  }
  std::span<const FaceId> faces_of_edge(EdgeId e) const {
    return a_.edge_faces.subspan(a_.edge_face_offsets[e],
                                 a_.edge_face_offsets[e + 1] - a_.edge_face_offsets[e]);
  }

  // The faces a primitive lies on: a face itself (through `self`, which must outlive the
  // span), an edge's or a vertex's incident faces; empty for kNone.
  std::span<const FaceId> faces_around(PrimitiveRef p, FaceId& self) const {
    switch (p.kind) {
      case PrimitiveKind::kFace: self = p.id; return {&self, 1};
      case PrimitiveKind::kEdge: return faces_of_edge(p.id);
      case PrimitiveKind::kVertex: return faces_of_vertex(p.id);
      case PrimitiveKind::kNone: break;
    }
    return {};
  }

  Vec3f bbox_min() const { return {a_.bbox_min[0], a_.bbox_min[1], a_.bbox_min[2]}; }
  Vec3f bbox_max() const { return {a_.bbox_max[0], a_.bbox_max[1], a_.bbox_max[2]}; }
  float median_edge_length() const { return a_.median_edge_length; }

  // Bytes of all arrays (the resident size of the mesh).
  std::size_t bytes() const {
    return a_.positions.size_bytes() + a_.vertex_normals.size_bytes() + a_.faces.size_bytes() +
           a_.face_normals.size_bytes() + a_.face_edges.size_bytes() + a_.edges.size_bytes() +
           a_.edge_normals.size_bytes() + a_.edge_flags.size_bytes() + a_.vertex_face_offsets.size_bytes() +
           a_.vertex_faces.size_bytes() + a_.edge_face_offsets.size_bytes() + a_.edge_faces.size_bytes() +
           a_.face_neighbors.size_bytes();
  }

  // The most faces around one vertex / on one edge: bound the tracker's neighbour scan.
  std::uint32_t max_vertex_valence() const { return a_.max_vertex_valence; }
  std::uint32_t max_edge_valence() const { return a_.max_edge_valence; }

 private:
  static Vec3f load3(std::span<const float> s, std::uint32_t i) { return {s[3 * i], s[3 * i + 1], s[3 * i + 2]}; }
  Arrays a_;
  std::shared_ptr<const void> owner_;
};

}  // namespace tangible
