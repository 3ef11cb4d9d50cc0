// Where the mesh is not: a coarse bit map over the grid, so that a free-space tick far from
// the surface needs no grid walk, and a walk skips the hash probe of each empty top cell it
// crosses in a clear block (each probe is a cache miss into a table of millions of slots: a
// rim search from a HIP deep behind the surface crosses hundreds).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "tangible/core/types.h"
#include "tangible/spatial/uniform_grid.h"

namespace tangible {

// Blocks of B x B x B top cells, one bit each: set when some top cell of the block holds a
// face. B is the smallest power of two that keeps every axis at or below max_blocks_per_axis
// (a shift finds a cell's block), so the map is at most max^3 bits (128: 256 KiB).
class ClearBlocks {
 public:
  ClearBlocks() = default;
  explicit ClearBlocks(const UniformGrid& grid, std::uint32_t max_blocks_per_axis = 128);

  // True when no face can touch the segment from -> to: the segment's box, grown by half a
  // top cell, meets only clear blocks (or lies outside the grid, where there are no faces).
  // False when it is not sure, or when the box spans more than kMaxBlocksTested blocks (a
  // long segment: the grid walk decides). No allocation.
  bool segment_is_clear(const Vec3f& from, const Vec3f& to) const noexcept;

  // For the grid walk (UniformGrid::walk_segment): the block's shift (log2 of its top cells per
  // axis) when the top cell lies in a clear block, -1 when it may hold faces or there is no map.
  int clear_block_shift(const CellCoord& c) const noexcept {
    if (bits_.empty()) return -1;
    const std::uint64_t x = c.x >> block_shift_, y = c.y >> block_shift_, z = c.z >> block_shift_;
    if (x >= dims_[0] || y >= dims_[1] || z >= dims_[2] || occupied(x, y, z)) return -1;
    return static_cast<int>(block_shift_);
  }

  std::array<std::uint32_t, 3> dims() const { return dims_; }
  std::uint32_t cells_per_block() const { return 1u << block_shift_; }
  std::size_t occupied_blocks() const;

  static constexpr std::uint64_t kMaxBlocksTested = 64;

 private:
  bool occupied(std::uint64_t x, std::uint64_t y, std::uint64_t z) const noexcept {
    const std::uint64_t i = x + dims_[0] * (y + std::uint64_t{dims_[1]} * z);
    return (bits_[i >> 6] >> (i & 63)) & 1;
  }
  std::vector<std::uint64_t> bits_;
  std::array<std::uint32_t, 3> dims_{};  // blocks per axis
  std::uint32_t block_shift_ = 0;        // log2 of the top cells per block edge
  std::array<double, 3> origin_{};
  double block_size_ = 0;
  double margin_ = 0;
};

}  // namespace tangible
