// Repairs the defects of reconstructed meshes before connectivity is built (paper Sec. 3.2,
// first step, and more): duplicate vertices, zero-area and duplicate faces, unused vertices.
#pragma once

#include <concepts>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "tangible/mesh/triangle_mesh.h"

namespace tangible {

struct CleanOptions {
  // Welding tolerance relative to the bounding-box diagonal. 0 (the default, as the paper):
  // only exactly equal positions (-0 folded to +0) are duplicates.
  double weld_eps = 0;
};

struct CleanReport {
  std::uint32_t vertices_in = 0;
  std::uint32_t faces_in = 0;
  std::uint32_t duplicate_groups = 0;                  // groups of 2+ vertices at one position
  std::uint32_t duplicate_vertices = 0;                // vertices beyond the first of each group
  std::uint32_t faces_removed_duplicate_vertices = 0;  // 2+ corners in one group (or one index twice)
  std::uint32_t faces_removed_zero_area = 0;           // collinear or coincident corners, exact test
  std::uint32_t faces_removed_duplicate = 0;           // same three vertices as an earlier face
  std::uint32_t vertices_removed_unreferenced = 0;
  std::uint32_t vertices = 0;  // after cleaning
  std::uint32_t faces = 0;
  // Set by preprocessing after the topology (fill_holes.h); not by clean_mesh.
  std::uint32_t holes_filled = 0;  // boundary loops closed
  std::uint32_t faces_added_filling_holes = 0;
  std::uint32_t vertices_added_filling_holes = 0;  // one centroid per loop of 4+ edges
};

// f(name, field) for each count of a CleanReport (const or not): how the cache stores it.
template <typename Report, typename F>
requires std::same_as<std::remove_const_t<Report>, CleanReport>
void for_each_field(Report& r, F&& f) {
  f("vertices_in", r.vertices_in);
  f("faces_in", r.faces_in);
  f("duplicate_groups", r.duplicate_groups);
  f("duplicate_vertices", r.duplicate_vertices);
  f("faces_removed_duplicate_vertices", r.faces_removed_duplicate_vertices);
  f("faces_removed_zero_area", r.faces_removed_zero_area);
  f("faces_removed_duplicate", r.faces_removed_duplicate);
  f("vertices_removed_unreferenced", r.vertices_removed_unreferenced);
  f("vertices", r.vertices);
  f("faces", r.faces);
  f("holes_filled", r.holes_filled);
  f("faces_added_filling_holes", r.faces_added_filling_holes);
  f("vertices_added_filling_holes", r.vertices_added_filling_holes);
}

struct CleanResult {
  TriangleMesh mesh;
  CleanReport report;
  // Remaps both ways, so per-vertex and per-face data can follow the mesh.
  std::vector<std::uint32_t> new_vertex_from_old;  // size vertices_in; kInvalidId if dropped
  std::vector<std::uint32_t> old_vertex_from_new;  // size vertices
  std::vector<std::uint32_t> old_face_from_new;    // size faces
};

// Weld, then drop faces that became degenerate, zero-area faces, duplicate faces (any vertex
// order, the first kept) and unreferenced vertices. In each duplicate group the smallest
// index is the effective vertex (Sec. 3.2). Parallel where it pays; the result does not
// depend on the number of threads.
CleanResult clean_mesh(const TriangleMesh& raw, const CleanOptions& options = {});

// The effective vertex of each vertex: itself, or the smallest index at the same position
// (within eps_absolute when > 0, grouping transitively). Exposed for tests.
std::vector<std::uint32_t> find_duplicate_vertices(const TriangleMesh& mesh, double eps_absolute);

}  // namespace tangible
