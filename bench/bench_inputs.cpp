#include "bench_inputs.h"

#include <cmath>
#include <filesystem>

#include <fmt/format.h>

#include "tangible/mesh/generate.h"
#include "tangible/prep/cache.h"

namespace tangible::bench {

std::string input_path(const std::string& work_dir, std::uint64_t faces) {
  return (std::filesystem::path(work_dir) / fmt::format("monstree-{}.ply", faces)).string();
}
std::string cache_path(const std::string& work_dir, std::uint64_t faces) {
  return (std::filesystem::path(work_dir) / fmt::format("monstree-{}.tgc", faces)).string();
}

Status make_input(const TriangleMesh& base, std::uint64_t faces, const std::string& path) {
  TriangleMesh mesh = base;
  while (mesh.face_count() < faces) mesh = subdivide_1to4(mesh);
  mesh.faces.resize(3 * std::min<std::uint64_t>(faces, mesh.face_count()));
  split_into_duplicates(mesh, 0.01, 1);
  return write_ply(path, mesh);
}

Expected<HapticModel> benchmark_model(const TriangleMesh& base, double millions, const std::string& work_dir,
                                      CacheMemory memory) {
  std::filesystem::create_directories(work_dir);
  const auto faces = static_cast<std::uint64_t>(std::llround(millions * 1e6));
  const std::string cache = cache_path(work_dir, faces);
  if (std::filesystem::exists(cache)) {
    Expected<HapticModel> loaded = load_cache(cache, memory);
    if (loaded) return loaded;
  }
  const std::string input = input_path(work_dir, faces);
  if (!std::filesystem::exists(input)) {
    Status made = make_input(base, faces, input);
    if (!made) return made.error();
  }
  Expected<HapticModel> model = load_haptic_model(input, {});
  if (!model) return model;
  Status saved = save_cache(cache, *model);
  if (!saved) return saved.error();
  return load_cache(cache, memory);
}

}  // namespace tangible::bench
