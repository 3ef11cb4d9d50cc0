// Photo pixels: decoding PNG/JPEG (stb_image, Debian's libstb) for the viewer and writing PNG
// screenshots and sample photos (stb_image_write), always through write_file_atomic.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "tangible/core/expected.h"

namespace tangible {

// 8-bit pixels, rows top to bottom, `channels` bytes per pixel (3 RGB or 4 RGBA).
struct Image {
  std::uint32_t width = 0, height = 0, channels = 4;
  std::vector<std::uint8_t> pixels;

  static Image filled(std::uint32_t width, std::uint32_t height, std::uint32_t channels, std::uint8_t value = 0) {
    Image image{width, height, channels, {}};
    image.pixels.assign(std::size_t{width} * height * channels, value);
    return image;
  }
  bool empty() const { return width == 0 || height == 0; }
  std::uint8_t* at(std::uint32_t x, std::uint32_t y) { return &pixels[(std::size_t{y} * width + x) * channels]; }
  const std::uint8_t* at(std::uint32_t x, std::uint32_t y) const {
    return &pixels[(std::size_t{y} * width + x) * channels];
  }
};

// The largest photo tangible decodes; a header asking for more is refused before any allocation.
inline constexpr std::uint64_t kMaxImagePixels = 1ull << 28;  // 268 Mpixel

// Decodes to RGBA (channels = 4). Errors name the file and stb's reason.
Expected<Image> decode_image(std::span<const std::byte> bytes, const std::string& path);
Expected<Image> read_image(const std::string& path);

// Writes a PNG (3 or 4 channels) atomically.
Status write_png(const std::string& path, const Image& image);

}  // namespace tangible
