// libFuzzer target: the .tgc cache parser, fed from memory (parse_cache runs the checks
// load_cache runs on a mapped file).
#include <cstddef>
#include <cstdint>
#include <span>

#include "fuzz_check.h"
#include "tangible/prep/cache.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tangible;
  const auto model = parse_cache(std::as_bytes(std::span(data, size)), "fuzz.tgc");
  if (model) {
    const HapticModel& m = *model;
    for (const std::uint32_t v : m.mesh.arrays().faces) TANGIBLE_FUZZ_CHECK(v < m.mesh.vertex_count());
    for (const std::uint32_t f : m.grid.arrays().cell_faces) TANGIBLE_FUZZ_CHECK(f < m.mesh.face_count());
  } else {
    TANGIBLE_FUZZ_CHECK(model.error().message().rfind("fuzz.tgc: ", 0) == 0);
  }
  return 0;
}
