#include "tangible/spatial/surface_cells.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include "tangible/spatial/uniform_grid.h"

namespace tangible {
namespace {

using Slot = SurfaceCellSlot;

// Faces per run of the build (below): a run's table stays within the core's own cache.
constexpr std::size_t kChunkFaces = std::size_t{1} << 16;

// The cube of p (and its centre, when asked); false outside the cubes or for NaN.
bool key_of(const SurfaceCells::Arrays& a, const Vec3f& p, std::uint64_t& key, Vec3f* centre = nullptr) noexcept {
  key = 0;
  for (int i = 0; i < 3; ++i) {
    const double u = std::floor((static_cast<double>(p[i]) - a.origin[i]) / a.cell_size);
    if (!(u >= 0 && u < static_cast<double>(a.dims[i]))) return false;  // outside, or NaN
    key |= static_cast<std::uint64_t>(u) << (21 * i);
    if (centre != nullptr) (*centre)[i] = static_cast<float>(a.origin[i] + (u + 0.5) * a.cell_size);
  }
  return true;
}

// The table while it is built: grows by doubling, keeps the load factor at or below 0.5.
struct Table {
  std::vector<Slot> slots;
  std::size_t used = 0;

  // Empty, with room for at least `at_least` slots (a power of two, at least 16).
  void clear(std::size_t at_least) {
    slots.assign(std::bit_ceil(std::max<std::size_t>(16, at_least)), Slot{kEmptySurfaceCell, kInvalidId, 0});
    used = 0;
  }

  void insert(std::uint64_t key, FaceId face, float distance2) {
    const std::size_t mask = slots.size() - 1;
    for (std::size_t i = grid_cell_hash(key) & mask;; i = (i + 1) & mask) {
      Slot& s = slots[i];
      if (s.key == kEmptySurfaceCell) {
        if (2 * (used + 1) > slots.size()) {  // a new cube
          grow();
          insert(key, face, distance2);
          return;
        }
        s = {key, face, distance2};
        ++used;
        return;
      }
      if (s.key != key) continue;
      if (distance2 < s.centre_distance2 || (distance2 == s.centre_distance2 && face < s.face)) {
        s.face = face;
        s.centre_distance2 = distance2;
      }
      return;
    }
  }

