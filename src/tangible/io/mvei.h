// MVE's MVEI images (libs/mve/image_io.cc): the depth maps dmrecon writes into each view folder
// (depth-L*.mvei). Only one-channel float images are read; every other type is refused.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "tangible/core/expected.h"

namespace tangible {

// A per-pixel depth image, rows top to bottom; 0 (or anything not finite and positive) means no
// depth. `ray_distance`: the value is the distance from the camera centre along the pixel
// centre's ray (MVE's dmrecon), else the depth along the camera's z axis (COLMAP).
struct DepthImage {
  std::uint32_t width = 0, height = 0;
  std::vector<float> values;
  bool ray_distance = true;

  bool empty() const { return width == 0 || height == 0; }
  float at(std::uint32_t x, std::uint32_t y) const { return values[std::size_t{y} * width + x]; }
};

// MVE's type codes (mve::ImageType), as stored in the header.
enum class MveiType : std::int32_t {
  kUnknown = 0,
  kUInt8 = 1,
  kUInt16 = 2,
  kUInt32 = 3,
  kUInt64 = 4,
  kSInt8 = 5,
  kSInt16 = 6,
  kSInt32 = 7,
  kSInt64 = 8,
  kFloat = 9,
  kDouble = 10,
};

// The 11-byte signature, then int32 width, height, channels and type (little-endian), then the
// pixels row by row, channels interleaved.
inline constexpr std::size_t kMveiHeaderBytes = 11 + 4 * 4;
// MVE's own loader limit (MVEI_MAX_PIXEL_AMOUNT); a header asking for more is refused.
inline constexpr std::uint64_t kMveiMaxPixels = std::uint64_t{1} << 28;

// Parses a one-channel float MVEI image as a dmrecon depth map (ray_distance = true). Refused,
// before any allocation: a bad signature, sizes that are not positive or over kMveiMaxPixels,
// other types or channel counts, and a file length other than the header's. `path` only names
// the source in errors ("PATH: byte 23: reason").
Expected<DepthImage> parse_mvei_depth(std::span<const std::byte> bytes, const std::string& path);
Expected<DepthImage> read_mvei_depth(const std::string& path);

// The finest depth map of an MVE view folder: its depth-L<N>.mvei with the lowest N; empty
// when there is none.
std::string depth_map_path(const std::string& view_folder);

// The image turned by `quarter_turns` (any integer; taken mod 4) clockwise. One turn maps pixel
// (x, y) of a W x H image to (H - 1 - y, x) of the H x W result, as View::upright_turns turns
// the photo.
DepthImage rotate_depth_clockwise(const DepthImage& image, int quarter_turns);

}  // namespace tangible
