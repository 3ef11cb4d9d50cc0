#include "tangible/mesh/generate.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <unordered_map>
#include <vector>

namespace tangible {

namespace {

// Midpoint of edge (a, b), created once and shared by both faces of the edge.
class MidpointCache {
 public:
  MidpointCache(TriangleMesh& mesh, std::size_t expected) : mesh_(mesh) { ids_.reserve(expected); }
  std::uint32_t get(std::uint32_t a, std::uint32_t b) {
    const std::uint64_t key = std::uint64_t{std::min(a, b)} << 32 | std::max(a, b);
    auto [it, inserted] = ids_.try_emplace(key, mesh_.vertex_count());
    if (inserted)
      for (int i = 0; i < 3; ++i)
        mesh_.positions.push_back(0.5f *
                                  (mesh_.positions[3 * std::size_t{a} + i] + mesh_.positions[3 * std::size_t{b} + i]));
    return it->second;
  }

 private:
  TriangleMesh& mesh_;
  std::unordered_map<std::uint64_t, std::uint32_t> ids_;
};

}  // namespace

TriangleMesh subdivide_1to4(const TriangleMesh& mesh) {
  TriangleMesh out;
  out.positions = mesh.positions;
  out.positions.reserve(mesh.positions.size() + 3 * (mesh.faces.size() / 2 + 16));
  out.faces.reserve(4 * mesh.faces.size());
  MidpointCache mid(out, mesh.faces.size() / 2 + 16);
  for (std::uint32_t f = 0; f < mesh.face_count(); ++f) {
    const std::uint32_t a = mesh.faces[3 * f], b = mesh.faces[3 * f + 1], c = mesh.faces[3 * f + 2];
    const std::uint32_t ab = mid.get(a, b), bc = mid.get(b, c), ca = mid.get(c, a);
    for (std::uint32_t v : {a, ab, ca, ab, b, bc, ca, bc, c, ab, bc, ca}) out.faces.push_back(v);
  }
  return out;
}

TriangleMesh make_noisy_sphere(std::uint32_t subdivisions, float noise, std::uint64_t seed) {
  const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
  TriangleMesh mesh;
  mesh.positions = {-1, t,  0,  1, t, 0,  -1, -t, 0,  1, -t, 0, 0,  -1, t,  0,  1, t,
                    0,  -1, -t, 0, 1, -t, t,  0,  -1, t, 0,  1, -t, 0,  -1, -t, 0, 1};
  mesh.faces = {0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11, 1, 5, 9, 5, 11, 4,  11, 10, 2,  10, 7, 6, 7, 1, 8,
                3, 9,  4, 3, 4, 2, 3, 2, 6, 3, 6, 8,  3, 8,  9,  4, 9, 5, 2, 4,  11, 6,  2,  10, 8,  6, 7, 9, 8, 1};
  auto project = [](TriangleMesh& m) {
    for (std::uint32_t v = 0; v < m.vertex_count(); ++v) {
      const float len = m.position(v).norm();
      for (int i = 0; i < 3; ++i) m.positions[3 * std::size_t{v} + i] /= len;
    }
  };
  project(mesh);
  for (std::uint32_t s = 0; s < subdivisions; ++s) {
    mesh = subdivide_1to4(mesh);
    project(mesh);
  }
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> jitter(-noise, noise);
  for (std::uint32_t v = 0; v < mesh.vertex_count(); ++v) {
    const float scale = 1.0f + jitter(rng);
    for (int i = 0; i < 3; ++i) mesh.positions[3 * std::size_t{v} + i] *= scale;
  }
  return mesh;
}

std::uint32_t split_into_duplicates(TriangleMesh& mesh, double fraction, std::uint64_t seed) {
  // Faces of each vertex, to move some of them to the copy.
  const std::uint32_t V = mesh.vertex_count();
  std::vector<std::uint32_t> offsets(std::size_t{V} + 1, 0);
  for (std::uint32_t v : mesh.faces) ++offsets[v + 1];
  for (std::uint32_t v = 0; v < V; ++v) offsets[v + 1] += offsets[v];
  std::vector<std::uint32_t> corners(mesh.faces.size());  // corner index 3f + c
  {
    std::vector<std::uint32_t> cursor(offsets.begin(), offsets.end() - 1);
    for (std::uint32_t i = 0; i < mesh.faces.size(); ++i) corners[cursor[mesh.faces[i]]++] = i;
  }
  std::mt19937_64 rng(seed);
  std::bernoulli_distribution choose(fraction);
  std::uint32_t made = 0;
  for (std::uint32_t v = 0; v < V; ++v) {
    const std::uint32_t valence = offsets[v + 1] - offsets[v];
    if (valence < 2 || !choose(rng)) continue;
    const std::uint32_t copy = mesh.vertex_count();
    for (int i = 0; i < 3; ++i) mesh.positions.push_back(mesh.positions[3 * std::size_t{v} + i]);
    // Move the second half of the vertex's faces to the copy (a seam through the vertex).
    for (std::uint32_t k = offsets[v] + valence / 2; k < offsets[v + 1]; ++k) mesh.faces[corners[k]] = copy;
    ++made;
  }
  return made;
}

}  // namespace tangible
