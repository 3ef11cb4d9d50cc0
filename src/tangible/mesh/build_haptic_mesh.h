// Builds the HapticMesh from a cleaned triangle mesh: unique edges, incidence (CSR), face,
// vertex (eq. 1) and edge normals, edge classes (paper Sec. 3.2, second step).
#pragma once

#include <concepts>
#include <cstdint>
#include <type_traits>

#include "tangible/mesh/haptic_mesh.h"
#include "tangible/mesh/triangle_mesh.h"

namespace tangible {

struct TopologyReport {
  std::uint32_t edges = 0;
  std::uint32_t boundary_edges = 0;
  std::uint32_t nonmanifold_edges = 0;
  std::uint32_t inconsistent_orientation_edges = 0;
  std::uint32_t components = 0;
  std::uint32_t faces_flipped = 0;  // by orient_consistently, when asked
};

// f(name, field) for each count of a TopologyReport (const or not): how the cache stores it.
template <typename Report, typename F>
requires std::same_as<std::remove_const_t<Report>, TopologyReport>
void for_each_field(Report& r, F&& f) {
  f("edges", r.edges);
  f("boundary_edges", r.boundary_edges);
  f("nonmanifold_edges", r.nonmanifold_edges);
  f("inconsistent_orientation_edges", r.inconsistent_orientation_edges);
  f("components", r.components);
  f("faces_flipped", r.faces_flipped);
}

// `mesh` must be clean (clean_mesh): no face repeats a vertex, no zero-area face, every
// vertex used. The result owns its arrays.
HapticMesh build_haptic_mesh(const TriangleMesh& mesh, TopologyReport* report = nullptr);
// The same, taking over the mesh's arrays instead of copying them (the mesh is left empty):
// less fresh memory to fault in and a lower peak when the caller drops the mesh anyway.
HapticMesh build_haptic_mesh(TriangleMesh&& mesh, TopologyReport* report = nullptr);

// Flips faces so that orientation is consistent within each edge-connected component
// (breadth-first across manifold edges; the orientation most faces of a component already
// have is kept). Returns the number of faces flipped.
std::uint32_t orient_consistently(TriangleMesh& mesh);

}  // namespace tangible
