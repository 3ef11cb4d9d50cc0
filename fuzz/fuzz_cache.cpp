// libFuzzer target: the .tgc cache loader. load_cache only reads from a path (it maps the
// file), so each input is written to one temporary file per process in /tmp first.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "fuzz_check.h"
#include "tangible/prep/cache.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tangible;
  static const std::string path = "/tmp/tangible-fuzz-cache-" + std::to_string(getpid()) + ".tgc";
  std::FILE* f = std::fopen(path.c_str(), "wb");
  TANGIBLE_FUZZ_CHECK(f != nullptr);
  TANGIBLE_FUZZ_CHECK(size == 0 || std::fwrite(data, 1, size, f) == size);
  TANGIBLE_FUZZ_CHECK(std::fclose(f) == 0);
  const auto model = load_cache(path);
  if (model) {
    const HapticModel& m = *model;
    for (const std::uint32_t v : m.mesh.arrays().faces) TANGIBLE_FUZZ_CHECK(v < m.mesh.vertex_count());
  }
  return 0;
}
