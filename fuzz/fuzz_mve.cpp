// libFuzzer target: the MVE scene readers on arbitrary bytes. The first byte picks the file:
// 0 a view's meta.ini (parse_mve_meta, through IniFile), 1 the bundle synth_0.out,
// 2 prebundle.sfm; the rest is the file's content.
#include <cstddef>
#include <cstdint>

#include "fuzz_check.h"
#include "tangible/io/mve_scene.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tangible;
  if (size < 1) return 0;
  const std::uint8_t which = data[0] % 3;
  ++data;
  --size;
  if (which == 0) {
    const auto meta = parse_mve_meta(fuzz::as_text(data, size), "meta.ini");
    (void)meta;
  } else if (which == 1) {
    const auto bundle = parse_mve_bundle(fuzz::as_text(data, size), "synth_0.out");
    if (bundle) {
      const MveBundle& b = *bundle;
      TANGIBLE_FUZZ_CHECK(b.colors.size() == b.positions.size());
      TANGIBLE_FUZZ_CHECK(b.reference_offsets.size() == b.positions.size() + 1);
      TANGIBLE_FUZZ_CHECK(b.reference_offsets.back() == b.references.size());
      for (const auto& r : b.references) TANGIBLE_FUZZ_CHECK(r.view < b.cameras.size());
    }
  } else {
    const auto pre = parse_mve_prebundle(fuzz::as_bytes(data, size), "prebundle.sfm");
    if (pre) {
      const MvePrebundle& p = *pre;
      TANGIBLE_FUZZ_CHECK(!p.offsets.empty());
      TANGIBLE_FUZZ_CHECK(2 * static_cast<std::size_t>(p.offsets.back()) == p.positions.size());
    }
  }
  return 0;
}
