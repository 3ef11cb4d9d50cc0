#include "tangible/mesh/parallel_steps.h"

#include <array>
#include <atomic>
#include <bit>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <unordered_map>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "../support/same_arrays.h"
#include "tangible/mesh/build_haptic_mesh.h"
#include "tangible/mesh/clean.h"
#include "tangible/mesh/generate.h"

namespace tangible {
namespace {

std::uint64_t spread(std::uint64_t x) {
  x ^= x >> 31;
  x *= 0x9E3779B97F4A7C15ULL;
  return x ^ (x >> 29);
}

// Runs for_each_repeat on keys[i] (items with i % 5 == 0 left out) and checks every item
// against a first-occurrence map.
void expect_repeats_match_map(const std::vector<std::uint32_t>& keys, auto&& hash) {
  const auto n = static_cast<std::uint32_t>(keys.size());
  std::vector<std::uint32_t> first(n, kInvalidId);
  std::atomic<std::uint32_t> calls{0};
  for_each_repeat(
      n, [](std::uint32_t i) { return i % 5 != 0; }, [&](std::uint32_t i) { return hash(keys[i]); },
      [&](std::uint32_t a, std::uint32_t b) { return keys[a] == keys[b]; },
      [&](std::uint32_t i, std::uint32_t f) {
        first[i] = f;
        ++calls;
      });
  std::unordered_map<std::uint32_t, std::uint32_t> seen;
  std::uint32_t repeats = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    if (i % 5 == 0) {
      ASSERT_EQ(first[i], kInvalidId) << "item " << i;
      continue;
    }
    const auto [it, inserted] = seen.emplace(keys[i], i);
    ASSERT_EQ(first[i], inserted ? kInvalidId : it->second) << "item " << i;
    repeats += inserted ? 0 : 1;
  }
  EXPECT_EQ(calls.load(), repeats);
  EXPECT_GT(repeats, 0u);
}

TEST(ForEachRepeat, FindsTheSmallestEqualItemLikeAMap) {
  std::mt19937 rng(11);
  std::vector<std::uint32_t> keys(400000);
  for (auto& k : keys)
    k = static_cast<std::uint32_t>(rng() % 150000);  // many repeats, spread over many partitions and chunks
  expect_repeats_match_map(keys, [](std::uint32_t k) { return spread(k); });
}

TEST(ForEachRepeat, StaysExactWhenHashesCollide) {
  std::mt19937 rng(12);
  std::vector<std::uint32_t> keys(20000);
  for (auto& k : keys) k = static_cast<std::uint32_t>(rng() % 9000);
  // Four partitions and three low-bit values: long probe runs of unequal keys.
  expect_repeats_match_map(keys, [](std::uint32_t k) { return std::uint64_t{k % 4} << 62 | (k % 3); });
}

TEST(ParallelCompact, EqualsASequentialFilter) {
  std::mt19937 rng(13);
  std::vector<std::uint8_t> keep(300001);
  for (auto& k : keep) k = static_cast<std::uint8_t>(rng() % 3 == 0);
  std::vector<std::uint32_t> expected;
  for (std::uint32_t i = 0; i < keep.size(); ++i)
    if (keep[i]) expected.push_back(i);
  EXPECT_EQ(parallel_compact(static_cast<std::uint32_t>(keep.size()), [&](std::uint32_t i) { return keep[i] != 0; }),
            expected);
  EXPECT_TRUE(parallel_compact(0, [](std::uint32_t) { return true; }).empty());
}

// A sphere large enough to split into many partitions and chunks, with seams of duplicate
// vertices, quantised coordinates (unrelated vertices that coincide) and duplicate faces
// (corners rotated or mirrored) spread through the face list.
TriangleMesh large_defective_mesh() {
  TriangleMesh m = make_noisy_sphere(7, 0.05f, 21);
  split_into_duplicates(m, 0.02, 21);
  for (std::size_t i = 0; i < m.positions.size(); i += 97) m.positions[i] = std::round(m.positions[i] * 64) / 64;
  std::mt19937 rng(21);
  std::vector<std::uint32_t> faces;
  for (std::uint32_t f = 0; f < m.face_count(); ++f) {
    faces.insert(faces.end(), {m.faces[3 * f], m.faces[3 * f + 1], m.faces[3 * f + 2]});
    if (rng() % 500 == 0) {
      const std::uint32_t g = static_cast<std::uint32_t>(rng() % m.face_count());
      const std::uint32_t* t = &m.faces[3 * g];
      if (rng() % 2)
        faces.insert(faces.end(), {t[1], t[2], t[0]});
      else
        faces.insert(faces.end(), {t[0], t[2], t[1]});
    }
  }
  m.faces = faces;
  return m;
}

std::uint32_t folded_bits(float f) { return std::bit_cast<std::uint32_t>(f == 0.0f ? 0.0f : f); }

TEST(FindDuplicateVertices, EqualsAMapReferenceOnALargeMesh) {
  const TriangleMesh m = large_defective_mesh();
  std::map<std::array<std::uint32_t, 3>, std::uint32_t> first;
  std::vector<std::uint32_t> expected(m.vertex_count());
  for (std::uint32_t v = 0; v < m.vertex_count(); ++v) {
    const std::array<std::uint32_t, 3> key{folded_bits(m.positions[3 * v]), folded_bits(m.positions[3 * v + 1]),
                                           folded_bits(m.positions[3 * v + 2])};
    expected[v] = first.emplace(key, v).first->second;
  }
  EXPECT_EQ(find_duplicate_vertices(m, 0), expected);
}

TEST(CleanMesh, KeepsTheFirstOfDuplicateFacesLikeASetOnALargeMesh) {
  const TriangleMesh m = large_defective_mesh();
  const CleanResult r = clean_mesh(m);
  const std::vector<std::uint32_t> effective = find_duplicate_vertices(m, 0);
  std::set<std::array<std::uint32_t, 3>> seen;
  std::vector<std::uint32_t> kept;
  std::uint32_t duplicates = 0;
  for (std::uint32_t f = 0; f < m.face_count(); ++f) {
    std::array<std::uint32_t, 3> t{effective[m.faces[3 * f]], effective[m.faces[3 * f + 1]],
                                   effective[m.faces[3 * f + 2]]};
    std::sort(t.begin(), t.end());
    if (t[0] == t[1] || t[1] == t[2]) continue;
    const Vec3d a = m.position(t[0]).cast<double>(), b = m.position(t[1]).cast<double>(),
                c = m.position(t[2]).cast<double>();
    if ((b - a).cross(c - a).squaredNorm() == 0) continue;  // none expected on this mesh
    if (seen.insert(t).second)
      kept.push_back(f);
    else
      ++duplicates;
  }
  EXPECT_GT(duplicates, 100u);
  EXPECT_EQ(r.report.faces_removed_zero_area, 0u);
  EXPECT_EQ(r.report.faces_removed_duplicate, duplicates);
  EXPECT_EQ(r.old_face_from_new, kept);
}

template <typename T>
bool same(std::span<const T> a, std::span<const T> b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin());
}

