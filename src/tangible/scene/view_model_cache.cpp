#include "tangible/scene/view_model_cache.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <sstream>

#include "tangible/core/file_io.h"
#include "tangible/io/mvei.h"
#include "tangible/prep/cache.h"

namespace tangible {

namespace {

namespace fs = std::filesystem;

constexpr char kReliefMagic[8] = {'T', 'G', 'R', 'E', 'L', 'I', 'E', 'F'};
// 2: the inputs' signature.
constexpr std::uint32_t kReliefVersion = 2;

// The .relief file's fixed part; then the face map (u32 each), the depth and the mesh's depth
// (f32 per grid pixel), the sources (u8 per pixel) and the checksum of all before it (u64).
struct ReliefHeader {
  char magic[8];
  std::uint32_t version, width, height, faces;
  double offset, backdrop_depth, fx, fy, cx, cy;
  std::uint64_t inputs;  // inputs_signature() when written
};
static_assert(sizeof(ReliefHeader) == 80, "no padding");

std::uint64_t fnv1a(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (const char c : text) h = (h ^ static_cast<unsigned char>(c)) * 0x100000001b3ull;
  return h;
}

// The inputs' sizes and modification times (nanoseconds), hashed: a cache is used only while
// they are all as they were when it was written, so a file put back with an older time (a
// copy that keeps times, a restore) is noticed as well as a newer one.
std::uint64_t inputs_signature(const std::vector<std::string>& inputs) {
  std::string text;
  for (const std::string& input : inputs) {
    std::error_code ec;
    const auto size = fs::file_size(input, ec);
    const auto time = fs::last_write_time(input, ec);
    text += input + '|' + std::to_string(ec ? 0 : size) + '|' +
            std::to_string(ec ? 0 : time.time_since_epoch().count()) + '\n';
  }
  return fnv1a(text);
}

bool finite_and_positive(double x) { return std::isfinite(x) && x > 0; }

}  // namespace

ViewModelFiles view_model_files(const Scene& scene, std::uint32_t view_index, ReliefMode mode, const DeviceBox& box,
                                const std::string& model_path, const PrepOptions& prep) {
  const View& view = scene.views[view_index];
  std::error_code ec;
  const fs::path absolute_model = fs::absolute(model_path, ec);
  std::ostringstream key;
  key.precision(9);
  key << to_string(mode) << '|' << box.size_mm.transpose() << '|' << box.center_mm.transpose() << '|'
      << view.upright_turns << '|' << absolute_model.string() << '|' << view.name << '|' << kReliefVersion << '|'
      << kCacheVersion << '|' << prep.clean.weld_eps << '|' << prep.orient << '|' << prep.max_hole_edges << '|'
      << prep.grid.max_faces_per_cell << '|' << prep.grid.cell_size;
  char name[48];
  std::snprintf(name, sizeof name, "view-%04u-%016llx", view.id, static_cast<unsigned long long>(fnv1a(key.str())));
  const fs::path base = fs::path(scene.folder) / ".tangible" / name;
  ViewModelFiles files{base.string() + ".tgc", base.string() + ".relief", {model_path}};
  const auto add_if_there = [&](const fs::path& p) {
    if (fs::exists(p, ec)) files.inputs.push_back(p.string());
  };
  if (!view.image_path.empty()) {
    files.inputs.push_back(view.image_path);
    const fs::path view_folder = fs::path(view.image_path).parent_path();
    if (scene.format == SceneFormat::kMve) {
      add_if_there(view_folder / "meta.ini");
      const std::string depth = depth_map_path(view_folder.string());
      if (!depth.empty()) files.inputs.push_back(depth);
    }
  }
  if (scene.format == SceneFormat::kColmap)
    for (const char* file : {"cameras.bin", "cameras.txt", "images.bin", "images.txt"})
      add_if_there(fs::path(scene.folder) / file);
  return files;
}

std::optional<CachedViewModel> load_view_model(const ViewModelFiles& files, const View& view, std::uint32_t full_faces,
                                               std::string& why) {
  why.clear();
  std::error_code ec;
  if (!fs::exists(files.model, ec) || !fs::exists(files.relief, ec)) return std::nullopt;
  Expected<MappedFile> mapped = MappedFile::open(files.relief, true);
  if (!mapped) return why = mapped.error().message(), std::nullopt;
  const std::span<const std::byte> bytes = mapped->bytes();
  const auto bad = [&](std::size_t at, const std::string& reason) {
    why = files.relief + ": byte " + std::to_string(at) + ": " + reason;
    return std::nullopt;
  };
  ReliefHeader h;
  if (bytes.size() < sizeof h) return bad(0, "shorter than its header");
  std::memcpy(&h, bytes.data(), sizeof h);
  if (std::memcmp(h.magic, kReliefMagic, sizeof kReliefMagic) != 0) return bad(0, "not a tangible relief file");
  if (h.version != kReliefVersion)
    return bad(8, "version " + std::to_string(h.version) + ", not " + std::to_string(kReliefVersion));
  const std::uint64_t pixels = std::uint64_t{h.width} * h.height;
  if (h.width == 0 || h.height == 0 || pixels > kMveiMaxPixels) return bad(12, "a grid of no or too many pixels");
  if (!finite_and_positive(h.fx) || !finite_and_positive(h.fy) || !std::isfinite(h.cx) || !std::isfinite(h.cy) ||
      !std::isfinite(h.offset) || h.offset < 0 || !std::isfinite(h.backdrop_depth) || h.backdrop_depth < 0)
    return bad(24, "a camera or depth that is not a finite positive number");
  const std::uint64_t expected = sizeof h + 4ull * h.faces + 9 * pixels + 8;
  if (bytes.size() != expected)
    return bad(sizeof h, std::to_string(bytes.size()) + " bytes where the header gives " + std::to_string(expected));
  std::uint64_t sum = 0;
  std::memcpy(&sum, bytes.data() + bytes.size() - 8, 8);
  if (sum != cache_checksum(bytes.first(bytes.size() - 8))) return bad(bytes.size() - 8, "checksum mismatch");
  if (h.inputs != inputs_signature(files.inputs))
    return why = files.relief + ": an input's size or time differs from when it was written", std::nullopt;

  CachedViewModel out;
  std::size_t at = sizeof h;
  out.full_face_of.resize(h.faces);
  std::memcpy(out.full_face_of.data(), bytes.data() + at, 4ull * h.faces);
  for (std::size_t i = 0; i < h.faces; ++i)
    if (out.full_face_of[i] != kInvalidId && out.full_face_of[i] >= full_faces)
      return bad(at + 4 * i, "a face beyond the mesh's " + std::to_string(full_faces));
  at += 4ull * h.faces;
  Relief& r = out.relief;
  r.width = h.width, r.height = h.height, r.offset = h.offset, r.backdrop_depth = h.backdrop_depth;
  Intrinsics k;
  k.width = h.width, k.height = h.height, k.fx = h.fx, k.fy = h.fy, k.cx = h.cx, k.cy = h.cy;
  r.camera = ViewCamera(k, view.camera_R_world, view.camera_t_world);
  r.depth.resize(pixels);
  r.mesh_depth.resize(pixels);
  r.source.resize(pixels);
  std::memcpy(r.depth.data(), bytes.data() + at, 4 * pixels);
  at += 4 * pixels;
  std::memcpy(r.mesh_depth.data(), bytes.data() + at, 4 * pixels);
  for (std::size_t i = 0; i < pixels; ++i)
    if (!std::isfinite(r.depth[i]) || r.depth[i] < 0 || !std::isfinite(r.mesh_depth[i]) || r.mesh_depth[i] < 0)
      return bad(sizeof h + 4ull * h.faces + 4 * i, "a depth that is not a finite number of at least 0");
  at += 4 * pixels;
  for (std::size_t i = 0; i < pixels; ++i) {
    const auto s = static_cast<std::uint8_t>(bytes[at + i]);
    if (s > static_cast<std::uint8_t>(ReliefSource::kBackdrop)) return bad(at + i, "an unknown pixel source");
    r.source[i] = static_cast<ReliefSource>(s);
  }

  Expected<HapticModel> model = load_cache(files.model);
  if (!model) return why = model.error().message(), std::nullopt;
  if (model->mesh.face_count() != h.faces)
    return why = files.model + ": " + std::to_string(model->mesh.face_count()) + " faces, its face map " +
                 std::to_string(h.faces),
           std::nullopt;
  out.model = std::move(*model);
  return out;
}

Status save_view_model(const ViewModelFiles& files, const HapticModel& model, const std::vector<FaceId>& full_face_of,
                       const Relief& relief) {
  const std::size_t pixels = std::size_t{relief.width} * relief.height;
  if (relief.depth.size() != pixels || relief.mesh_depth.size() != pixels || relief.source.size() != pixels ||
      full_face_of.size() != model.mesh.face_count())
    return make_error("a view model whose relief arrays or face map do not match their sizes");
  std::error_code ec;
  fs::create_directories(fs::path(files.model).parent_path(), ec);
  if (ec) return Error{fs::path(files.model).parent_path().string(), {}, "cannot make the folder: " + ec.message()};
  if (Status s = save_cache(files.model, model); !s) return s;
  ReliefHeader h{};
  std::memcpy(h.magic, kReliefMagic, sizeof kReliefMagic);
  h.version = kReliefVersion;
  h.width = relief.width, h.height = relief.height;
  h.faces = static_cast<std::uint32_t>(full_face_of.size());
  h.offset = relief.offset, h.backdrop_depth = relief.backdrop_depth;
  const Intrinsics& k = relief.camera.intrinsics();
  h.fx = k.fx, h.fy = k.fy, h.cx = k.cx, h.cy = k.cy;
  h.inputs = inputs_signature(files.inputs);
  std::vector<std::byte> bytes(sizeof h + 4 * full_face_of.size() + 9 * relief.depth.size());
  std::byte* p = bytes.data();
  const auto put = [&](const void* data, std::size_t size) {
    std::memcpy(p, data, size);
    p += size;
  };
  put(&h, sizeof h);
  put(full_face_of.data(), 4 * full_face_of.size());
  put(relief.depth.data(), 4 * relief.depth.size());
  put(relief.mesh_depth.data(), 4 * relief.mesh_depth.size());
  put(relief.source.data(), relief.source.size());
  const std::uint64_t sum = cache_checksum(bytes);
  return write_file_atomic(files.relief, [&](FileWriter& w) -> Status {
    w.write(bytes);
    w.write(&sum, sizeof sum);
    return {};
  });
}

}  // namespace tangible
