// libFuzzer target: COLMAP binary models. The first byte picks the file (0 cameras.bin,
// 1 images.bin, 2 points3D.bin); the rest is its content.
#include <cstddef>
#include <cstdint>

#include "colmap_checks.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tangible;
  if (size < 1) return 0;
  const std::uint8_t which = data[0] % 3;
  const auto bytes = fuzz::as_bytes(data + 1, size - 1);
  ColmapModel model;
  const Status status = which == 0   ? parse_colmap_cameras_binary(bytes, "cameras.bin", model)
                        : which == 1 ? parse_colmap_images_binary(bytes, "images.bin", model)
                                     : parse_colmap_points_binary(bytes, "points3D.bin", model);
  if (status) fuzz::check_colmap(model);
  return 0;
}
