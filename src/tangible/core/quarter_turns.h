// Turning a row-major pixel grid by quarter turns clockwise, for every image tangible turns
// upright (photos, depth maps). One turn moves pixel (x, y) of a W x H grid to (H - 1 - y, x)
// of the H x W result.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace tangible {

inline int normalized_quarter_turns(int quarter_turns) { return ((quarter_turns % 4) + 4) % 4; }

// The grid of `width` x `height` pixels of `channels` values each, turned; the result is
// height x width after an odd number of turns.
template <typename T>
std::vector<T> turned_grid_clockwise(std::span<const T> values, std::uint32_t width, std::uint32_t height,
                                     std::uint32_t channels, int quarter_turns) {
  const int turns = normalized_quarter_turns(quarter_turns);
  std::vector<T> out(values.size());
  const std::uint32_t out_width = turns % 2 ? height : width;
  for (std::uint32_t y = 0; y < height; ++y)
    for (std::uint32_t x = 0; x < width; ++x) {
      std::uint32_t nx = x, ny = y;
      if (turns == 1) {
        nx = height - 1 - y;
        ny = x;
      } else if (turns == 2) {
        nx = width - 1 - x;
        ny = height - 1 - y;
      } else if (turns == 3) {
        nx = y;
        ny = width - 1 - x;
      }
      const std::size_t from = (std::size_t{y} * width + x) * channels,
                        to = (std::size_t{ny} * out_width + nx) * channels;
      for (std::uint32_t c = 0; c < channels; ++c) out[to + c] = values[from + c];
    }
  return out;
}

}  // namespace tangible
