#include "tangible/mesh/build_haptic_mesh.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cmath>
#include <deque>
#include <numeric>
#include <span>
#include <vector>

#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include "tangible/core/huge_pages.h"
#include "tangible/mesh/parallel_steps.h"

namespace tangible {

namespace {

// Owned storage behind the spans of a built HapticMesh.
struct HapticMeshStorage {
#define TANGIBLE_DECLARE_VECTOR(name, type) std::vector<type> name;
  TANGIBLE_HAPTIC_MESH_ARRAYS(TANGIBLE_DECLARE_VECTOR)
#undef TANGIBLE_DECLARE_VECTOR
};

std::span<const std::uint32_t> vertex_face_list(const HapticMeshStorage& s, std::uint32_t v) {
  return {s.vertex_faces.data() + s.vertex_face_offsets[v], s.vertex_faces.data() + s.vertex_face_offsets[v + 1]};
}

// One face's side v-other of a vertex v < other: the edge is face_edge `corner` of `face`.
struct SideOfVertex {
  std::uint32_t other;
  std::uint32_t face;
  std::uint32_t corner;
  bool operator<(const SideOfVertex& h) const { return other != h.other ? other < h.other : face < h.face; }
};

// (other, face) pairs are unique, so any sort gives the same order.
void sort_sides(std::vector<SideOfVertex>& sides) { std::sort(sides.begin(), sides.end()); }

// The sides of the faces around v whose other end is larger than v, sorted by (other, face):
// one per (edge, face) incidence of the edges grouped under their smaller vertex v.
void sides_above(const std::vector<std::uint32_t>& faces, std::span<const std::uint32_t> around, std::uint32_t v,
                 std::vector<SideOfVertex>& out) {
  out.clear();
  for (std::uint32_t f : around) {
    const std::uint32_t* t = &faces[3 * std::size_t{f}];
    const std::uint32_t c = t[0] == v ? 0 : (t[1] == v ? 1 : 2);
    const std::uint32_t next = t[(c + 1) % 3], prev = t[(c + 2) % 3];
    if (next > v) out.push_back({next, f, c});
    if (prev > v) out.push_back({prev, f, (c + 2) % 3});
  }
  sort_sides(out);
}

template <typename Body>
void parallel_range(std::uint32_t n, Body&& body) {
  tbb::parallel_for(tbb::blocked_range<std::uint32_t>(0, n, 2048), [&](const auto& r) {
    for (std::uint32_t i = r.begin(); i != r.end(); ++i) body(i);
  });
}

Vec3f position(const std::vector<float>& p, std::uint32_t i) {
  return {p[3 * std::size_t{i}], p[3 * std::size_t{i} + 1], p[3 * std::size_t{i} + 2]};
}
Vec3d load(const std::vector<float>& p, std::uint32_t i) {
  return {double(p[3 * std::size_t{i}]), double(p[3 * std::size_t{i} + 1]), double(p[3 * std::size_t{i} + 2])};
}
void store(std::vector<float>& p, std::uint32_t i, const Vec3d& v) {
  p[3 * std::size_t{i}] = static_cast<float>(v.x());
  p[3 * std::size_t{i} + 1] = static_cast<float>(v.y());
  p[3 * std::size_t{i} + 2] = static_cast<float>(v.z());
}

// Counting sort of faces by vertex: CSR with each list in increasing face order.
void build_vertex_faces(const std::vector<std::uint32_t>& faces, std::uint32_t vertex_count,
                        std::vector<std::uint32_t>& offsets, std::vector<std::uint32_t>& incident) {
  assign_prefaulted(offsets, std::size_t{vertex_count} + 1, std::uint32_t{0});
  for (std::uint32_t v : faces) ++offsets[v + 1];
  std::partial_sum(offsets.begin(), offsets.end(), offsets.begin());
  resize_prefaulted(incident, faces.size());
  // offsets[v] serves as v's cursor, ending at v + 1's start; one shift restores it.
  const auto face_count = static_cast<std::uint32_t>(faces.size() / 3);
  for (std::uint32_t f = 0; f < face_count; ++f)
    for (int c = 0; c < 3; ++c) incident[offsets[faces[3 * std::size_t{f} + c]]++] = f;
  std::copy_backward(offsets.begin(), offsets.end() - 1, offsets.end());
  offsets[0] = 0;
}

struct Bounds {
  Vec3f lo, hi;
};

// The k-th smallest of n nonnegative floats value(i), exactly what std::nth_element finds:
// their bit patterns order like the values, so a histogram of the top 16 bits (per fixed
// chunk, in parallel) names the bucket, and only that bucket is selected from.
template <typename Value>
float kth_smallest(std::uint32_t n, std::uint32_t k, Value&& value) {
  constexpr std::uint32_t kChunk = 1u << 20, kBuckets = 1u << 16;
  const std::uint32_t chunks = (n + kChunk - 1) / kChunk;
  std::vector<std::uint32_t> histograms(std::size_t{chunks} * kBuckets, 0);
  parallel_blocks(chunks, 1, [&](std::uint32_t c0, std::uint32_t c1) {
    for (std::uint32_t c = c0; c < c1; ++c) {
      std::uint32_t* h = &histograms[std::size_t{c} * kBuckets];
      for (std::uint32_t i = c * kChunk, end = std::min(n, (c + 1) * kChunk); i < end; ++i)
        ++h[std::bit_cast<std::uint32_t>(value(i)) >> 16];
    }
  });
  std::uint32_t bucket = 0, below = 0;
  for (;; ++bucket) {
    std::uint32_t count = 0;
    for (std::uint32_t c = 0; c < chunks; ++c) count += histograms[std::size_t{c} * kBuckets + bucket];
    if (below + count > k) break;
    below += count;
  }
  const std::vector<std::uint32_t> in_bucket =
      parallel_compact(n, [&](std::uint32_t i) { return std::bit_cast<std::uint32_t>(value(i)) >> 16 == bucket; });
  std::vector<float> values(in_bucket.size());
  for (std::size_t i = 0; i < in_bucket.size(); ++i) values[i] = value(in_bucket[i]);
  std::nth_element(values.begin(), values.begin() + (k - below), values.end());
  return values[k - below];
}

// The longest list of a CSR offsets array.
std::uint32_t max_run(const std::vector<std::uint32_t>& offsets) {
  const auto n = static_cast<std::uint32_t>(offsets.size() - 1);
  return tbb::parallel_reduce(
      tbb::blocked_range<std::uint32_t>(0, n, 1u << 14), std::uint32_t{0},
      [&](const tbb::blocked_range<std::uint32_t>& r, std::uint32_t m) {
        for (std::uint32_t i = r.begin(); i != r.end(); ++i) m = std::max(m, offsets[i + 1] - offsets[i]);
        return m;
      },
      [](std::uint32_t x, std::uint32_t y) { return std::max(x, y); });
}

// Edge-connected components of faces: concurrent union-find that links the larger root under
// the smaller one by compare-and-swap (parent[x] <= x always, so path halving only shortcuts
// to ancestors); the count of roots does not depend on the order of the unions.
std::uint32_t count_components(std::uint32_t F, const std::vector<std::uint32_t>& edge_face_offsets,
                               const std::vector<std::uint32_t>& edge_faces) {
  std::vector<std::uint32_t> parent;
  resize_prefaulted(parent, F);
  parallel_blocks(F, 1u << 14, [&](std::uint32_t begin, std::uint32_t end) {
    for (std::uint32_t f = begin; f < end; ++f) parent[f] = f;
  });
  auto at = [&](std::uint32_t x) { return std::atomic_ref<std::uint32_t>(parent[x]); };
  auto root = [&](std::uint32_t x) {
    while (true) {
      const std::uint32_t p = at(x).load(std::memory_order_relaxed);
      if (p == x) return x;
      const std::uint32_t g = at(p).load(std::memory_order_relaxed);
      if (g != p) at(x).store(g, std::memory_order_relaxed);
      x = g;
    }
  };
  const auto E = static_cast<std::uint32_t>(edge_face_offsets.size() - 1);
  parallel_blocks(E, 1u << 12, [&](std::uint32_t begin, std::uint32_t end) {
    for (std::uint32_t e = begin; e < end; ++e)
      for (std::uint32_t i = edge_face_offsets[e] + 1; i < edge_face_offsets[e + 1]; ++i) {
        std::uint32_t x = edge_faces[i - 1], y = edge_faces[i];
        while (true) {
          x = root(x);
          y = root(y);
          if (x == y) break;
          if (x < y) std::swap(x, y);
          std::uint32_t expected = x;
          if (at(x).compare_exchange_strong(expected, y, std::memory_order_acq_rel)) break;
        }
      }
  });
  return tbb::parallel_reduce(
      tbb::blocked_range<std::uint32_t>(0, F, 1u << 14), std::uint32_t{0},
      [&](const tbb::blocked_range<std::uint32_t>& r, std::uint32_t count) {
        for (std::uint32_t f = r.begin(); f != r.end(); ++f) count += parent[f] == f ? 1 : 0;
        return count;
      },
      [](std::uint32_t x, std::uint32_t y) { return x + y; });
}

// Builds around the mesh's arrays, already moved into s.
HapticMesh build_from_storage(std::shared_ptr<HapticMeshStorage> s, TopologyReport* report) {
  const auto V = static_cast<std::uint32_t>(s->positions.size() / 3);
  const auto F = static_cast<std::uint32_t>(s->faces.size() / 3);
  const auto& faces = s->faces;
  const auto& pos = s->positions;

  build_vertex_faces(faces, V, s->vertex_face_offsets, s->vertex_faces);

  // Face normals.
  resize_prefaulted(s->face_normals, 3 * std::size_t{F});
  parallel_range(F, [&](std::uint32_t f) {
    const Vec3d a = load(pos, faces[3 * f]), b = load(pos, faces[3 * f + 1]), c = load(pos, faces[3 * f + 2]);
    const Vec3d n = (b - a).cross(c - a);
    const double len = n.norm();
    store(s->face_normals, f, len > 0 ? Vec3d(n / len) : Vec3d(0, 0, 1));
  });

  // Unique edges: the sides of faces grouped by their smaller vertex, each group sorted;
  // edge ids follow (v0, v1) order (conventions.h). A counting pass and an emitting pass
  // over the vertex-face lists, so the ids are the same whatever the number of threads.
  // The counting pass also sums the vertex normals, angle-weighted (eq. 1, Thürmer and
  // Wüthrich), over the same faces.
  resize_prefaulted(s->vertex_normals, 3 * std::size_t{V});
  std::vector<std::uint32_t> edge_begin, side_begin;
  assign_prefaulted(edge_begin, std::size_t{V} + 1, std::uint32_t{0});
  assign_prefaulted(side_begin, std::size_t{V} + 1, std::uint32_t{0});
  tbb::parallel_for(tbb::blocked_range<std::uint32_t>(0, V, 2048), [&](const auto& r) {
    std::vector<SideOfVertex> sides;
    for (std::uint32_t v = r.begin(); v != r.end(); ++v) {
      const std::span<const std::uint32_t> around = vertex_face_list(*s, v);
      Vec3d sum = Vec3d::Zero();
      const Vec3d p = load(pos, v);
      sides.clear();
      for (std::uint32_t f : around) {
        const std::uint32_t* t = &faces[3 * std::size_t{f}];
        const std::uint32_t c = t[0] == v ? 0 : (t[1] == v ? 1 : 2);
        const std::uint32_t next = t[(c + 1) % 3], prev = t[(c + 2) % 3];
        const Vec3d e1 = load(pos, next) - p;
        const Vec3d e2 = load(pos, prev) - p;
        const double angle = std::atan2(e1.cross(e2).norm(), e1.dot(e2));
        sum += angle * load(s->face_normals, f);
        if (next > v) sides.push_back({next, f, c});
        if (prev > v) sides.push_back({prev, f, (c + 2) % 3});
      }
      const double len = sum.norm();
      store(s->vertex_normals, v,
            len > 0 ? Vec3d(sum / len) : (!around.empty() ? load(s->face_normals, around[0]) : Vec3d(0, 0, 1)));
      sort_sides(sides);
      std::uint32_t unique = 0;
      for (std::size_t k = 0; k < sides.size(); ++k) unique += (k == 0 || sides[k].other != sides[k - 1].other) ? 1 : 0;
      edge_begin[v + 1] = unique;
      side_begin[v + 1] = static_cast<std::uint32_t>(sides.size());
    }
  });
  std::partial_sum(edge_begin.begin(), edge_begin.end(), edge_begin.begin());
  std::partial_sum(side_begin.begin(), side_begin.end(), side_begin.begin());
  const std::uint32_t E = edge_begin[V];
  resize_prefaulted(s->edges, 2 * std::size_t{E});
  resize_prefaulted(s->edge_face_offsets, std::size_t{E} + 1);
  resize_prefaulted(s->face_edges, faces.size());
  resize_prefaulted(s->edge_faces, faces.size());  // every side is one (edge, face) incidence
  resize_prefaulted(s->edge_normals, 3 * std::size_t{E});
  resize_prefaulted(s->edge_flags, E);
  std::vector<float> lengths;
  resize_prefaulted(lengths, E);
  s->edge_face_offsets[E] = static_cast<std::uint32_t>(faces.size());
  // The emitting pass also finds each edge's normal and class while its faces are at hand.
  tbb::parallel_for(tbb::blocked_range<std::uint32_t>(0, V, 2048), [&](const auto& r) {
    std::vector<SideOfVertex> sides;
    for (std::uint32_t v = r.begin(); v != r.end(); ++v) {
      sides_above(faces, vertex_face_list(*s, v), v, sides);
      std::uint32_t e = edge_begin[v] - 1;
      const std::uint32_t h0 = side_begin[v];
      const auto count = static_cast<std::uint32_t>(sides.size());
      for (std::uint32_t k = 0; k < count;) {
        std::uint32_t k_end = k + 1;
        while (k_end < count && sides[k_end].other == sides[k].other) ++k_end;
        ++e;
        const std::uint32_t v1 = sides[k].other;
        s->edges[2 * std::size_t{e}] = v;
        s->edges[2 * std::size_t{e} + 1] = v1;
        s->edge_face_offsets[e] = h0 + k;
        Vec3d sum = Vec3d::Zero();
        for (std::uint32_t j = k; j < k_end; ++j) {
          s->face_edges[3 * std::size_t{sides[j].face} + sides[j].corner] = e;
          s->edge_faces[h0 + j] = sides[j].face;  // groups are in edge order, faces sorted within
          sum += load(s->face_normals, sides[j].face);
        }
        const double len = sum.norm();
        store(s->edge_normals, e, len > 1e-12 ? Vec3d(sum / len) : load(s->face_normals, sides[k].face));
        std::uint8_t flags = 0;
        const std::uint32_t valence = k_end - k;
        if (valence == 1) flags |= kEdgeBoundary;
        if (valence >= 3) flags |= kEdgeNonManifold;
        if (valence == 2) {
          // A face traverses the edge v -> v1 where its side starts at v.
          const SideOfVertex& s1 = sides[k];
          const SideOfVertex& s2 = sides[k + 1];
          const bool forward1 = faces[3 * std::size_t{s1.face} + s1.corner] == v;
          const bool forward2 = faces[3 * std::size_t{s2.face} + s2.corner] == v;
          if (forward1 == forward2) flags |= kEdgeInconsistent;
          // Convex where the far corner of f2 lies behind f1's plane.
          const std::uint32_t opposite2 = faces[3 * std::size_t{s2.face} + (s2.corner + 2) % 3];
          const double side = load(s->face_normals, s1.face).dot(load(pos, opposite2) - load(pos, v));
          if (side < 0) flags |= kEdgeConvex;
          if (side > 0) flags |= kEdgeConcave;
        }
        s->edge_flags[e] = flags;
        lengths[e] = static_cast<float>((load(pos, v) - load(pos, v1)).norm());
        k = k_end;
      }
    }
  });

  // The face across each edge, where the edge has exactly two.
  resize_prefaulted(s->face_neighbors, faces.size());
  parallel_blocks(F, 1u << 12, [&](std::uint32_t begin, std::uint32_t end) {
    for (std::uint32_t f = begin; f < end; ++f)
      for (std::uint32_t i = 0; i < 3; ++i) {
        const std::uint32_t e = s->face_edges[3 * std::size_t{f} + i];
        const std::uint32_t at = s->edge_face_offsets[e];
        std::uint32_t across = kInvalidId;
        if (s->edge_face_offsets[e + 1] - at == 2) {
          const std::uint32_t g = s->edge_faces[at] == f ? s->edge_faces[at + 1] : s->edge_faces[at];
          if (g != f) across = g;
        }
        s->face_neighbors[3 * std::size_t{f} + i] = across;
      }
  });

  HapticMesh::Arrays a;
#define TANGIBLE_VIEW_VECTOR(name, type) a.name = s->name;
  TANGIBLE_HAPTIC_MESH_ARRAYS(TANGIBLE_VIEW_VECTOR)
#undef TANGIBLE_VIEW_VECTOR
  if (V > 0) {
    const Bounds b = tbb::parallel_reduce(
        tbb::blocked_range<std::uint32_t>(0, V, 1u << 14), Bounds{position(pos, 0), position(pos, 0)},
        [&](const tbb::blocked_range<std::uint32_t>& r, Bounds acc) {
          for (std::uint32_t v = r.begin(); v != r.end(); ++v) {
            acc.lo = acc.lo.cwiseMin(position(pos, v));
            acc.hi = acc.hi.cwiseMax(position(pos, v));
          }
          return acc;
        },
        [](Bounds x, const Bounds& y) {
          return Bounds{x.lo.cwiseMin(y.lo), x.hi.cwiseMax(y.hi)};
        });
    a.bbox_min = {b.lo.x(), b.lo.y(), b.lo.z()};
    a.bbox_max = {b.hi.x(), b.hi.y(), b.hi.z()};
  }
  if (E > 0) {
    a.median_edge_length = kth_smallest(E, E / 2, [&](std::uint32_t e) { return lengths[e]; });
  }
  a.max_vertex_valence = max_run(s->vertex_face_offsets);
  a.max_edge_valence = max_run(s->edge_face_offsets);

  if (report != nullptr) {
    report->edges = E;
    const std::array<std::uint32_t, 3> counts = tbb::parallel_reduce(
        tbb::blocked_range<std::uint32_t>(0, E, 1u << 14), std::array<std::uint32_t, 3>{},
        [&](const tbb::blocked_range<std::uint32_t>& r, std::array<std::uint32_t, 3> c) {
          for (std::uint32_t e = r.begin(); e != r.end(); ++e) {
            const std::uint8_t f = s->edge_flags[e];
            c[0] += (f & kEdgeBoundary) ? 1 : 0;
            c[1] += (f & kEdgeNonManifold) ? 1 : 0;
            c[2] += (f & kEdgeInconsistent) ? 1 : 0;
          }
          return c;
        },
        [](std::array<std::uint32_t, 3> x, const std::array<std::uint32_t, 3>& y) {
          for (int i = 0; i < 3; ++i) x[i] += y[i];
          return x;
        });
    report->boundary_edges = counts[0];
    report->nonmanifold_edges = counts[1];
    report->inconsistent_orientation_edges = counts[2];
    report->components = count_components(F, s->edge_face_offsets, s->edge_faces);
  }
  return HapticMesh(a, std::move(s));
}

}  // namespace

HapticMesh build_haptic_mesh(const TriangleMesh& mesh, TopologyReport* report) {
  auto s = std::make_shared<HapticMeshStorage>();
  resize_prefaulted(s->positions, mesh.positions.size());
  resize_prefaulted(s->faces, mesh.faces.size());
  parallel_blocks(mesh.face_count(), 1u << 14, [&](std::uint32_t begin, std::uint32_t end) {
    std::copy(mesh.faces.begin() + 3 * std::ptrdiff_t{begin}, mesh.faces.begin() + 3 * std::ptrdiff_t{end},
              s->faces.begin() + 3 * std::ptrdiff_t{begin});
  });
  parallel_blocks(mesh.vertex_count(), 1u << 14, [&](std::uint32_t begin, std::uint32_t end) {
    std::copy(mesh.positions.begin() + 3 * std::ptrdiff_t{begin}, mesh.positions.begin() + 3 * std::ptrdiff_t{end},
              s->positions.begin() + 3 * std::ptrdiff_t{begin});
  });
  return build_from_storage(std::move(s), report);
}

HapticMesh build_haptic_mesh(TriangleMesh&& mesh, TopologyReport* report) {
  auto s = std::make_shared<HapticMeshStorage>();
  s->positions = std::move(mesh.positions);
  s->faces = std::move(mesh.faces);
  mesh = {};
  return build_from_storage(std::move(s), report);
}

std::uint32_t orient_consistently(TriangleMesh& mesh) {
  const HapticMesh topology = build_haptic_mesh(mesh);
  const std::uint32_t F = mesh.face_count();
  // flip[f]: 1 to reverse face f. Breadth-first across manifold edges from each component's
  // smallest face; then the component keeps the orientation most of its faces have.
  std::vector<std::int8_t> flip(F, -1);
  std::deque<std::uint32_t> queue;
  auto traverses_forward = [&](std::uint32_t f, std::uint32_t v0, std::uint32_t v1) {
    for (std::uint32_t c = 0; c < 3; ++c)
      if (mesh.faces[3 * f + c] == v0 && mesh.faces[3 * f + (c + 1) % 3] == v1) return true;
    return false;
  };
  std::uint32_t flipped = 0;
  std::vector<std::uint32_t> component;
  for (std::uint32_t seed = 0; seed < F; ++seed) {
    if (flip[seed] >= 0) continue;
    flip[seed] = 0;
    queue.push_back(seed);
    component.clear();
    std::size_t component_flips = 0;
    while (!queue.empty()) {
      const std::uint32_t f = queue.front();
      queue.pop_front();
      component.push_back(f);
      component_flips += flip[f] == 1 ? 1 : 0;
      for (std::uint32_t i = 0; i < 3; ++i) {
        const EdgeId e = topology.face_edge(f, i);
        const auto incident = topology.faces_of_edge(e);
        if (incident.size() != 2) continue;
        const std::uint32_t g = incident[0] == f ? incident[1] : incident[0];
        if (flip[g] >= 0) continue;
        const std::uint32_t v0 = topology.edge_vertex(e, 0), v1 = topology.edge_vertex(e, 1);
        const bool f_forward = traverses_forward(f, v0, v1) != (flip[f] == 1);
        const bool g_forward = traverses_forward(g, v0, v1);
        // Consistent neighbours traverse the shared edge in opposite directions.
        flip[g] = (f_forward == g_forward) ? 1 : 0;
        queue.push_back(g);
      }
    }
    // Keep the orientation most of the component already has.
    if (2 * component_flips > component.size())
      for (std::uint32_t f : component) flip[f] = static_cast<std::int8_t>(1 - flip[f]);
  }
  for (std::uint32_t f = 0; f < F; ++f)
    if (flip[f] == 1) {
      std::swap(mesh.faces[3 * f + 1], mesh.faces[3 * f + 2]);
      ++flipped;
    }
  return flipped;
}

}  // namespace tangible
