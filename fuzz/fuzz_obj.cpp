// libFuzzer target: parse_obj (Wavefront OBJ) on arbitrary bytes; an accepted mesh
// must pass check_mesh.
#include <cstddef>
#include <cstdint>

#include "mesh_checks.h"
#include "tangible/io/mesh_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto mesh = tangible::parse_obj(tangible::fuzz::as_bytes(data, size), "fuzz.obj");
  if (mesh)
    tangible::fuzz::check_mesh(*mesh);
  else
    TANGIBLE_FUZZ_CHECK(!mesh.error().message().empty());
  return 0;
}
