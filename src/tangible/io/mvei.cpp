// MVEI reader. Layout as MVE's load_mvei_file reads it (libs/mve/image_io.cc): signature
// "\x89MVE_IMAGE\n", int32 width, height, channels, type, then width * height * channels
// values of that type. Every header field is checked against the file's length before the
// pixels are allocated.
#include "tangible/io/mvei.h"

#include <bit>
#include <cstring>
#include <filesystem>
#include <string_view>
#include <system_error>

#include "tangible/core/file_io.h"
#include "tangible/core/quarter_turns.h"

namespace tangible {
namespace {

constexpr char kMveiSignature[11] = {'\x89', 'M', 'V', 'E', '_', 'I', 'M', 'A', 'G', 'E', '\n'};

std::int32_t read_le_i32(const std::byte* p) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(p[i]) << (8 * i);
  return static_cast<std::int32_t>(v);
}

const char* type_name(std::int32_t type) {
  switch (static_cast<MveiType>(type)) {
    case MveiType::kUnknown: return "unknown";
    case MveiType::kUInt8: return "uint8";
    case MveiType::kUInt16: return "uint16";
    case MveiType::kUInt32: return "uint32";
    case MveiType::kUInt64: return "uint64";
    case MveiType::kSInt8: return "int8";
    case MveiType::kSInt16: return "int16";
    case MveiType::kSInt32: return "int32";
    case MveiType::kSInt64: return "int64";
    case MveiType::kFloat: return "float";
    case MveiType::kDouble: return "double";
  }
  return "invalid";
}

Error at_byte(const std::string& path, std::size_t offset, std::string reason) {
  return Error{path, "byte " + std::to_string(offset), std::move(reason)};
}

}  // namespace

Expected<DepthImage> parse_mvei_depth(std::span<const std::byte> bytes, const std::string& path) {
  if (bytes.size() < sizeof kMveiSignature || std::memcmp(bytes.data(), kMveiSignature, sizeof kMveiSignature) != 0)
    return at_byte(path, 0, "not an MVE image (expected the signature \\x89MVE_IMAGE\\n)");
  if (bytes.size() < kMveiHeaderBytes)
    return at_byte(path, bytes.size(),
                   "the file ends inside the MVEI header (" + std::to_string(kMveiHeaderBytes) + " bytes)");
  const std::byte* h = bytes.data() + sizeof kMveiSignature;
  const std::int32_t width = read_le_i32(h), height = read_le_i32(h + 4);
  const std::int32_t channels = read_le_i32(h + 8), type = read_le_i32(h + 12);
  if (width <= 0 || height <= 0)
    return at_byte(path, 11, "image size " + std::to_string(width) + "x" + std::to_string(height) + " is not positive");
  const std::uint64_t pixels = static_cast<std::uint64_t>(width) * static_cast<std::uint64_t>(height);
  if (pixels > kMveiMaxPixels)
    return at_byte(path, 11,
                   "image size " + std::to_string(width) + "x" + std::to_string(height) + " is over the limit of " +
                       std::to_string(kMveiMaxPixels) + " pixels");
  if (type != static_cast<std::int32_t>(MveiType::kFloat))
    return at_byte(
        path, 23,
        std::string("pixel type ") + type_name(type) + " (" + std::to_string(type) + ") is not a depth map's (float)");
  if (channels != 1) return at_byte(path, 19, "a depth map has 1 channel, this image has " + std::to_string(channels));
  const std::uint64_t want = kMveiHeaderBytes + pixels * sizeof(float);
  if (bytes.size() != want)
    return at_byte(path, bytes.size() < want ? bytes.size() : want,
                   "a " + std::to_string(width) + "x" + std::to_string(height) + " float image takes " +
                       std::to_string(want) + " bytes, the file has " + std::to_string(bytes.size()));
  DepthImage out;
  out.width = static_cast<std::uint32_t>(width);
  out.height = static_cast<std::uint32_t>(height);
  out.ray_distance = true;  // dmrecon's convention (see the relief's depth conversion)
  out.values.resize(static_cast<std::size_t>(pixels));
  std::memcpy(out.values.data(), bytes.data() + kMveiHeaderBytes, static_cast<std::size_t>(pixels) * sizeof(float));
  if constexpr (std::endian::native == std::endian::big)
    for (float& v : out.values) v = std::bit_cast<float>(__builtin_bswap32(std::bit_cast<std::uint32_t>(v)));
  return out;
}

Expected<DepthImage> read_mvei_depth(const std::string& path) {
  Expected<MappedFile> file = MappedFile::open(path);
  if (!file) return file.error();
  return parse_mvei_depth(file->bytes(), path);
}

std::string depth_map_path(const std::string& view_folder) {
  std::error_code ec;
  std::string best;
  long best_level = -1;
  for (std::filesystem::directory_iterator it(view_folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    constexpr std::string_view kPrefix = "depth-L", kSuffix = ".mvei";
    if (name.size() <= kPrefix.size() + kSuffix.size() || !name.starts_with(kPrefix) || !name.ends_with(kSuffix))
      continue;
    const std::string digits = name.substr(kPrefix.size(), name.size() - kPrefix.size() - kSuffix.size());
    if (digits.size() > 6 || digits.find_first_not_of("0123456789") != std::string::npos) continue;
    const long level = std::stol(digits);
    if (best_level < 0 || level < best_level) {
      best_level = level;
      best = it->path().string();
    }
  }
  return best;
}

DepthImage rotate_depth_clockwise(const DepthImage& image, int quarter_turns) {
  const bool swap = normalized_quarter_turns(quarter_turns) % 2 == 1;
  DepthImage out;
  out.ray_distance = image.ray_distance;
  out.width = swap ? image.height : image.width;
  out.height = swap ? image.width : image.height;
  out.values = turned_grid_clockwise(std::span<const float>(image.values), image.width, image.height, 1, quarter_turns);
  return out;
}

}  // namespace tangible