  void grow() {
    std::vector<Slot> previous(2 * slots.size(), Slot{kEmptySurfaceCell, kInvalidId, 0});
    previous.swap(slots);
    used = 0;
    for (const Slot& s : previous)
      if (s.key != kEmptySurfaceCell) insert(s.key, s.face, s.centre_distance2);
  }
};

}  // namespace

SurfaceCells::SurfaceCells(std::span<const float> positions, std::span<const std::uint32_t> faces, float cell_size) {
  const std::size_t vertex_count = positions.size() / 3, face_count = faces.size() / 3;
  if (!(cell_size > 0) || !std::isfinite(cell_size) || face_count == 0) return;
  auto corner = [&](std::size_t f, int i) -> const float* {
    const std::uint32_t v = faces[3 * f + static_cast<std::size_t>(i)];
    return v < vertex_count ? positions.data() + 3 * std::size_t{v} : nullptr;
  };
  using Box = std::array<double, 6>;  // lo xyz, hi xyz; min and max are exact in any order
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const Box box = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, face_count, 1 << 14), Box{kInf, kInf, kInf, -kInf, -kInf, -kInf},
      [&](const tbb::blocked_range<std::size_t>& r, Box b) {
        for (std::size_t f = r.begin(); f < r.end(); ++f)
          for (int i = 0; i < 3; ++i)
            if (const float* p = corner(f, i))
              for (int a = 0; a < 3; ++a)
                if (std::isfinite(p[a])) {
                  b[a] = std::min(b[a], static_cast<double>(p[a]));
                  b[3 + a] = std::max(b[3 + a], static_cast<double>(p[a]));
                }
        return b;
      },
      [](Box x, const Box& y) {
        for (int a = 0; a < 3; ++a) {
          x[a] = std::min(x[a], y[a]);
          x[3 + a] = std::max(x[3 + a], y[3 + a]);
        }
        return x;
      });
  const std::array<double, 3> lo{box[0], box[1], box[2]}, hi{box[3], box[4], box[5]};
  if (!(lo[0] <= hi[0] && lo[1] <= hi[1] && lo[2] <= hi[2])) return;
  // The cubes start half a cube below the vertices' box: a flat sheet at the box's lowest
  // coordinate (a floor, a plinth's base) then lies in the middle of a layer of cubes, and a
  // point a rounding error either side of it finds the sheet's cube.
  double size = cell_size;
  while ((hi[0] - lo[0]) / size >= kMaxSurfaceCubesPerAxis - 3 ||
         (hi[1] - lo[1]) / size >= kMaxSurfaceCubesPerAxis - 3 || (hi[2] - lo[2]) / size >= kMaxSurfaceCubesPerAxis - 3)
    size *= 2;
  Arrays a;
  a.asked_cell_size = cell_size;
  a.cell_size = static_cast<float>(size);
  for (int i = 0; i < 3; ++i) {
    a.origin[i] = lo[i] - 0.5 * a.cell_size;
    a.dims[i] = static_cast<std::uint32_t>((hi[i] - a.origin[i]) / a.cell_size) + 1;
  }

  // Each run of kChunkFaces faces first keeps its own cubes in a small table that stays in the
  // core's caches (the faces of a run lie close together, so it holds few cubes), in parallel;
  // then the runs' cubes go into the whole table in run order. An insert straight into the whole
  // table (far larger than the caches) is a cache miss per face; this way it is one per cube
  // and run.
  // The runs are fixed by the face ids, not by the threads, so the table's bytes are the same
  // for any number of threads.
  const std::size_t chunks = (face_count + kChunkFaces - 1) / kChunkFaces;
  std::vector<std::vector<Slot>> found(chunks);
  tbb::enumerable_thread_specific<Table> local;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, chunks, 1), [&](const tbb::blocked_range<std::size_t>& r) {
    Table& t = local.local();
    for (std::size_t c = r.begin(); c < r.end(); ++c) {
      t.clear(kChunkFaces / 8);
      for (std::size_t f = c * kChunkFaces; f < std::min(face_count, (c + 1) * kChunkFaces); ++f) {
        const float *p = corner(f, 0), *q = corner(f, 1), *s = corner(f, 2);
        if (p == nullptr || q == nullptr || s == nullptr) continue;
        const Vec3f centroid = (Vec3f(p[0], p[1], p[2]) + Vec3f(q[0], q[1], q[2]) + Vec3f(s[0], s[1], s[2])) / 3.0f;
        std::uint64_t key = 0;
        Vec3f centre;
        if (!key_of(a, centroid, key, &centre)) continue;
        t.insert(key, static_cast<FaceId>(f), (centroid - centre).squaredNorm());
      }
      std::vector<Slot>& out = found[c];
      out.reserve(t.used);
      for (const Slot& s : t.slots)
        if (s.key != kEmptySurfaceCell) out.push_back(s);
    }
  });

  // A cube of twice the median edge holds about ten centroids: start at a sixteenth and grow.
  auto table = std::make_shared<Table>();
  table->clear(face_count / 16);
  for (std::vector<Slot>& run : found) {
    for (const Slot& s : run) table->insert(s.key, s.face, s.centre_distance2);
    std::vector<Slot>().swap(run);
  }
  a.slots = table->slots;
  a.cubes = table->used;
  a_ = a;
  owner_ = std::move(table);
}

namespace {

FaceId probe(std::span<const Slot> slots, std::size_t home, std::uint64_t key) noexcept {
  const std::size_t mask = slots.size() - 1;
  for (std::size_t i = home;; i = (i + 1) & mask) {
    const Slot& s = slots[i];
    if (s.key == key) return s.face;
    if (s.key == kEmptySurfaceCell) return kInvalidId;  // free slots are left (checked on load): the probe ends
  }
}

}  // namespace

FaceId SurfaceCells::face_near(const Vec3f& p) const noexcept {
  std::uint64_t key = 0;
  if (a_.slots.empty() || !key_of(a_, p, key)) return kInvalidId;
  return probe(a_.slots, grid_cell_hash(key) & (a_.slots.size() - 1), key);
}

void SurfaceCells::faces_near(std::span<const Vec3f> points, std::span<FaceId> faces) const noexcept {
  const std::size_t n = std::min({points.size(), faces.size(), kMaxBatch});
  std::fill(faces.begin(), faces.end(), kInvalidId);
  if (a_.slots.empty()) return;
  std::array<std::uint64_t, kMaxBatch> keys{};
  std::array<std::size_t, kMaxBatch> homes{};
  std::array<bool, kMaxBatch> inside{};
  for (std::size_t i = 0; i < n; ++i) {
    inside[i] = key_of(a_, points[i], keys[i]);
    if (!inside[i]) continue;
    homes[i] = grid_cell_hash(keys[i]) & (a_.slots.size() - 1);
    __builtin_prefetch(a_.slots.data() + homes[i]);
  }
  for (std::size_t i = 0; i < n; ++i)
    if (inside[i]) faces[i] = probe(a_.slots, homes[i], keys[i]);
}

}  // namespace tangible