TEST(Preprocessing, IsIdenticalOnOneThreadAndOnAll) {
  const TriangleMesh m = large_defective_mesh();
  CleanResult many = clean_mesh(m);
  TopologyReport many_report;
  const HapticMesh many_mesh = build_haptic_mesh(many.mesh, &many_report);
  CleanResult one;
  TopologyReport one_report;
  HapticMesh one_mesh;
  {
    tbb::global_control serial(tbb::global_control::max_allowed_parallelism, 1);
    one = clean_mesh(m);
    one_mesh = build_haptic_mesh(one.mesh, &one_report);
  }
  EXPECT_EQ(one.mesh.positions, many.mesh.positions);
  EXPECT_EQ(one.mesh.faces, many.mesh.faces);
  EXPECT_EQ(one.new_vertex_from_old, many.new_vertex_from_old);
  EXPECT_EQ(one.old_face_from_new, many.old_face_from_new);
  const auto& x = one_mesh.arrays();
  const auto& y = many_mesh.arrays();
  test::expect_same_mesh_arrays(x, y);
  EXPECT_EQ(x.median_edge_length, y.median_edge_length);
  EXPECT_EQ(one_report.components, many_report.components);
}

TEST(BuildHapticMesh, TakingOverTheMeshGivesTheSameArrays) {
  CleanResult c = clean_mesh(large_defective_mesh());
  TopologyReport copied_report, moved_report;
  const HapticMesh copied = build_haptic_mesh(c.mesh, &copied_report);
  const std::vector<float> positions = c.mesh.positions;
  const std::vector<std::uint32_t> faces = c.mesh.faces;
  const HapticMesh moved = build_haptic_mesh(std::move(c.mesh), &moved_report);
  EXPECT_EQ(c.mesh.vertex_count(), 0u);
  const auto& x = copied.arrays();
  const auto& y = moved.arrays();
  EXPECT_TRUE(same(y.positions, std::span<const float>(positions)));
  EXPECT_TRUE(same(y.faces, std::span<const std::uint32_t>(faces)));
  test::expect_same_mesh_arrays(x, y);
  EXPECT_EQ(x.bbox_min, y.bbox_min);
  EXPECT_EQ(x.bbox_max, y.bbox_max);
  EXPECT_EQ(copied_report.edges, moved_report.edges);
  EXPECT_EQ(copied_report.components, moved_report.components);
}

