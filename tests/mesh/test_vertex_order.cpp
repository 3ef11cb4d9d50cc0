#include "tangible/mesh/vertex_order.h"

#include <algorithm>
#include <numeric>
#include <random>

#include <gtest/gtest.h>

#include "tangible/mesh/generate.h"

namespace tangible {
namespace {

// The mesh with its vertex ids shuffled and one unreferenced vertex added, as a reader may
// hand it over.
TriangleMesh shuffled_sphere(std::uint32_t& unreferenced) {
  TriangleMesh m = make_noisy_sphere(3, 0.01f, 7);
  const std::uint32_t n = m.vertex_count();
  std::vector<std::uint32_t> perm(n);
  std::iota(perm.begin(), perm.end(), 0u);
  std::shuffle(perm.begin(), perm.end(), std::mt19937(3));
  std::vector<float> positions(m.positions.size());
  for (std::uint32_t v = 0; v < n; ++v) std::copy_n(&m.positions[3 * v], 3, &positions[3 * std::size_t{perm[v]}]);
  for (auto& c : m.faces) c = perm[c];
  m.positions = std::move(positions);
  unreferenced = n / 2;  // put a loose vertex in the middle of the id range
  m.positions.insert(m.positions.begin() + 3 * unreferenced, {9.0f, 9.0f, 9.0f});
  for (auto& c : m.faces)
    if (c >= unreferenced) ++c;
  return m;
}

TEST(VertexOrder, NumbersVerticesByFirstUseAndKeepsTheGeometry) {
  std::uint32_t loose = 0;
  TriangleMesh m = shuffled_sphere(loose);
  const TriangleMesh before = m;
  const std::vector<std::uint32_t> old_from_new = order_vertices_by_first_use(m);

  ASSERT_EQ(m.vertex_count(), before.vertex_count());
  ASSERT_EQ(m.faces.size(), before.faces.size());
  ASSERT_EQ(old_from_new.size(), before.vertex_count());
  std::vector<std::uint32_t> sorted = old_from_new;
  std::sort(sorted.begin(), sorted.end());
  for (std::uint32_t i = 0; i < sorted.size(); ++i) ASSERT_EQ(sorted[i], i) << "not a permutation";

  // Every corner keeps its position; the corners are numbered 0, 1, 2, ... as first met.
  std::uint32_t next = 0;
  for (std::size_t i = 0; i < m.faces.size(); ++i) {
    ASSERT_EQ(m.position(m.faces[i]), before.position(before.faces[i])) << "corner " << i;
    ASSERT_EQ(old_from_new[m.faces[i]], before.faces[i]);
    ASSERT_LE(m.faces[i], next) << "corner " << i << " skips ahead";
    if (m.faces[i] == next) ++next;
  }
  // The loose vertex goes last.
  EXPECT_EQ(next, m.vertex_count() - 1);
  EXPECT_EQ(old_from_new.back(), loose);
  EXPECT_EQ(m.position(m.vertex_count() - 1), Vec3f(9, 9, 9));
}

TEST(VertexOrder, AnOrderedMeshStaysAsItIsAndAnEmptyOneIsFine) {
  TriangleMesh m = make_noisy_sphere(2, 0.01f, 1);
  order_vertices_by_first_use(m);
  const TriangleMesh once = m;
  order_vertices_by_first_use(m);
  EXPECT_EQ(m.positions, once.positions);
  EXPECT_EQ(m.faces, once.faces);

  TriangleMesh empty;
  EXPECT_TRUE(order_vertices_by_first_use(empty).empty());
}

}  // namespace
}  // namespace tangible
