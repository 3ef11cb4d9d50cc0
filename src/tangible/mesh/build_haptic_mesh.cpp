#include "tangible/mesh/build_haptic_mesh.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <deque>
#include <numeric>
#include <vector>

#include <tbb/parallel_for.h>

#include "tangible/core/huge_pages.h"

namespace tangible {

namespace {

// Owned storage behind the spans of a built HapticMesh.
struct HapticMeshStorage {
  std::vector<float> positions, vertex_normals, face_normals, edge_normals;
  std::vector<std::uint32_t> faces, face_edges, edges, vertex_face_offsets, vertex_faces, edge_face_offsets,
      edge_faces;
  std::vector<std::uint8_t> edge_flags;
};

// One corner's outgoing edge, grouped under its smaller vertex.
struct HalfEdge {
  std::uint32_t other;  // the larger vertex
  std::uint32_t face;
  std::uint32_t corner;  // the edge is face_edge `corner` of `face`
  bool operator<(const HalfEdge& h) const { return other != h.other ? other < h.other : face < h.face; }
};

template <typename Body>
void parallel_range(std::uint32_t n, Body&& body) {
  tbb::parallel_for(tbb::blocked_range<std::uint32_t>(0, n, 2048), [&](const auto& r) {
    for (std::uint32_t i = r.begin(); i != r.end(); ++i) body(i);
  });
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
  assign_with_huge_pages(offsets, std::size_t{vertex_count} + 1, std::uint32_t{0});
  for (std::uint32_t v : faces) ++offsets[v + 1];
  std::partial_sum(offsets.begin(), offsets.end(), offsets.begin());
  resize_with_huge_pages(incident, faces.size());
  std::vector<std::uint32_t> cursor(offsets.begin(), offsets.end() - 1);
  const auto face_count = static_cast<std::uint32_t>(faces.size() / 3);
  for (std::uint32_t f = 0; f < face_count; ++f)
    for (int c = 0; c < 3; ++c) incident[cursor[faces[3 * std::size_t{f} + c]]++] = f;
}

}  // namespace

HapticMesh build_haptic_mesh(const TriangleMesh& mesh, TopologyReport* report) {
  auto s = std::make_shared<HapticMeshStorage>();
  const std::uint32_t V = mesh.vertex_count();
  const std::uint32_t F = mesh.face_count();
  resize_with_huge_pages(s->positions, mesh.positions.size());
  std::copy(mesh.positions.begin(), mesh.positions.end(), s->positions.begin());
  resize_with_huge_pages(s->faces, mesh.faces.size());
  std::copy(mesh.faces.begin(), mesh.faces.end(), s->faces.begin());
  const auto& faces = s->faces;
  const auto& pos = s->positions;

  build_vertex_faces(faces, V, s->vertex_face_offsets, s->vertex_faces);

  // Unique edges: half-edges grouped by their smaller vertex (CSR), each group sorted;
  // edge ids follow (v0, v1) order (conventions.h). Two passes so the ids are the same
  // whatever the number of threads.
  std::vector<std::uint32_t> group_offsets(std::size_t{V} + 1, 0);
  for (std::uint32_t f = 0; f < F; ++f)
    for (std::uint32_t c = 0; c < 3; ++c) {
      const std::uint32_t a = faces[3 * f + c], b = faces[3 * f + (c + 1) % 3];
      ++group_offsets[std::min(a, b) + 1];
    }
  std::partial_sum(group_offsets.begin(), group_offsets.end(), group_offsets.begin());
  std::vector<HalfEdge> half;
  resize_with_huge_pages(half, faces.size());
  {
    std::vector<std::uint32_t> cursor(group_offsets.begin(), group_offsets.end() - 1);
    for (std::uint32_t f = 0; f < F; ++f)
      for (std::uint32_t c = 0; c < 3; ++c) {
        const std::uint32_t a = faces[3 * f + c], b = faces[3 * f + (c + 1) % 3];
        half[cursor[std::min(a, b)]++] = HalfEdge{std::max(a, b), f, c};
      }
  }
  std::vector<std::uint32_t> unique_per_vertex(std::size_t{V} + 1, 0);
  parallel_range(V, [&](std::uint32_t v) {
    auto first = half.begin() + group_offsets[v], last = half.begin() + group_offsets[v + 1];
    std::sort(first, last);
    std::uint32_t unique = 0;
    for (auto it = first; it != last; ++it)
      if (it == first || it->other != (it - 1)->other) ++unique;
    unique_per_vertex[v + 1] = unique;
  });
  std::partial_sum(unique_per_vertex.begin(), unique_per_vertex.end(), unique_per_vertex.begin());
  const std::uint32_t E = unique_per_vertex[V];
  resize_with_huge_pages(s->edges, 2 * std::size_t{E});
  assign_with_huge_pages(s->edge_face_offsets, std::size_t{E} + 1, std::uint32_t{0});
  resize_with_huge_pages(s->face_edges, faces.size());
  resize_with_huge_pages(s->edge_faces, faces.size());  // every half-edge is one (edge, face) incidence
  parallel_range(V, [&](std::uint32_t v) {
    std::uint32_t e = unique_per_vertex[v] - 1;
    for (std::uint32_t h = group_offsets[v]; h < group_offsets[v + 1]; ++h) {
      if (h == group_offsets[v] || half[h].other != half[h - 1].other) {
        ++e;
        s->edges[2 * std::size_t{e}] = v;
        s->edges[2 * std::size_t{e} + 1] = half[h].other;
      }
      ++s->edge_face_offsets[e + 1];
      s->face_edges[3 * std::size_t{half[h].face} + half[h].corner] = e;
      s->edge_faces[h] = half[h].face;  // groups are in edge order, faces sorted within
    }
  });
  std::partial_sum(s->edge_face_offsets.begin(), s->edge_face_offsets.end(), s->edge_face_offsets.begin());
  half = {};

  // Face normals.
  resize_with_huge_pages(s->face_normals, 3 * std::size_t{F});
  parallel_range(F, [&](std::uint32_t f) {
    const Vec3d a = load(pos, faces[3 * f]), b = load(pos, faces[3 * f + 1]), c = load(pos, faces[3 * f + 2]);
    const Vec3d n = (b - a).cross(c - a);
    const double len = n.norm();
    store(s->face_normals, f, len > 0 ? Vec3d(n / len) : Vec3d(0, 0, 1));
  });

  // Vertex normals, angle-weighted (eq. 1, Thürmer and Wüthrich).
  resize_with_huge_pages(s->vertex_normals, 3 * std::size_t{V});
  parallel_range(V, [&](std::uint32_t v) {
    Vec3d sum = Vec3d::Zero();
    const Vec3d p = load(pos, v);
    for (std::uint32_t i = s->vertex_face_offsets[v]; i < s->vertex_face_offsets[v + 1]; ++i) {
      const std::uint32_t f = s->vertex_faces[i];
      std::uint32_t c = 0;
      while (faces[3 * f + c] != v) ++c;
      const Vec3d e1 = load(pos, faces[3 * f + (c + 1) % 3]) - p;
      const Vec3d e2 = load(pos, faces[3 * f + (c + 2) % 3]) - p;
      const double angle = std::atan2(e1.cross(e2).norm(), e1.dot(e2));
      sum += angle * load(s->face_normals, f);
    }
    const double len = sum.norm();
    const std::uint32_t first = s->vertex_face_offsets[v];
    store(s->vertex_normals, v,
          len > 0 ? Vec3d(sum / len)
                  : (first < s->vertex_face_offsets[v + 1] ? load(s->face_normals, s->vertex_faces[first])
                                                           : Vec3d(0, 0, 1)));
  });

  // Edge normals and classes.
  resize_with_huge_pages(s->edge_normals, 3 * std::size_t{E});
  assign_with_huge_pages(s->edge_flags, E, std::uint8_t{0});
  parallel_range(E, [&](std::uint32_t e) {
    const std::uint32_t begin = s->edge_face_offsets[e], end = s->edge_face_offsets[e + 1];
    Vec3d sum = Vec3d::Zero();
    for (std::uint32_t i = begin; i < end; ++i) sum += load(s->face_normals, s->edge_faces[i]);
    const double len = sum.norm();
    store(s->edge_normals, e, len > 1e-12 ? Vec3d(sum / len) : load(s->face_normals, s->edge_faces[begin]));
    std::uint8_t flags = 0;
    const std::uint32_t valence = end - begin;
    if (valence == 1) flags |= kEdgeBoundary;
    if (valence >= 3) flags |= kEdgeNonManifold;
    if (valence == 2) {
      const std::uint32_t v0 = s->edges[2 * std::size_t{e}], v1 = s->edges[2 * std::size_t{e} + 1];
      const std::uint32_t f1 = s->edge_faces[begin], f2 = s->edge_faces[begin + 1];
      // Direction in which each face traverses the edge: +1 for v0 -> v1.
      auto direction = [&](std::uint32_t f, std::uint32_t& opposite) {
        for (std::uint32_t c = 0; c < 3; ++c) {
          const std::uint32_t a = faces[3 * f + c], b = faces[3 * f + (c + 1) % 3];
          if (a == v0 && b == v1) { opposite = faces[3 * f + (c + 2) % 3]; return 1; }
          if (a == v1 && b == v0) { opposite = faces[3 * f + (c + 2) % 3]; return -1; }
        }
        assert(false);
        return 0;
      };
      std::uint32_t opposite1 = 0, opposite2 = 0;
      const int d1 = direction(f1, opposite1), d2 = direction(f2, opposite2);
      if (d1 == d2) flags |= kEdgeInconsistent;
      // Convex where the far corner of f2 lies behind f1's plane.
      const double side = load(s->face_normals, f1).dot(load(pos, opposite2) - load(pos, v0));
      if (side < 0) flags |= kEdgeConvex;
      if (side > 0) flags |= kEdgeConcave;
    }
    s->edge_flags[e] = flags;
  });

  HapticMesh::Arrays a;
  a.positions = s->positions;
  a.vertex_normals = s->vertex_normals;
  a.faces = s->faces;
  a.face_normals = s->face_normals;
  a.face_edges = s->face_edges;
  a.edges = s->edges;
  a.edge_normals = s->edge_normals;
  a.edge_flags = s->edge_flags;
  a.vertex_face_offsets = s->vertex_face_offsets;
  a.vertex_faces = s->vertex_faces;
  a.edge_face_offsets = s->edge_face_offsets;
  a.edge_faces = s->edge_faces;
  if (V > 0) {
    Vec3f lo = mesh.position(0), hi = lo;
    for (std::uint32_t v = 1; v < V; ++v) {
      lo = lo.cwiseMin(mesh.position(v));
      hi = hi.cwiseMax(mesh.position(v));
    }
    a.bbox_min = {lo.x(), lo.y(), lo.z()};
    a.bbox_max = {hi.x(), hi.y(), hi.z()};
  }
  if (E > 0) {
    std::vector<float> lengths(E);
    parallel_range(E, [&](std::uint32_t e) {
      lengths[e] = static_cast<float>(
          (load(pos, s->edges[2 * std::size_t{e}]) - load(pos, s->edges[2 * std::size_t{e} + 1])).norm());
    });
    std::nth_element(lengths.begin(), lengths.begin() + E / 2, lengths.end());
    a.median_edge_length = lengths[E / 2];
  }
  for (std::uint32_t v = 0; v < V; ++v)
    a.max_vertex_valence = std::max(a.max_vertex_valence, s->vertex_face_offsets[v + 1] - s->vertex_face_offsets[v]);
  for (std::uint32_t e = 0; e < E; ++e)
    a.max_edge_valence = std::max(a.max_edge_valence, s->edge_face_offsets[e + 1] - s->edge_face_offsets[e]);

  if (report != nullptr) {
    report->edges = E;
    report->boundary_edges = report->nonmanifold_edges = report->inconsistent_orientation_edges = 0;
    for (std::uint8_t f : s->edge_flags) {
      report->boundary_edges += (f & kEdgeBoundary) ? 1 : 0;
      report->nonmanifold_edges += (f & kEdgeNonManifold) ? 1 : 0;
      report->inconsistent_orientation_edges += (f & kEdgeInconsistent) ? 1 : 0;
    }
    // Edge-connected components of faces (union-find).
    std::vector<std::uint32_t> parent(F);
    std::iota(parent.begin(), parent.end(), 0u);
    auto root = [&](std::uint32_t x) {
      while (parent[x] != x) x = parent[x] = parent[parent[x]];
      return x;
    };
    for (std::uint32_t e = 0; e < E; ++e)
      for (std::uint32_t i = s->edge_face_offsets[e] + 1; i < s->edge_face_offsets[e + 1]; ++i) {
        const std::uint32_t r1 = root(s->edge_faces[i - 1]), r2 = root(s->edge_faces[i]);
        if (r1 != r2) parent[std::max(r1, r2)] = std::min(r1, r2);
      }
    report->components = 0;
    for (std::uint32_t f = 0; f < F; ++f) report->components += root(f) == f ? 1 : 0;
  }
  return HapticMesh(a, std::move(s));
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
