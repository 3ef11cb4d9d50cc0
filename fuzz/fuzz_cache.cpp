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
    // The surface cells answer in range and their probes end (a table with no free slot would
    // hang here), at every vertex and at the cubes' own corner.
    for (std::uint32_t v = 0; v < m.mesh.vertex_count(); ++v) {
      const FaceId f = m.surface_cells.face_near(m.mesh.position(v));
      TANGIBLE_FUZZ_CHECK(f == kInvalidId || f < m.mesh.face_count());
    }
    const auto& c = m.surface_cells.arrays();
    const FaceId corner = m.surface_cells.face_near(
        Vec3f(static_cast<float>(c.origin[0]), static_cast<float>(c.origin[1]), static_cast<float>(c.origin[2])));
    TANGIBLE_FUZZ_CHECK(corner == kInvalidId || corner < m.mesh.face_count());
  } else {
    TANGIBLE_FUZZ_CHECK(model.error().message().rfind("fuzz.tgc: ", 0) == 0);
  }
  return 0;
}
