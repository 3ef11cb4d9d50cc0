// Meshes made in code for the spatial tests (random soups, a noisy sphere, flat patches, fans)
// and the brute-force references the grid is checked against.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <span>
#include <tuple>
#include <vector>

#include "tangible/mesh/triangle_mesh.h"
#include "tangible/spatial/tri_box_overlap.h"
#include "tangible/spatial/uniform_grid.h"

namespace tangible::test {

inline std::uint32_t add_vertex(TriangleMesh& mesh, const Vec3f& p) {
  const std::uint32_t id = mesh.vertex_count();
  mesh.positions.insert(mesh.positions.end(), {p.x(), p.y(), p.z()});
  return id;
}

inline void add_face(TriangleMesh& mesh, std::uint32_t a, std::uint32_t b, std::uint32_t c) {
  mesh.faces.insert(mesh.faces.end(), {a, b, c});
}

inline void add_triangle(TriangleMesh& mesh, const Vec3f& a, const Vec3f& b, const Vec3f& c) {
  const std::uint32_t ia = add_vertex(mesh, a);
  const std::uint32_t ib = add_vertex(mesh, b);
  add_face(mesh, ia, ib, add_vertex(mesh, c));
}

// `count` triangles in [0, extent]^3: each has a random centre and a random size from tiny to
// about extent / 2, so some span many cells and some sit inside one.
inline TriangleMesh random_soup(std::uint32_t seed, int count, float extent) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  TriangleMesh mesh;
  for (int i = 0; i < count; ++i) {
    const float size = extent * 0.5f * std::pow(unit(rng), 3.0f);
    const Vec3f centre(unit(rng) * extent, unit(rng) * extent, unit(rng) * extent);
    Vec3f v[3];
    for (Vec3f& p : v) {
      p = centre + size * Vec3f(unit(rng) - 0.5f, unit(rng) - 0.5f, unit(rng) - 0.5f);
      p = p.cwiseMax(Vec3f::Zero()).cwiseMin(Vec3f::Constant(extent));
    }
    add_triangle(mesh, v[0], v[1], v[2]);
  }
  return mesh;
}

// An icosahedron subdivided `levels` times (20 * 4^levels faces), vertices pushed to radius
// 1 + noise * u, u uniform in [-1, 1]. Vertices are shared between faces.
inline TriangleMesh noisy_sphere(int levels, float noise, std::uint32_t seed) {
  const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
  std::vector<Vec3f> v = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                          {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  std::vector<std::uint32_t> f = {0, 11, 5,  0, 5,  1, 0, 1, 7, 0, 7,  10, 0, 10, 11, 1, 5, 9, 5, 11,
                                  4, 11, 10, 2, 10, 7, 6, 7, 1, 8, 3,  9,  4, 3,  4,  2, 3, 2, 6, 3,
                                  6, 8,  3,  8, 9,  4, 9, 5, 2, 4, 11, 6,  2, 10, 8,  6, 7, 9, 8, 1};
  for (Vec3f& p : v) p.normalize();
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> midpoints;
    const auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
      const auto key = std::minmax(a, b);
      auto it = midpoints.find(key);
      if (it != midpoints.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      const auto id = static_cast<std::uint32_t>(v.size() - 1);
      midpoints.emplace(key, id);
      return id;
    };
    std::vector<std::uint32_t> next;
    for (std::size_t i = 0; i < f.size(); i += 3) {
      const std::uint32_t a = f[i], b = f[i + 1], c = f[i + 2];
      const std::uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      next.insert(next.end(), {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca});
    }
    f = std::move(next);
  }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  TriangleMesh mesh;
  for (const Vec3f& p : v) add_vertex(mesh, p * (1.0f + noise * unit(rng)));
  mesh.faces = f;
  return mesh;
}

