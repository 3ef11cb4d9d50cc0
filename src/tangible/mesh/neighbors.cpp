#include "tangible/mesh/neighbors.h"

#include <algorithm>

namespace tangible {

namespace {

template <typename T>
void sort_unique(std::vector<T>& v) {
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
}

void add_face_parts(const HapticMesh& mesh, FaceId f, NeighborSet& out) {
  out.faces.push_back(f);
  for (std::uint32_t i = 0; i < 3; ++i) {
    out.edges.push_back(mesh.face_edge(f, i));
    out.vertices.push_back(mesh.face_vertex(f, i));
  }
}

}  // namespace

NeighborSet collect_neighbors(const HapticMesh& mesh, PrimitiveRef primitive) {
  NeighborSet out;
  switch (primitive.kind) {
    case PrimitiveKind::kFace:
      for (std::uint32_t i = 0; i < 3; ++i) {
        out.edges.push_back(mesh.face_edge(primitive.id, i));
        out.vertices.push_back(mesh.face_vertex(primitive.id, i));
      }
      break;
    case PrimitiveKind::kEdge:
      for (FaceId f : mesh.faces_of_edge(primitive.id)) add_face_parts(mesh, f, out);
      std::erase(out.edges, primitive.id);
      break;
    case PrimitiveKind::kVertex:
      for (FaceId f : mesh.faces_of_vertex(primitive.id)) add_face_parts(mesh, f, out);
      std::erase(out.vertices, primitive.id);
      break;
    case PrimitiveKind::kNone: break;
  }
  sort_unique(out.faces);
  sort_unique(out.edges);
  sort_unique(out.vertices);
  return out;
}

}  // namespace tangible
