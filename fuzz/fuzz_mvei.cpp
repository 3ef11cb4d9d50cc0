// libFuzzer target: MVE's MVEI depth maps (io/mvei.h). A parsed map has the size its header
// names, within the pixel limit, and one value per pixel; a refusal names the source.
#include <cstddef>
#include <cstdint>
#include <span>

#include "fuzz_check.h"
#include "tangible/io/mvei.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tangible;
  const auto bytes = std::as_bytes(std::span<const std::uint8_t>(data, size));
  const Expected<DepthImage> image = parse_mvei_depth(bytes, "fuzz.mvei");
  if (!image) {
    TANGIBLE_FUZZ_CHECK(image.error().message().find("fuzz.mvei") != std::string::npos);
    return 0;
  }
  TANGIBLE_FUZZ_CHECK(image->width > 0 && image->height > 0);
  TANGIBLE_FUZZ_CHECK(std::uint64_t{image->width} * image->height <= kMveiMaxPixels);
  TANGIBLE_FUZZ_CHECK(image->values.size() == std::size_t{image->width} * image->height);
  TANGIBLE_FUZZ_CHECK(size == kMveiHeaderBytes + 4 * image->values.size());
  return 0;
}
