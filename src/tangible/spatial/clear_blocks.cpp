#include "tangible/spatial/clear_blocks.h"

#include <algorithm>
#include <bit>
#include <cmath>

namespace tangible {

ClearBlocks::ClearBlocks(const UniformGrid& grid, std::uint32_t max_blocks_per_axis) {
  const auto& a = grid.arrays();
  // No map (every segment left to the walk) for a grid it cannot describe.
  if (!(a.cell_size > 0) || !std::isfinite(a.cell_size) || a.dims[0] == 0 || a.dims[1] == 0 || a.dims[2] == 0) return;
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(a.origin[i])) return;
  const std::uint32_t widest = std::max({a.dims[0], a.dims[1], a.dims[2]});
  const std::uint32_t most = std::max(1u, max_blocks_per_axis);
  const auto blocks_for = [&](std::uint32_t cells) {
    return static_cast<std::uint32_t>((std::uint64_t{cells} + (std::uint64_t{1} << block_shift_) - 1) >> block_shift_);
  };
  while (blocks_for(widest) > most) ++block_shift_;
  const std::uint32_t cells_per_block = 1u << block_shift_;
  for (int i = 0; i < 3; ++i) {
    dims_[i] = blocks_for(a.dims[i]);
    origin_[i] = a.origin[i];
  }
  block_size_ = static_cast<double>(a.cell_size) * cells_per_block;
  margin_ = 0.5 * static_cast<double>(a.cell_size);
  const std::uint64_t blocks = std::uint64_t{dims_[0]} * dims_[1] * dims_[2];
  bits_.assign((blocks + 63) / 64, 0);
  const std::uint64_t plane = std::uint64_t{a.dims[0]} * a.dims[1];
  for (const GridSlot& s : a.slots) {
    if (s.key == kEmptyCellKey) continue;
    const std::uint64_t x = s.key % a.dims[0], y = (s.key / a.dims[0]) % a.dims[1], z = s.key / plane;
    const std::uint64_t i =
        (x >> block_shift_) + dims_[0] * ((y >> block_shift_) + std::uint64_t{dims_[1]} * (z >> block_shift_));
    if (i < blocks) bits_[i >> 6] |= std::uint64_t{1} << (i & 63);
  }
}

std::size_t ClearBlocks::occupied_blocks() const {
  std::size_t n = 0;
  for (const std::uint64_t w : bits_) n += static_cast<std::size_t>(std::popcount(w));
  return n;
}

bool ClearBlocks::segment_is_clear(const Vec3f& from, const Vec3f& to) const noexcept {
  if (bits_.empty() || !from.allFinite() || !to.allFinite()) return false;
  std::array<std::int64_t, 3> lo{}, hi{};
  std::uint64_t count = 1;
  for (int i = 0; i < 3; ++i) {
    const double a = std::min(from[i], to[i]) - margin_, b = std::max(from[i], to[i]) + margin_;
    const double first = std::floor((a - origin_[i]) / block_size_), last = std::floor((b - origin_[i]) / block_size_);
    if (!(first <= last)) return false;                                   // NaN: no claim
    if (last < 0 || first >= static_cast<double>(dims_[i])) return true;  // outside the grid on this axis
    lo[i] = static_cast<std::int64_t>(std::max(first, 0.0));
    hi[i] = static_cast<std::int64_t>(std::min(last, static_cast<double>(dims_[i] - 1)));
    count *= static_cast<std::uint64_t>(hi[i] - lo[i] + 1);
  }
  if (count > kMaxBlocksTested) return false;
  for (std::int64_t z = lo[2]; z <= hi[2]; ++z)
    for (std::int64_t y = lo[1]; y <= hi[1]; ++y)
      for (std::int64_t x = lo[0]; x <= hi[0]; ++x)
        if (occupied(static_cast<std::uint64_t>(x), static_cast<std::uint64_t>(y), static_cast<std::uint64_t>(z)))
          return false;
  return true;
}

}  // namespace tangible
