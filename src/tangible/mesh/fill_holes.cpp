#include "tangible/mesh/fill_holes.h"

#include <algorithm>

#include "tangible/mesh/exact_predicates.h"

namespace tangible {

namespace {

Vec3d unit_normal(const Vec3f& a, const Vec3f& b, const Vec3f& c) {
  const Vec3d n = (b - a).cast<double>().cross((c - a).cast<double>());
  const double len = n.norm();
  return len > 0 ? Vec3d(n / len) : Vec3d::Zero();
}

}  // namespace

HoleFill find_small_holes(const HapticMesh& mesh, std::uint32_t max_edges) {
  HoleFill fill;
  if (max_edges < 3) return fill;
  // Each boundary edge as the half-edge the hole runs along: opposite to its one face.
  struct HalfEdge {
    VertexId from, to;
    FaceId face;  // the one face of the edge
    bool operator<(const HalfEdge& o) const { return from != o.from ? from < o.from : to < o.to; }
  };
  std::vector<HalfEdge> half_edges;
  for (EdgeId e = 0; e < mesh.edge_count(); ++e) {
    if ((mesh.edge_flags(e) & kEdgeBoundary) == 0) continue;
    const FaceId f = mesh.faces_of_edge(e)[0];
    const VertexId a = mesh.edge_vertex(e, 0), b = mesh.edge_vertex(e, 1);
    bool face_runs_a_to_b = false;
    for (std::uint32_t i = 0; i < 3; ++i)
      if (mesh.face_vertex(f, i) == a && mesh.face_vertex(f, (i + 1) % 3) == b) face_runs_a_to_b = true;
    half_edges.push_back({face_runs_a_to_b ? b : a, face_runs_a_to_b ? a : b, f});
  }
  std::sort(half_edges.begin(), half_edges.end());
  const auto find = [&](VertexId v) {
    return std::lower_bound(half_edges.begin(), half_edges.end(), HalfEdge{v, 0, 0});
  };
  // The one hole half-edge leaving v, or kInvalidId where none or several leave it.
  const auto next_of = [&](VertexId v) {
    const auto it = find(v);
    if (it == half_edges.end() || it->from != v) return kInvalidId;
    if (it + 1 != half_edges.end() && (it + 1)->from == v) return kInvalidId;
    return it->to;
  };
  std::vector<bool> used(half_edges.size(), false);
  std::vector<VertexId> loop;
  std::vector<FaceId> across;  // the face across each loop edge
  const std::uint32_t first_new = mesh.vertex_count();
  for (std::size_t start = 0; start < half_edges.size(); ++start) {
    if (used[start]) continue;
    loop.clear();
    across.clear();
    VertexId v = half_edges[start].from;
    bool closed = false;
    for (std::uint32_t n = 0; n <= max_edges; ++n) {
      const VertexId w = next_of(v);
      if (w == kInvalidId) break;
      const std::size_t k = static_cast<std::size_t>(find(v) - half_edges.begin());
      if (used[k]) break;
      used[k] = true;
      loop.push_back(v);
      across.push_back(half_edges[k].face);
      v = w;
      if (v == half_edges[start].from) {
        closed = true;
        break;
      }
    }
    if (!closed || loop.size() < 3 || loop.size() > max_edges) continue;
    // The fill as faces (a, b, c): one face for 3 edges, else a fan around the centroid.
    const std::size_t n = loop.size();
    const bool single = n == 3;
    Vec3f centre = Vec3f::Zero();
    if (!single) {
      Vec3d sum = Vec3d::Zero();
      for (const VertexId u : loop) sum += mesh.position(u).cast<double>();
      centre = (sum / static_cast<double>(n)).cast<float>();
    }
    // Each fill face must be a face, and turned less than 90 degrees from the face across its
    // loop edge: the fill continues the surface. The outer rim of a small patch fails this (its
    // cap would lie on the patch, facing the other way) and stays open.
    bool fits = true;
    for (std::size_t i = 0; i < (single ? 1 : n) && fits; ++i) {
      const Vec3f a = mesh.position(loop[i]), b = mesh.position(loop[(i + 1) % n]);
      const Vec3f c = single ? mesh.position(loop[2]) : centre;
      if (points_collinear_exact(a.data(), b.data(), c.data())) fits = false;
      const Vec3d normal = unit_normal(a, b, c);
      for (std::size_t j = 0; j < (single ? 3 : 1) && fits; ++j) {
        const FaceId f = across[single ? j : i];
        const Vec3d neighbour =
            unit_normal(mesh.position(mesh.face_vertex(f, 0)), mesh.position(mesh.face_vertex(f, 1)),
                        mesh.position(mesh.face_vertex(f, 2)));
        if (!(normal.dot(neighbour) > 0)) fits = false;
      }
    }
    if (!fits) continue;
    if (single) {
      fill.new_faces.insert(fill.new_faces.end(), {loop[0], loop[1], loop[2]});
    } else {
      const VertexId c = first_new + static_cast<VertexId>(fill.new_positions.size() / 3);
      fill.new_positions.insert(fill.new_positions.end(), {centre.x(), centre.y(), centre.z()});
      for (std::size_t i = 0; i < n; ++i) fill.new_faces.insert(fill.new_faces.end(), {loop[i], loop[(i + 1) % n], c});
    }
    ++fill.holes;
  }
  return fill;
}

TriangleMesh with_holes_filled(const HapticMesh& mesh, const HoleFill& fill) {
  TriangleMesh out;
  const auto& a = mesh.arrays();
  out.positions.reserve(a.positions.size() + fill.new_positions.size());
  out.positions.assign(a.positions.begin(), a.positions.end());
  out.positions.insert(out.positions.end(), fill.new_positions.begin(), fill.new_positions.end());
  out.faces.reserve(a.faces.size() + fill.new_faces.size());
  out.faces.assign(a.faces.begin(), a.faces.end());
  out.faces.insert(out.faces.end(), fill.new_faces.begin(), fill.new_faces.end());
  return out;
}

}  // namespace tangible
