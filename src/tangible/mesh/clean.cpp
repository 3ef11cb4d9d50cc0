#include "tangible/mesh/clean.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstring>
#include <numeric>

#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include "tangible/core/huge_pages.h"
#include "tangible/mesh/exact_predicates.h"
#include "tangible/mesh/parallel_steps.h"

namespace tangible {

namespace {

// Bit pattern of a coordinate with -0 folded to +0, so that -0 and +0 weld (meshoptimizer's rule).
std::uint32_t canonical_bits(float f) {
  if (f == 0.0f) f = 0.0f;
  return std::bit_cast<std::uint32_t>(f);
}

std::uint64_t mix64(std::uint64_t x) {
  x ^= x >> 33;
  x *= 0xff51afd7ed558ccdULL;
  x ^= x >> 33;
  x *= 0xc4ceb9fe1a85ec53ULL;
  x ^= x >> 33;
  return x;
}

// Exact duplicates, in parallel: the first (smallest) index of each position is effective.
std::vector<std::uint32_t> find_exact_duplicates(const TriangleMesh& mesh) {
  const std::uint32_t n = mesh.vertex_count();
  std::vector<std::uint32_t> effective;
  resize_prefaulted(effective, n);
  parallel_blocks(n, 1u << 14, [&](std::uint32_t begin, std::uint32_t end) {
    for (std::uint32_t v = begin; v < end; ++v) effective[v] = v;
  });
  const float* p = mesh.positions.data();
  auto same_position = [p](std::uint32_t a, std::uint32_t b) {
    return canonical_bits(p[3 * std::size_t{a}]) == canonical_bits(p[3 * std::size_t{b}]) &&
           canonical_bits(p[3 * std::size_t{a} + 1]) == canonical_bits(p[3 * std::size_t{b} + 1]) &&
           canonical_bits(p[3 * std::size_t{a} + 2]) == canonical_bits(p[3 * std::size_t{b} + 2]);
  };
  auto hash = [p](std::uint32_t v) {
    const std::uint32_t bx = canonical_bits(p[3 * std::size_t{v}]), by = canonical_bits(p[3 * std::size_t{v} + 1]),
                        bz = canonical_bits(p[3 * std::size_t{v} + 2]);
    return mix64((std::uint64_t{bx} << 32 | by) ^ mix64(bz));
  };
  for_each_repeat(
      n, [](std::uint32_t) { return true; }, hash, same_position,
      [&](std::uint32_t v, std::uint32_t first) { effective[v] = first; });
  return effective;
}

std::uint32_t find_root(std::vector<std::uint32_t>& parent, std::uint32_t v) {
  while (parent[v] != v) {
    parent[v] = parent[parent[v]];
    v = parent[v];
  }
  return v;
}

// Near duplicates: vertices within eps (Euclidean) are grouped transitively (union-find over
// a hash grid of cell size eps); the smallest index of each group is effective.
std::vector<std::uint32_t> find_near_duplicates(const TriangleMesh& mesh, double eps) {
  const std::uint32_t n = mesh.vertex_count();
  std::vector<std::uint32_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0u);
  auto cell_of = [&](std::uint32_t v) {
    return std::array<std::int64_t, 3>{static_cast<std::int64_t>(std::floor(mesh.positions[3 * v] / eps)),
                                       static_cast<std::int64_t>(std::floor(mesh.positions[3 * v + 1] / eps)),
                                       static_cast<std::int64_t>(std::floor(mesh.positions[3 * v + 2] / eps))};
  };
  auto key_of = [](const std::array<std::int64_t, 3>& c) {
    return mix64(static_cast<std::uint64_t>(c[0]) * 0x9E3779B97F4A7C15ULL ^
                 mix64(static_cast<std::uint64_t>(c[1]) + 0x632BE59BD9B4E019ULL) ^
                 mix64(static_cast<std::uint64_t>(c[2]) * 31 + 7));
  };
  // Vertices sorted by cell key; a cell's vertices are a contiguous run.
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(n);
  for (std::uint32_t v = 0; v < n; ++v) keyed[v] = {key_of(cell_of(v)), v};
  std::sort(keyed.begin(), keyed.end());
  const double eps2 = eps * eps;
  for (std::uint32_t v = 0; v < n; ++v) {
    const auto c = cell_of(v);
    const Vec3d pv = mesh.position(v).cast<double>();
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const std::uint64_t key = key_of({c[0] + dx, c[1] + dy, c[2] + dz});
          auto it = std::lower_bound(keyed.begin(), keyed.end(), std::make_pair(key, 0u));
          for (; it != keyed.end() && it->first == key; ++it) {
            const std::uint32_t w = it->second;
            if (w <= v) continue;
            if ((mesh.position(w).cast<double>() - pv).squaredNorm() <= eps2) {
              const std::uint32_t a = find_root(parent, v), b = find_root(parent, w);
              if (a != b) parent[std::max(a, b)] = std::min(a, b);
            }
          }
        }
  }
  std::vector<std::uint32_t> effective(n);
  for (std::uint32_t v = 0; v < n; ++v) effective[v] = find_root(parent, v);
  return effective;
}

