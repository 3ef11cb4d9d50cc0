// Writing the sample as an MVE scene folder (the layout of makescene and sfmrecon, read by
// io/mve_scene.cpp and by MVE's own tools): per view meta.ini + undistorted.png, a binary PLY.
// The folder is written whole beside DIR (DIR.tmp-PID) and then put in DIR's place, so a run
// killed midway never leaves a DIR that load_scene would take for a complete scene.
#include "tangible/sample/make_sample.h"

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "tangible/core/file_io.h"

namespace tangible {
namespace {
namespace fs = std::filesystem;

// Shortest text that reads back to the same double.
std::string number(double x) {
  char buf[40];
  for (int digits = 10; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, x);
    if (std::strtod(buf, nullptr) == x) break;
  }
  return buf;
}

void put_u32(std::vector<std::byte>& out, std::uint32_t u) {
  for (int k = 0; k < 4; ++k) out.push_back(static_cast<std::byte>((u >> (8 * k)) & 0xFFu));  // little-endian
}

// Binary little-endian PLY as libmve writes it: float x y z, uchar red green blue, and
// "list uchar int vertex_indices".
Status write_colored_ply(const std::string& path, const SampleScene& scene) {
  const TriangleMesh& mesh = scene.mesh;
  const std::uint32_t V = mesh.vertex_count(), F = mesh.face_count();
  if (scene.vertex_rgb.size() != 3 * std::size_t{V})
    return Error{path,
                 {},
                 "the sample has " + std::to_string(scene.vertex_rgb.size() / 3) + " colours for " + std::to_string(V) +
                     " vertices"};
  for (std::uint32_t i : mesh.faces)
    if (i >= V) return Error{path, {}, "a face references vertex " + std::to_string(i) + " of " + std::to_string(V)};
  const std::string header = "ply\nformat binary_little_endian 1.0\ncomment tangible make-sample, seed " +
                             std::to_string(scene.truth.seed) + "\nelement vertex " + std::to_string(V) +
                             "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\n"
                             "property uchar green\nproperty uchar blue\nelement face " +
                             std::to_string(F) + "\nproperty list uchar int vertex_indices\nend_header\n";
  return write_file_atomic(path, [&](FileWriter& w) -> Status {
    w.write(header);
    constexpr std::uint32_t kChunk = 1 << 15;  // records per buffered write
    std::vector<std::byte> buffer;
    buffer.reserve(std::size_t{kChunk} * 15);
    for (std::uint32_t v0 = 0; v0 < V; v0 += kChunk) {
      buffer.clear();
      for (std::uint32_t v = v0; v < std::min(V, v0 + kChunk); ++v) {
        for (int k = 0; k < 3; ++k)
          put_u32(buffer,
                  std::bit_cast<std::uint32_t>(mesh.positions[3 * std::size_t{v} + static_cast<std::size_t>(k)]));
        for (int k = 0; k < 3; ++k)
          buffer.push_back(static_cast<std::byte>(scene.vertex_rgb[3 * std::size_t{v} + static_cast<std::size_t>(k)]));
      }
      w.write(buffer.data(), buffer.size());
    }
    for (std::uint32_t f0 = 0; f0 < F; f0 += kChunk) {
      buffer.clear();
      for (std::uint32_t f = f0; f < std::min(F, f0 + kChunk); ++f) {
        buffer.push_back(std::byte{3});
        for (int k = 0; k < 3; ++k) put_u32(buffer, mesh.faces[3 * std::size_t{f} + static_cast<std::size_t>(k)]);
      }
      w.write(buffer.data(), buffer.size());
    }
    return {};
  });
}

Status write_text(const std::string& path, const std::string& text) {
  return write_file_atomic(path, [&](FileWriter& w) -> Status {
    w.write(text);
    return {};
  });
}

}  // namespace

std::string mve_meta_text(const View& view) {
  const Intrinsics& k = view.camera;
  const double larger = std::max(k.width, k.height);
  // Inverse of mve::CameraInfo::fill_calibration (io/mve_scene.h, calibrate_mve_view).
  const bool landscape = k.width >= k.height;
  const double focal = landscape ? k.fx / larger : k.fy / larger;
  const double aspect = k.fy / k.fx;
  std::string text =
      "# MVE view meta data is stored in INI-file syntax.\n"
      "# This file is generated, formatting will get lost.\n\n[camera]\n";
  text += "focal_length = " + number(focal) + "\n";
  text += "pixel_aspect = " + number(aspect) + "\n";
  text += "principal_point = " + number(k.cx / k.width) + " " + number(k.cy / k.height) + "\n";
  text += "radial_distortion = " + number(k.distortion[0]) + " " + number(k.distortion[1]) + "\n";
  text += "rotation =";
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) text += " " + number(view.camera_R_world(r, c));
  text += "\ntranslation =";
  for (int i = 0; i < 3; ++i) text += " " + number(view.camera_t_world[i]);
  text += "\n\n[view]\nid = " + std::to_string(view.id) + "\nname = " + view.name + "\n";
  return text;
}

