#include "tangible/spatial/surface_cells.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

#include "tangible/spatial/uniform_grid.h"

namespace tangible {
namespace {
constexpr std::uint32_t kMaxCubesPerAxis = 1u << 21;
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
  while ((hi[0] - lo[0]) / size >= kMaxCubesPerAxis - 3 || (hi[1] - lo[1]) / size >= kMaxCubesPerAxis - 3 ||
         (hi[2] - lo[2]) / size >= kMaxCubesPerAxis - 3)
    size *= 2;
  cell_size_ = static_cast<float>(size);
  for (int a = 0; a < 3; ++a) {
    origin_[a] = lo[a] - 0.5 * cell_size_;
    dims_[a] = static_cast<std::uint32_t>((hi[a] - origin_[a]) / cell_size_) + 1;
  }

  // A cube of twice the median edge holds about ten centroids: start at a sixteenth and grow.
  slots_.assign(std::bit_ceil(std::max<std::size_t>(16, face_count / 16)), Slot{kEmpty, kInvalidId, 0});
  for (std::size_t f = 0; f < face_count; ++f) {
    const float *a = corner(f, 0), *b = corner(f, 1), *c = corner(f, 2);
    if (a == nullptr || b == nullptr || c == nullptr) continue;
    const Vec3f centroid = (Vec3f(a[0], a[1], a[2]) + Vec3f(b[0], b[1], b[2]) + Vec3f(c[0], c[1], c[2])) / 3.0f;
    std::uint64_t key = 0;
    Vec3f centre;
    if (!key_of(centroid, key, &centre)) continue;
    insert(key, static_cast<FaceId>(f), (centroid - centre).squaredNorm());
  }
}

bool SurfaceCells::key_of(const Vec3f& p, std::uint64_t& key, Vec3f* centre) const noexcept {
  key = 0;
  for (int a = 0; a < 3; ++a) {
    const double u = std::floor((static_cast<double>(p[a]) - origin_[a]) / cell_size_);
    if (!(u >= 0 && u < static_cast<double>(dims_[a]))) return false;  // outside, or NaN
    key |= static_cast<std::uint64_t>(u) << (21 * a);
    if (centre != nullptr) (*centre)[a] = static_cast<float>(origin_[a] + (u + 0.5) * cell_size_);
  }
  return true;
}

void SurfaceCells::insert(std::uint64_t key, FaceId face, float distance2) {
  const std::size_t mask = slots_.size() - 1;
  for (std::size_t i = grid_cell_hash(key) & mask;; i = (i + 1) & mask) {
    Slot& s = slots_[i];
    if (s.key == kEmpty) {
      if (2 * (cubes_ + 1) > slots_.size()) {  // a new cube: keep the load factor at or below 0.5
        grow();
        insert(key, face, distance2);
        return;
      }
      s = {key, face, distance2};
      ++cubes_;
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

void SurfaceCells::grow() {
  std::vector<Slot> previous(2 * slots_.size(), Slot{kEmpty, kInvalidId, 0});
  previous.swap(slots_);
  cubes_ = 0;
  for (const Slot& s : previous)
    if (s.key != kEmpty) insert(s.key, s.face, s.centre_distance2);
}

FaceId SurfaceCells::face_near(const Vec3f& p) const noexcept {
  std::uint64_t key = 0;
  if (slots_.empty() || !key_of(p, key)) return kInvalidId;
  const std::size_t mask = slots_.size() - 1;
  for (std::size_t i = grid_cell_hash(key) & mask;; i = (i + 1) & mask) {
    const Slot& s = slots_[i];
    if (s.key == key) return s.face;
    if (s.key == kEmpty) return kInvalidId;  // the load factor leaves free slots: the probe ends
  }
}

}  // namespace tangible