// The vertices of a face in increasing order.
std::array<std::uint32_t, 3> sorted_corners(const std::uint32_t* t) {
  std::array<std::uint32_t, 3> k{t[0], t[1], t[2]};
  if (k[0] > k[1]) std::swap(k[0], k[1]);
  if (k[1] > k[2]) std::swap(k[1], k[2]);
  if (k[0] > k[1]) std::swap(k[0], k[1]);
  return k;
}

enum class FaceFate : std::uint8_t { kKeep, kDuplicateVertices, kZeroArea, kDuplicateFace };

}  // namespace

std::vector<std::uint32_t> find_duplicate_vertices(const TriangleMesh& mesh, double eps_absolute) {
  return eps_absolute > 0 ? find_near_duplicates(mesh, eps_absolute) : find_exact_duplicates(mesh);
}

CleanResult clean_mesh(const TriangleMesh& raw, const CleanOptions& options) {
  CleanResult result;
  CleanReport& report = result.report;
  const std::uint32_t vertex_count = raw.vertex_count();
  const std::uint32_t face_count = raw.face_count();
  report.vertices_in = vertex_count;
  report.faces_in = face_count;

  double eps_absolute = 0;
  if (options.weld_eps > 0 && vertex_count > 0) {
    Vec3d lo = raw.position(0).cast<double>(), hi = lo;
    for (std::uint32_t v = 1; v < vertex_count; ++v) {
      lo = lo.cwiseMin(raw.position(v).cast<double>());
      hi = hi.cwiseMax(raw.position(v).cast<double>());
    }
    eps_absolute = options.weld_eps * (hi - lo).norm();
  }
  const std::vector<std::uint32_t> effective = find_duplicate_vertices(raw, eps_absolute);
  {
    std::vector<std::uint8_t> has_duplicate;
    assign_prefaulted(has_duplicate, vertex_count, std::uint8_t{0});
    for (std::uint32_t v = 0; v < vertex_count; ++v) {
      if (effective[v] != v) {
        ++report.duplicate_vertices;
        if (!has_duplicate[effective[v]]) {
          has_duplicate[effective[v]] = 1;
          ++report.duplicate_groups;
        }
      }
    }
  }

  // Remap every face to effective vertices and classify it (parallel: faces are independent).
  std::vector<std::uint32_t> remapped;
  resize_prefaulted(remapped, raw.faces.size());
  std::vector<FaceFate> fate;
  resize_prefaulted(fate, face_count);
  tbb::parallel_for(tbb::blocked_range<std::uint32_t>(0, face_count, 4096), [&](const auto& range) {
    for (std::uint32_t f = range.begin(); f != range.end(); ++f) {
      const std::uint32_t a = effective[raw.faces[3 * f]], b = effective[raw.faces[3 * f + 1]],
                          c = effective[raw.faces[3 * f + 2]];
      remapped[3 * f] = a;
      remapped[3 * f + 1] = b;
      remapped[3 * f + 2] = c;
      if (a == b || b == c || a == c) {
        fate[f] = FaceFate::kDuplicateVertices;
      } else if (points_collinear_exact(&raw.positions[3 * a], &raw.positions[3 * b], &raw.positions[3 * c])) {
        fate[f] = FaceFate::kZeroArea;
      } else {
        fate[f] = FaceFate::kKeep;
      }
    }
  });

  // Duplicate faces: the first of each vertex set is kept.
  {
    const std::uint32_t* corners = remapped.data();
    for_each_repeat(
        face_count, [&](std::uint32_t f) { return fate[f] == FaceFate::kKeep; },
        [corners](std::uint32_t f) {
          const auto k = sorted_corners(corners + 3 * std::size_t{f});
          return mix64((std::uint64_t{k[0]} << 32 | k[1]) ^ mix64(k[2]));
        },
        [corners](std::uint32_t f, std::uint32_t g) {
          return sorted_corners(corners + 3 * std::size_t{f}) == sorted_corners(corners + 3 * std::size_t{g});
        },
        [&](std::uint32_t f, std::uint32_t) { fate[f] = FaceFate::kDuplicateFace; });
  }
  {
    struct Counts {
      std::uint32_t duplicate_vertices = 0, zero_area = 0, duplicate = 0;
    };
    const Counts counts = tbb::parallel_reduce(
        tbb::blocked_range<std::uint32_t>(0, face_count, 1u << 14), Counts{},
        [&](const tbb::blocked_range<std::uint32_t>& r, Counts c) {
          for (std::uint32_t f = r.begin(); f != r.end(); ++f) {
            c.duplicate_vertices += fate[f] == FaceFate::kDuplicateVertices ? 1 : 0;
            c.zero_area += fate[f] == FaceFate::kZeroArea ? 1 : 0;
            c.duplicate += fate[f] == FaceFate::kDuplicateFace ? 1 : 0;
          }
          return c;
        },
        [](Counts a, const Counts& b) {
          a.duplicate_vertices += b.duplicate_vertices;
          a.zero_area += b.zero_area;
          a.duplicate += b.duplicate;
          return a;
        });
    report.faces_removed_duplicate_vertices = counts.duplicate_vertices;
    report.faces_removed_zero_area = counts.zero_area;
    report.faces_removed_duplicate = counts.duplicate;
  }
  std::vector<std::uint32_t>& kept_faces = result.old_face_from_new;
  kept_faces = parallel_compact(face_count, [&](std::uint32_t f) { return fate[f] == FaceFate::kKeep; });
  const auto kept_count = static_cast<std::uint32_t>(kept_faces.size());

  // Keep only referenced effective vertices, in their original order. Marks are relaxed
  // atomic stores: many faces mark the same vertex, all with the same value.
  std::vector<std::uint32_t>& new_from_old = result.new_vertex_from_old;
  assign_prefaulted(new_from_old, vertex_count, kInvalidId);
  parallel_blocks(kept_count, 1u << 12, [&](std::uint32_t begin, std::uint32_t end) {
    for (std::uint32_t i = begin; i < end; ++i)
      for (int c = 0; c < 3; ++c)
        std::atomic_ref<std::uint32_t>(new_from_old[remapped[3 * std::size_t{kept_faces[i]} + c]])
            .store(0, std::memory_order_relaxed);
  });
  std::vector<std::uint32_t>& old_from_new = result.old_vertex_from_new;
  old_from_new = parallel_compact(vertex_count, [&](std::uint32_t v) { return new_from_old[v] == 0; });
  const auto kept_vertices = static_cast<std::uint32_t>(old_from_new.size());
  parallel_blocks(kept_vertices, 1u << 14, [&](std::uint32_t begin, std::uint32_t end) {
    for (std::uint32_t i = begin; i < end; ++i) new_from_old[old_from_new[i]] = i;
  });
  // Duplicates follow their effective vertex (which is never a duplicate itself).
  parallel_blocks(vertex_count, 1u << 14, [&](std::uint32_t begin, std::uint32_t end) {
    for (std::uint32_t v = begin; v < end; ++v)
      if (effective[v] != v) new_from_old[v] = new_from_old[effective[v]];
  });

  TriangleMesh& out = result.mesh;
  resize_prefaulted(out.positions, 3 * std::size_t{kept_vertices});
  parallel_blocks(kept_vertices, 1u << 14, [&](std::uint32_t begin, std::uint32_t end) {
    for (std::uint32_t i = begin; i < end; ++i)
      std::memcpy(&out.positions[3 * std::size_t{i}], &raw.positions[3 * std::size_t{old_from_new[i]}],
                  3 * sizeof(float));
  });
  resize_prefaulted(out.faces, 3 * std::size_t{kept_count});
  parallel_blocks(kept_count, 1u << 12, [&](std::uint32_t begin, std::uint32_t end) {
    for (std::uint32_t i = begin; i < end; ++i)
      for (int c = 0; c < 3; ++c)
        out.faces[3 * std::size_t{i} + c] = new_from_old[remapped[3 * std::size_t{kept_faces[i]} + c]];
  });

  report.vertices = out.vertex_count();
  report.faces = out.face_count();
  report.vertices_removed_unreferenced = vertex_count - report.duplicate_vertices - report.vertices;
  return result;
}

}  // namespace tangible
