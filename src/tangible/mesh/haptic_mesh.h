// The immutable, preprocessed mesh that the 1 kHz loop reads: geometry, normals and
// connectivity as flat arrays (CSR, 32-bit ids), owned or memory-mapped from a .tgc cache.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>

#include "tangible/core/array_list.h"
#include "tangible/core/types.h"
#include "tangible/mesh/conventions.h"

// Every array of a HapticMesh, once: X(name, element type). It declares HapticMesh::Arrays
// and drives everything that walks all of them (resident size, prefault, build storage, cache).
#define TANGIBLE_HAPTIC_MESH_ARRAYS(X)                                                          \
  X(positions, float)                   /* 3V */                                                \
  X(vertex_normals, float)              /* 3V, angle-weighted (eq. 1) */                        \
  X(faces, std::uint32_t)               /* 3F vertex ids */                                     \
  X(face_normals, float)                /* 3F, unit */                                          \
  X(face_edges, std::uint32_t)          /* 3F edge ids (conventions.h) */                       \
  X(edges, std::uint32_t)               /* 2E vertex ids, v0 < v1 */                            \
  X(edge_normals, float)                /* 3E, mean of incident face normals */                 \
  X(edge_flags, std::uint8_t)           /* E, EdgeFlag bits */                                  \
  X(vertex_face_offsets, std::uint32_t) /* V + 1 */                                             \
  X(vertex_faces, std::uint32_t)        /* 3F */                                                \
  X(edge_face_offsets, std::uint32_t)   /* E + 1 */                                             \
  X(edge_faces, std::uint32_t)          /* sum of edge valences */                              \
  /* 3F: the face across each face's edge i (conventions.h), kInvalidId where that edge is a */ \
  /* boundary or non-manifold: one read per step for the straight walk over the faces. */       \
  X(face_neighbors, std::uint32_t)

namespace tangible {

// Bits of HapticMesh::edge_flags().
enum EdgeFlag : std::uint8_t {
  kEdgeBoundary = 1 << 0,      // exactly one incident face: outer contour or hole
  kEdgeNonManifold = 1 << 1,   // three or more incident faces
  kEdgeConvex = 1 << 2,        // two faces, the surface bends away from the normals
  kEdgeConcave = 1 << 3,       // two faces, the surface bends toward the normals
  kEdgeInconsistent = 1 << 4,  // two faces that traverse the edge in the same direction
};

class HapticMesh {
 public:
  // Every array the mesh is made of, in the cache's section order. Sizes: V vertices, F faces,
  // E edges.
  struct Arrays {
    TANGIBLE_HAPTIC_MESH_ARRAYS(TANGIBLE_DECLARE_ARRAY)
    std::array<float, 3> bbox_min{};
    std::array<float, 3> bbox_max{};
    float median_edge_length = 0;
    std::uint32_t max_vertex_valence = 0;  // most faces around one vertex
    std::uint32_t max_edge_valence = 0;    // most faces on one edge

    // f(name, span) for each array above, in order: the one loop behind the resident size,
    // the servo loop's prefault and the cache's sections.
    TANGIBLE_FOR_EACH_ARRAY(TANGIBLE_HAPTIC_MESH_ARRAYS)
  };

  HapticMesh() = default;
  // `owner` keeps the memory behind `arrays` alive (vectors, or a mapped cache file).
  HapticMesh(const Arrays& arrays, std::shared_ptr<const void> owner) : a_(arrays), owner_(std::move(owner)) {}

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
    return a_.edge_faces.subspan(a_.edge_face_offsets[e], a_.edge_face_offsets[e + 1] - a_.edge_face_offsets[e]);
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

  // The stored normal of a primitive: a face's, an edge's or a vertex's; zero for kNone.
  Vec3f normal_of(PrimitiveRef p) const {
    switch (p.kind) {
      case PrimitiveKind::kFace: return face_normal(p.id);
      case PrimitiveKind::kEdge: return edge_normal(p.id);
      case PrimitiveKind::kVertex: return vertex_normal(p.id);
      case PrimitiveKind::kNone: break;
    }
    return Vec3f::Zero();
  }

  // Whether an edge is a rim: where the surface is not a two-sided patch across it (a
  // boundary or a non-manifold edge), so vertex normals there do not describe one surface.
  bool is_rim_edge(EdgeId e) const { return (a_.edge_flags[e] & (kEdgeBoundary | kEdgeNonManifold)) != 0; }
  // Whether a primitive lies on a rim: a rim edge, or a vertex at the end of one.
  bool on_rim(PrimitiveRef p) const {
    if (p.kind == PrimitiveKind::kEdge) return is_rim_edge(p.id);
    if (p.kind != PrimitiveKind::kVertex) return false;
    for (const FaceId f : faces_of_vertex(p.id))
      for (std::uint32_t i = 0; i < 3; ++i) {
        const EdgeId e = face_edge(f, i);
        if (is_rim_edge(e) && (edge_vertex(e, 0) == p.id || edge_vertex(e, 1) == p.id)) return true;
      }
    return false;
  }

  Vec3f bbox_min() const { return {a_.bbox_min[0], a_.bbox_min[1], a_.bbox_min[2]}; }
  Vec3f bbox_max() const { return {a_.bbox_max[0], a_.bbox_max[1], a_.bbox_max[2]}; }
  float median_edge_length() const { return a_.median_edge_length; }

  // Bytes of all arrays (the resident size of the mesh).
  std::size_t bytes() const {
    std::size_t n = 0;
    a_.for_each_array([&](const char*, auto s) { n += s.size_bytes(); });
    return n;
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
