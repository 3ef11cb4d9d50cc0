// Meshes the project makes itself: a noisy subdivided sphere for the demo and tests, 1-to-4
// subdivision to scale real meshes up for benchmarks, and seams of exact duplicate vertices.
#pragma once

#include <cstdint>

#include "tangible/mesh/triangle_mesh.h"

namespace tangible {

// An icosphere of radius 1 after `subdivisions` 1-to-4 steps (20 * 4^s faces), each vertex
// moved radially by up to `noise` (relative), deterministic for a seed. Shared vertices.
TriangleMesh make_noisy_sphere(std::uint32_t subdivisions, float noise, std::uint64_t seed);

// Every triangle split into 4 through its edge midpoints (midpoints shared between faces).
TriangleMesh subdivide_1to4(const TriangleMesh& mesh);

// Splits about `fraction` of the vertices into exact duplicates: for each chosen vertex, a
// copy is appended and about half of its faces are moved to the copy, as reconstruction
// seams leave them. Returns the number of duplicates made.
std::uint32_t split_into_duplicates(TriangleMesh& mesh, double fraction, std::uint64_t seed);

}  // namespace tangible
