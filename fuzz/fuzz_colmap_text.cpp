// libFuzzer target: COLMAP text models. The first byte picks the file (0 cameras.txt,
// 1 images.txt, 2 points3D.txt); the rest is its content.
#include <cstddef>
#include <cstdint>

#include "colmap_checks.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tangible;
  if (size < 1) return 0;
  const std::uint8_t which = data[0] % 3;
  const auto text = fuzz::as_text(data + 1, size - 1);
  ColmapModel model;
  const Status status = which == 0   ? parse_colmap_cameras_text(text, "cameras.txt", model)
                        : which == 1 ? parse_colmap_images_text(text, "images.txt", model)
                                     : parse_colmap_points_text(text, "points3D.txt", model);
  if (status) fuzz::check_colmap(model);
  return 0;
}
