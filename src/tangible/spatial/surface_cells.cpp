#include "tangible/spatial/surface_cells.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "tangible/spatial/uniform_grid.h"

namespace tangible {
namespace {

using Slot = SurfaceCellSlot;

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
  std::array<double, 3> lo{}, hi{};
  lo.fill(std::numeric_limits<double>::infinity());
  hi.fill(-std::numeric_limits<double>::infinity());
  for (std::size_t f = 0; f < face_count; ++f)
    for (int i = 0; i < 3; ++i)
      if (const float* p = corner(f, i))
        for (int a = 0; a < 3; ++a)
          if (std::isfinite(p[a])) {
            lo[a] = std::min(lo[a], static_cast<double>(p[a]));
            hi[a] = std::max(hi[a], static_cast<double>(p[a]));
          }
  if (!(lo[0] <= hi[0] && lo[1] <= hi[1] && lo[2] <= hi[2])) return;
  // The cubes start half a cube below the vertices' box: a flat sheet at the box's lowest
  // coordinate (a floor, a plinth's base) then lies in the middle of a layer of cubes, and a
  // point a rounding error either side of it finds the sheet's cube.
  double size = cell_size;
  while ((hi[0] - lo[0]) / size >= kMaxSurfaceCubesPerAxis - 3 || (hi[1] - lo[1]) / size >= kMaxSurfaceCubesPerAxis - 3 ||
         (hi[2] - lo[2]) / size >= kMaxSurfaceCubesPerAxis - 3)
    size *= 2;
  Arrays a;
  a.asked_cell_size = cell_size;
  a.cell_size = static_cast<float>(size);
  for (int i = 0; i < 3; ++i) {
    a.origin[i] = lo[i] - 0.5 * a.cell_size;
    a.dims[i] = static_cast<std::uint32_t>((hi[i] - a.origin[i]) / a.cell_size) + 1;
  }

  // A cube of twice the median edge holds about ten centroids: start at a sixteenth and grow.
  auto table = std::make_shared<Table>();
  table->slots.assign(std::bit_ceil(std::max<std::size_t>(16, face_count / 16)), Slot{kEmptySurfaceCell, kInvalidId, 0});
  for (std::size_t f = 0; f < face_count; ++f) {
    const float *p = corner(f, 0), *q = corner(f, 1), *r = corner(f, 2);
    if (p == nullptr || q == nullptr || r == nullptr) continue;
    const Vec3f centroid = (Vec3f(p[0], p[1], p[2]) + Vec3f(q[0], q[1], q[2]) + Vec3f(r[0], r[1], r[2])) / 3.0f;
    std::uint64_t key = 0;
    Vec3f centre;
    if (!key_of(a, centroid, key, &centre)) continue;
    table->insert(key, static_cast<FaceId>(f), (centroid - centre).squaredNorm());
  }
  a.slots = table->slots;
  a.cubes = table->used;
  a_ = a;
  owner_ = std::move(table);
}

FaceId SurfaceCells::face_near(const Vec3f& p) const noexcept {
  std::uint64_t key = 0;
  if (a_.slots.empty() || !key_of(a_, p, key)) return kInvalidId;
  const std::size_t mask = a_.slots.size() - 1;
  for (std::size_t i = grid_cell_hash(key) & mask;; i = (i + 1) & mask) {
    const Slot& s = a_.slots[i];
    if (s.key == key) return s.face;
    if (s.key == kEmptySurfaceCell) return kInvalidId;  // free slots are left (checked on load): the probe ends
  }
}

}  // namespace tangible