TEST(BuildHapticMesh, MedianEdgeLengthIsTheNthElement) {
  const CleanResult c = clean_mesh(large_defective_mesh());
  const HapticMesh mesh = build_haptic_mesh(c.mesh);
  std::vector<float> lengths(mesh.edge_count());
  for (EdgeId e = 0; e < mesh.edge_count(); ++e)
    lengths[e] = static_cast<float>(
        (mesh.position(mesh.edge_vertex(e, 0)).cast<double>() - mesh.position(mesh.edge_vertex(e, 1)).cast<double>())
            .norm());
  std::nth_element(lengths.begin(), lengths.begin() + lengths.size() / 2, lengths.end());
  EXPECT_EQ(mesh.median_edge_length(), lengths[lengths.size() / 2]);
}

TEST(BuildHapticMesh, CountsComponentsLikeABreadthFirstSearch) {
  // Three separate spheres.
  TriangleMesh m;
  for (std::uint32_t s = 0; s < 3; ++s) {
    const TriangleMesh part = make_noisy_sphere(5, 0.05f, 30 + s);
    const std::uint32_t base = m.vertex_count();
    for (std::uint32_t v = 0; v < part.vertex_count(); ++v)
      m.positions.insert(m.positions.end(), {part.positions[3 * v] + 3.0f * float(s), part.positions[3 * v + 1],
                                             part.positions[3 * v + 2]});
    for (std::uint32_t i : part.faces) m.faces.push_back(base + i);
  }
  const CleanResult c = clean_mesh(m);
  TopologyReport report;
  const HapticMesh mesh = build_haptic_mesh(c.mesh, &report);
  std::vector<std::uint8_t> seen(mesh.face_count(), 0);
  std::uint32_t components = 0;
  for (FaceId seed = 0; seed < mesh.face_count(); ++seed) {
    if (seen[seed]) continue;
    ++components;
    std::vector<FaceId> stack{seed};
    seen[seed] = 1;
    while (!stack.empty()) {
      const FaceId f = stack.back();
      stack.pop_back();
      for (std::uint32_t i = 0; i < 3; ++i)
        for (FaceId g : mesh.faces_of_edge(mesh.face_edge(f, i)))
          if (!seen[g]) {
            seen[g] = 1;
            stack.push_back(g);
          }
    }
  }
  EXPECT_EQ(components, 3u);
  EXPECT_EQ(report.components, components);
}

}  // namespace
}  // namespace tangible