std::string sample_truth_json(const SampleScene& scene) {
  const SampleTruth& t = scene.truth;
  const auto field = [](const char* key, std::uint64_t value, bool last = false) {
    return std::string("  \"") + key + "\": " + std::to_string(value) + (last ? "\n" : ",\n");
  };
  std::string json = "{\n";
  json += field("seed", t.seed);
  json += field("vertices", t.vertices);
  json += field("faces", t.faces);
  json += field("views", scene.views.size());
  json += field("duplicate_vertices", t.duplicate_vertices);
  json += field("zero_area_faces", t.zero_area_faces);
  json += field("holes", t.holes);
  json += field("hole_faces_removed", t.hole_faces_removed);
  json += field("flipped_faces", t.flipped_faces);
  json += field("dense_faces", t.dense_faces);
  json += field("dense_levels", t.dense_levels);
  json += field("components", t.components);
  json += field("unreferenced_vertices", t.unreferenced_vertices);
  json += field("clean_vertices", t.clean_vertices);
  json += field("clean_faces", t.clean_faces);
  json += field("boundary_edges", t.boundary_edges);
  json += field("inconsistent_edges", t.inconsistent_edges);
  json += "  \"object_center\": [" + number(scene.object_center.x()) + ", " + number(scene.object_center.y()) + ", " +
          number(scene.object_center.z()) + "],\n";
  json += "  \"object_radius\": " + number(scene.object_radius) + ",\n";
  json += "  \"mesh\": \"" + std::string(kSampleMeshFile) + "\"\n}\n";
  return json;
}

namespace {

Status write_scene_files(const fs::path& root, const SampleScene& scene,
                         const std::function<Expected<Image>(const View&)>& render_photo) {
  std::error_code ec;
  fs::create_directories(root / "views", ec);
  if (ec) return Error{(root / "views").string(), {}, "cannot create the folder: " + ec.message()};
  for (const View& view : scene.views) {
    char name[32];
    std::snprintf(name, sizeof name, "view_%04u.mve", view.id);
    const fs::path view_dir = root / "views" / name;
    fs::create_directories(view_dir, ec);
    if (ec) return Error{view_dir.string(), {}, "cannot create the folder: " + ec.message()};
    Expected<Image> photo = render_photo(view);
    if (!photo) return photo.error();
    const std::string photo_path = (view_dir / "undistorted.png").string();
    if (photo->width != view.camera.width || photo->height != view.camera.height)
      return Error{photo_path,
                   {},
                   "the photo is " + std::to_string(photo->width) + "x" + std::to_string(photo->height) +
                       " but the camera is calibrated for " + std::to_string(view.camera.width) + "x" +
                       std::to_string(view.camera.height)};
    if (Status s = write_png(photo_path, *photo); !s) return s;
    if (Status s = write_text((view_dir / "meta.ini").string(), mve_meta_text(view)); !s) return s;
  }
  if (Status s = write_colored_ply((root / kSampleMeshFile).string(), scene); !s) return s;
  return write_text((root / kSampleTruthFile).string(), sample_truth_json(scene));
}

// Removes DIR.tmp-PID siblings whose process is gone (runs that were killed).
void remove_dead_temporaries(const fs::path& root) {
  std::error_code ec;
  const fs::path parent = root.parent_path().empty() ? fs::path(".") : root.parent_path();
  const std::string prefix = root.filename().string() + ".tmp-";
  std::vector<fs::path> dead;
  for (const fs::directory_entry& e : fs::directory_iterator(parent, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) != 0 || name.size() == prefix.size()) continue;
    const std::string digits = name.substr(prefix.size());
    if (!std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }) || digits.size() > 9)
      continue;
    const pid_t pid = static_cast<pid_t>(std::stol(digits));
    if (pid > 0 && pid != getpid() && kill(pid, 0) != 0 && errno == ESRCH) dead.push_back(e.path());
  }
  for (const fs::path& p : dead) fs::remove_all(p, ec);
}

// Puts the finished folder `tmp` in `root`'s place: a rename, or, when root exists, an atomic
// exchange (renameat2 RENAME_EXCHANGE) after which the old folder is removed. Where the file
// system cannot exchange, the old folder is moved aside first (root is then missing for the
// moment between two renames, never half-written).
Status publish_folder(const fs::path& tmp, const fs::path& root) {
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(root, ec))) {
    fs::rename(tmp, root, ec);
    if (ec) return Error{root.string(), {}, "cannot move the finished scene into place: " + ec.message()};
    return {};
  }
  if (renameat2(AT_FDCWD, tmp.c_str(), AT_FDCWD, root.c_str(), RENAME_EXCHANGE) == 0) {
    fs::remove_all(tmp, ec);  // now the old folder
    return {};
  }
  const fs::path old = root.string() + ".old-" + std::to_string(getpid());
  fs::rename(root, old, ec);
  if (ec) return Error{root.string(), {}, "cannot move the old folder aside: " + ec.message()};
  fs::rename(tmp, root, ec);
  if (ec) {
    std::error_code back;
    fs::rename(old, root, back);
    return Error{root.string(), {}, "cannot move the finished scene into place: " + ec.message()};
  }
  fs::remove_all(old, ec);
  return {};
}

}  // namespace

Status write_mve_scene(const std::string& dir, const SampleScene& scene,
                       const std::function<Expected<Image>(const View&)>& render_photo) {
  fs::path root = fs::path(dir).lexically_normal();
  if (root.filename().empty()) root = root.parent_path();  // "out/" names the folder "out"
  if (root.empty()) return Error{dir, {}, "not a folder name"};
  remove_dead_temporaries(root);
  const fs::path tmp = root.string() + ".tmp-" + std::to_string(getpid());
  std::error_code ec;
  fs::remove_all(tmp, ec);  // left by an earlier call of this process
  if (Status s = write_scene_files(tmp, scene, render_photo); !s) {
    fs::remove_all(tmp, ec);
    return s;
  }
  return publish_folder(tmp, root);
}

}  // namespace tangible