// An n x n grid of squares (2 n^2 triangles) covering [x0, x0 + size] x [y0, y0 + size] at height z.
inline void add_patch(TriangleMesh& mesh, float x0, float y0, float size, int n, float z) {
  const std::uint32_t base = mesh.vertex_count();
  const float step = size / static_cast<float>(n);
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      add_vertex(mesh, {x0 + step * static_cast<float>(i), y0 + step * static_cast<float>(j), z});
  const auto id = [&](int i, int j) { return base + static_cast<std::uint32_t>(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      add_face(mesh, id(i, j), id(i + 1, j), id(i + 1, j + 1));
      add_face(mesh, id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
}

inline UniformGrid build_grid(const TriangleMesh& mesh, const GridBuildOptions& options = {},
                              GridBuildReport* report = nullptr) {
  return build_uniform_grid(mesh.positions, mesh.faces, options, report);
}

using LeafKey = std::tuple<std::uint32_t, std::uint32_t, std::uint32_t, std::uint32_t, std::uint32_t, std::uint32_t,
                           std::uint32_t>;  // cell x y z, level, sub x y z
inline LeafKey leaf_key(const GridLeaf& l) {
  return {l.cell.x, l.cell.y, l.cell.z, l.level, l.sub.x, l.sub.y, l.sub.z};
}

// Every leaf of the grid's top cells [lo, hi] (all of them by default): each top cell, or
// each sub-cell of a refined one.
inline std::vector<GridLeaf> leaves_of(const UniformGrid& grid, std::array<std::uint32_t, 3> lo = {0, 0, 0},
                                       std::array<std::uint32_t, 3> hi = {~0u, ~0u, ~0u}) {
  std::vector<GridLeaf> out;
  const auto dims = grid.dims();
  for (int axis = 0; axis < 3; ++axis) hi[axis] = std::min(hi[axis], dims[axis] - 1);
  for (std::uint32_t z = lo[2]; z <= hi[2]; ++z)
    for (std::uint32_t y = lo[1]; y <= hi[1]; ++y)
      for (std::uint32_t x = lo[0]; x <= hi[0]; ++x) {
        const CellCoord c{x, y, z};
        const std::uint32_t level = grid.level_of(c);
        const std::uint32_t r = 1u << level;
        for (std::uint32_t sz = 0; sz < r; ++sz)
          for (std::uint32_t sy = 0; sy < r; ++sy)
            for (std::uint32_t sx = 0; sx < r; ++sx) out.push_back(GridLeaf{c, level, {sx, sy, sz}});
      }
  return out;
}

// Leaf -> faces, read from the grid's own arrays (non-empty leaves only).
inline std::map<LeafKey, std::vector<std::uint32_t>> grid_membership(const UniformGrid& grid) {
  std::map<LeafKey, std::vector<std::uint32_t>> out;
  grid.for_each_leaf([&](const GridLeaf& leaf, std::span<const FaceId> faces) {
    out[leaf_key(leaf)].assign(faces.begin(), faces.end());
  });
  return out;
}

inline bool face_overlaps_leaf(const UniformGrid& grid, const GridLeaf& leaf, const TriangleMesh& mesh,
                               std::uint32_t f) {
  Vec3d lo, hi;
  grid.leaf_bounds(leaf, lo, hi);
  return triangle_overlaps_box(lo, hi, mesh.position(mesh.faces[3 * f]), mesh.position(mesh.faces[3 * f + 1]),
                               mesh.position(mesh.faces[3 * f + 2]));
}

// Leaf -> faces by testing every face against every leaf of the grid (not just the leaves of
// its bounding box), with the same overlap test and leaf boxes.
inline std::map<LeafKey, std::vector<std::uint32_t>> brute_force_membership(const UniformGrid& grid,
                                                                            const TriangleMesh& mesh) {
  std::map<LeafKey, std::vector<std::uint32_t>> out;
  std::vector<Vec3d> lo(mesh.face_count()), hi(mesh.face_count());
  for (std::uint32_t f = 0; f < mesh.face_count(); ++f) {
    const Vec3d a = mesh.position(mesh.faces[3 * f]).cast<double>(),
                b = mesh.position(mesh.faces[3 * f + 1]).cast<double>(),
                c = mesh.position(mesh.faces[3 * f + 2]).cast<double>();
    lo[f] = a.cwiseMin(b).cwiseMin(c);
    hi[f] = a.cwiseMax(b).cwiseMax(c);
  }
  for (const GridLeaf& leaf : leaves_of(grid)) {
    Vec3d box_lo, box_hi;
    grid.leaf_bounds(leaf, box_lo, box_hi);
    for (std::uint32_t f = 0; f < mesh.face_count(); ++f) {
      // Disjoint boxes cannot overlap: skip those before the exact test.
      if ((lo[f].array() > box_hi.array()).any() || (hi[f].array() < box_lo.array()).any()) continue;
      if (face_overlaps_leaf(grid, leaf, mesh, f)) out[leaf_key(leaf)].push_back(f);
    }
  }
  return out;
}

}  // namespace tangible::test
