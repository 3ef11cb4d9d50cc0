// The one place that fixes edge order, winding and neighbour order for the whole project.
// Everything that builds or walks connectivity follows these rules; tests check them.
#pragma once

#include <cstdint>

namespace tangible::conventions {

// Winding: a face (a, b, c) is front-facing where (b - a) x (c - a) points; that cross
// product, normalised, is the face normal.
//
// Face edges: edge i of a face joins corner i and corner (i + 1) % 3, so face_edges[3f + i]
// is the edge (faces[3f + i], faces[3f + (i + 1) % 3]).
inline constexpr std::uint32_t face_edge_start(std::uint32_t corner) { return corner; }
inline constexpr std::uint32_t face_edge_end(std::uint32_t corner) { return (corner + 1) % 3; }

// Edges: stored with v0 < v1; edge ids are assigned in increasing (v0, v1) order, so they do
// not depend on the face order or on the number of threads.
//
// Incidence lists (faces of a vertex, faces of an edge) are sorted by increasing face id.
//
// Ties in the tracker (equal distances) go to the smaller (kind, id): face < edge < vertex.

}  // namespace tangible::conventions
