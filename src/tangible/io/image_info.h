// The size of a photo (PNG or JPEG) from its header alone, through stb_image (Debian's
// libstb). The viewer decodes the pixels later; scene loading only needs the size.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "tangible/core/expected.h"

namespace tangible {

struct ImageInfo {
  std::uint32_t width = 0, height = 0;
  std::uint32_t channels = 0;  // as stored: 1 grey, 2 grey + alpha, 3 RGB, 4 RGBA
};

// `path` only names the file in errors.
Expected<ImageInfo> parse_image_info(std::span<const std::byte> bytes, const std::string& path);
Expected<ImageInfo> read_image_info(const std::string& path);

}  // namespace tangible
