// Where the mesh is not: a coarse bit map over the grid, so that a free-space tick far from
// the surface needs no grid walk (the walk of a fast strike visits tens of empty leaves, each a
// hash probe into a table of millions).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "tangible/core/types.h"
#include "tangible/spatial/uniform_grid.h"

namespace tangible {

// Blocks of B x B x B top cells, one bit each: set when some top cell of the block holds a
// face. B is the smallest that keeps every axis at or below max_blocks_per_axis, so the map is
// at most max^3 bits (64: 32 KiB, cache-resident).
class ClearBlocks {
 public:
  ClearBlocks() = default;
  explicit ClearBlocks(const UniformGrid& grid, std::uint32_t max_blocks_per_axis = 64);

  // True when no face can touch the segment from -> to: the segment's box, grown by half a
  // top cell, meets only clear blocks (or lies outside the grid, where there are no faces).
  // False when it is not sure, or when the box spans more than kMaxBlocksTested blocks (a
  // long segment: the grid walk decides). No allocation.
  bool segment_is_clear(const Vec3f& from, const Vec3f& to) const noexcept;

  std::array<std::uint32_t, 3> dims() const { return dims_; }
  std::uint32_t cells_per_block() const { return cells_per_block_; }
  std::size_t occupied_blocks() const;

  static constexpr std::uint64_t kMaxBlocksTested = 64;

 private:
  bool occupied(std::uint64_t x, std::uint64_t y, std::uint64_t z) const noexcept {
    const std::uint64_t i = x + dims_[0] * (y + std::uint64_t{dims_[1]} * z);
    return (bits_[i >> 6] >> (i & 63)) & 1;
  }
  std::vector<std::uint64_t> bits_;
  std::array<std::uint32_t, 3> dims_{};  // blocks per axis
  std::uint32_t cells_per_block_ = 1;
  std::array<double, 3> origin_{};
  double block_size_ = 0;
  double margin_ = 0;
};

}  // namespace tangible
