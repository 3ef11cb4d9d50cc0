#include "tangible/io/image.h"

#include <stb_image.h>
#include <stb_image_write.h>

#include <limits>

#include "tangible/core/file_io.h"
#include "tangible/io/image_info.h"

namespace tangible {

Expected<Image> decode_image(std::span<const std::byte> bytes, const std::string& path) {
  // The header first: its size is checked before stb allocates anything.
  Expected<ImageInfo> info = parse_image_info(bytes, path);
  if (!info) return info.error();
  if (std::uint64_t{info->width} * info->height > kMaxImagePixels) {
    return Error{path, "byte 0",
                 "the image is " + std::to_string(info->width) + " x " + std::to_string(info->height) +
                     " pixels, more than tangible decodes (" + std::to_string(kMaxImagePixels) + ")"};
  }
  if (bytes.size() > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    return Error{path, {}, "the file is larger than 2 GiB"};
  }
  int width = 0, height = 0, channels = 0;
  stbi_uc* pixels = stbi_load_from_memory(reinterpret_cast<const stbi_uc*>(bytes.data()),
                                          static_cast<int>(bytes.size()), &width, &height, &channels, 4);
  if (pixels == nullptr) return Error{path, {}, std::string("cannot decode the image: ") + stbi_failure_reason()};
  Image image;
  image.width = static_cast<std::uint32_t>(width);
  image.height = static_cast<std::uint32_t>(height);
  image.channels = 4;
  image.pixels.assign(pixels, pixels + std::size_t{image.width} * image.height * 4);
  stbi_image_free(pixels);
  return image;
}

Expected<Image> read_image(const std::string& path) {
  Expected<MappedFile> file = MappedFile::open(path);
  if (!file) return file.error();
  return decode_image(file->bytes(), path);
}

namespace {
void append_to_vector(void* context, void* data, int size) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(context);
  const auto* bytes = static_cast<const std::uint8_t*>(data);
  out->insert(out->end(), bytes, bytes + size);
}
}  // namespace

Status write_png(const std::string& path, const Image& image) {
  if (image.empty() || (image.channels != 3 && image.channels != 4) ||
      image.pixels.size() != std::size_t{image.width} * image.height * image.channels) {
    return Error{path, {}, "cannot write an empty or malformed image"};
  }
  std::vector<std::uint8_t> encoded;
  const int ok = stbi_write_png_to_func(append_to_vector, &encoded, static_cast<int>(image.width),
                                        static_cast<int>(image.height), static_cast<int>(image.channels),
                                        image.pixels.data(), static_cast<int>(image.width * image.channels));
  if (ok == 0) return Error{path, {}, "PNG encoding failed"};
  return write_file_atomic(path, [&](FileWriter& out) -> Status {
    out.write(encoded.data(), encoded.size());
    return {};
  });
}

}  // namespace tangible
