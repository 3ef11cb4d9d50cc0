#include "tangible/io/image_info.h"

#include <climits>

#include <stb_image.h>

#include "tangible/core/file_io.h"

namespace tangible {

Expected<ImageInfo> parse_image_info(std::span<const std::byte> bytes, const std::string& path) {
  if (bytes.empty()) return Error{path, {}, "the image file is empty"};
  if (bytes.size() > static_cast<std::size_t>(INT_MAX)) return Error{path, {}, "the image file is larger than 2 GiB"};
  int w = 0, h = 0, comp = 0;
  // Reads the header only (stbi_info): no pixels are decoded.
  if (stbi_info_from_memory(reinterpret_cast<const stbi_uc*>(bytes.data()), static_cast<int>(bytes.size()), &w, &h,
                            &comp) == 0) {
    const char* why = stbi_failure_reason();
    return Error{path, {}, std::string("not a readable PNG or JPEG image (") + (why ? why : "unknown format") + ")"};
  }
  if (w <= 0 || h <= 0) return Error{path, {}, "the image header gives an empty size"};
  return ImageInfo{static_cast<std::uint32_t>(w), static_cast<std::uint32_t>(h), static_cast<std::uint32_t>(comp)};
}

Expected<ImageInfo> read_image_info(const std::string& path) {
  Expected<MappedFile> file = MappedFile::open(path);
  if (!file) return file.error();
  return parse_image_info(file->bytes(), path);
}

}  // namespace tangible
