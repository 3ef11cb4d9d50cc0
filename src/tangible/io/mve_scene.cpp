#include "tangible/io/mve_scene.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <unordered_map>

#include <Eigen/LU>

#include "tangible/core/file_io.h"
#include "tangible/io/exif.h"
#include "tangible/io/image_info.h"
#include "tangible/io/ini_file.h"
#include "tangible/io/line_reader.h"
#include "tangible/io/scene_checks.h"

namespace tangible {
namespace fs = std::filesystem;
using io_detail::LineReader;
using io_detail::parse_number;
using io_detail::split_tokens;

// ---------------------------------------------------------------- meta.ini

Expected<MveViewMeta> parse_mve_meta(std::string_view text, const std::string& path) {
  Expected<IniFile> ini = IniFile::parse(text, path);
  if (!ini) return ini.error();
  MveViewMeta meta;
  Expected<double> id = ini->number("view", "id");
  if (!id) return id.error();
  if (*id < 0 || *id >= 4294967295.0 || std::floor(*id) != *id)
    return Error{path, "line " + std::to_string(ini->find("view", "id")->line),
                 "[view] id must be a non-negative integer"};
  meta.id = static_cast<std::uint32_t>(*id);
  Expected<std::string> name = ini->string("view", "name");
  if (!name) return name.error();
  if (name->empty())
    return Error{path, "line " + std::to_string(ini->find("view", "name")->line), "[view] name is empty"};
  meta.name = *name;

  Expected<double> focal = ini->number("camera", "focal_length");
  if (!focal) return focal.error();
  const auto line_of = [&](const char* key) { return "line " + std::to_string(ini->find("camera", key)->line); };
  if (*focal < 0) return Error{path, line_of("focal_length"), "[camera] focal_length must not be negative"};
  meta.focal_length = *focal;
  if (meta.focal_length == 0) return meta;  // unregistered: the rest of [camera] is not used

  Expected<double> aspect = ini->number("camera", "pixel_aspect");
  if (!aspect) return aspect.error();
  if (*aspect <= 0) return Error{path, line_of("pixel_aspect"), "[camera] pixel_aspect must be positive"};
  meta.pixel_aspect = *aspect;
  Expected<std::vector<double>> pp = ini->numbers("camera", "principal_point", 2);
  if (!pp) return pp.error();
  meta.principal_x = (*pp)[0];
  meta.principal_y = (*pp)[1];
  Expected<std::vector<double>> rd = ini->numbers("camera", "radial_distortion", 2);
  if (!rd) return rd.error();
  meta.k1 = (*rd)[0];
  meta.k2 = (*rd)[1];
  Expected<std::vector<double>> rot = ini->numbers("camera", "rotation", 9);
  if (!rot) return rot.error();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) meta.rotation(r, c) = (*rot)[static_cast<std::size_t>(3 * r + c)];
  if (std::string why; !io_detail::is_rotation(meta.rotation, &why))
    return Error{path, line_of("rotation"), "[camera] rotation is not a rotation (" + why + ")"};
  Expected<std::vector<double>> tr = ini->numbers("camera", "translation", 3);
  if (!tr) return tr.error();
  meta.translation = Vec3d((*tr)[0], (*tr)[1], (*tr)[2]);
  return meta;
}

Intrinsics calibrate_mve_view(const MveViewMeta& meta, std::uint32_t width, std::uint32_t height) {
  Intrinsics k;
  k.width = width;
  k.height = height;
  const double w = width, h = height, f = meta.focal_length, a = meta.pixel_aspect;
  if (w * a >= h) {
    k.fx = f * w;
    k.fy = f * w * a;
  } else {
    k.fy = f * h;
    k.fx = f * h / a;
  }
  k.cx = meta.principal_x * w;
  k.cy = meta.principal_y * h;
  return k;
}

// ---------------------------------------------------------------- synth_0.out

namespace {

// Reads the next line as exactly `count` numbers (or at least `count` when `at_least`).
Status read_numbers(LineReader& in, const std::string& path, std::size_t count, const char* what,
                    std::vector<std::string_view>& tokens, double* out) {
  std::string_view line;
  if (!in.next(line)) return Error{path, in.location(), std::string("unexpected end of file, expected ") + what};
  split_tokens(line, tokens);
  if (tokens.size() != count)
    return Error{
        path, in.location(),
        "expected " + std::to_string(count) + " numbers (" + what + "), found " + std::to_string(tokens.size())};
  for (std::size_t i = 0; i < count; ++i)
    if (!parse_number(tokens[i], out[i]) || !std::isfinite(out[i]))
      return Error{path, in.location(), io_detail::quoted(tokens[i]) + " is not a finite number (" + what + ")"};
  return {};
}

}  // namespace

Expected<MveBundle> parse_mve_bundle(std::string_view text, const std::string& path) {
  LineReader in(text);
  std::string_view line;
  if (!in.next(line) || io_detail::trim(line) != "drews 1.0")
    return Error{path, "line 1", "not an MVE bundle: the first line must be 'drews 1.0'"};
  std::vector<std::string_view> tokens;
  std::uint32_t num_cameras = 0, num_points = 0;
  if (!in.next(line)) return Error{path, in.location(), "unexpected end of file, expected '<cameras> <points>'"};
  split_tokens(line, tokens);
  if (tokens.size() != 2 || !parse_number(tokens[0], num_cameras) || !parse_number(tokens[1], num_points))
    return Error{path, in.location(), "expected two counts '<cameras> <points>'"};
  // Counts against the file size before any reserve: a camera takes at least 5 lines of
  // "0 0 0", a point at least "0 0 0\n0 0 0\n0\n".
  if (static_cast<std::uint64_t>(num_cameras) * 30 + static_cast<std::uint64_t>(num_points) * 14 > in.remaining_bytes())
    return Error{path, in.location(),
                 "the header declares " + std::to_string(num_cameras) + " cameras and " + std::to_string(num_points) +
                     " points, more than the file can hold"};
  MveBundle bundle;
  bundle.cameras.resize(num_cameras);
  double v[9];
  for (MveBundle::Camera& cam : bundle.cameras) {
    if (Status s = read_numbers(in, path, 3, "f k1 k2", tokens, v); !s) return s.error();
    cam.focal_length = v[0];
    cam.k1 = v[1];
    cam.k2 = v[2];
    for (int r = 0; r < 3; ++r) {
      if (Status s = read_numbers(in, path, 3, "rotation row", tokens, v); !s) return s.error();
      for (int c = 0; c < 3; ++c) cam.rotation(r, c) = v[c];
    }
    if (Status s = read_numbers(in, path, 3, "translation", tokens, v); !s) return s.error();
    cam.translation = Vec3d(v[0], v[1], v[2]);
  }
  bundle.positions.reserve(num_points);
  bundle.colors.reserve(num_points);
  bundle.reference_offsets.reserve(std::size_t{num_points} + 1);
  bundle.reference_offsets.push_back(0);
  for (std::uint32_t p = 0; p < num_points; ++p) {
    if (Status s = read_numbers(in, path, 3, "point position", tokens, v); !s) return s.error();
    bundle.positions.emplace_back(v[0], v[1], v[2]);
    if (Status s = read_numbers(in, path, 3, "point colour", tokens, v); !s) return s.error();
    std::array<std::uint8_t, 3> color{};
    for (int c = 0; c < 3; ++c) {
      if (v[c] < 0 || v[c] > 255) return Error{path, in.location(), "a colour component is outside 0..255"};
      color[static_cast<std::size_t>(c)] = static_cast<std::uint8_t>(v[c]);
    }
    bundle.colors.push_back(color);
    if (!in.next(line)) return Error{path, in.location(), "unexpected end of file, expected the point's view list"};
    split_tokens(line, tokens);
    std::uint32_t n = 0;
    if (tokens.empty() || !parse_number(tokens[0], n))
      return Error{path, in.location(), "expected the view list 'n  view feature quality ...'"};
    if (n > num_cameras)
      return Error{path, in.location(),
                   "the point is seen in " + std::to_string(n) + " views but the bundle has " +
                       std::to_string(num_cameras) + " cameras"};
    if (tokens.size() != 1 + 3 * std::size_t{n})
      return Error{path, in.location(),
                   "the view list of " + std::to_string(n) + " views needs " + std::to_string(1 + 3 * n) +
                       " fields, found " + std::to_string(tokens.size())};
    for (std::uint32_t j = 0; j < n; ++j) {
      MveBundle::Reference ref;
      double quality = 0;
      if (!parse_number(tokens[1 + 3 * j], ref.view) || !parse_number(tokens[2 + 3 * j], ref.feature) ||
          !parse_number(tokens[3 + 3 * j], quality))
        return Error{path, in.location(), "view list entry " + std::to_string(j) + " is not 'view feature quality'"};
      if (ref.view >= num_cameras)
        return Error{
            path, in.location(),
            "view " + std::to_string(ref.view) + " is out of range (" + std::to_string(num_cameras) + " cameras)"};
      bundle.references.push_back(ref);
    }
    bundle.reference_offsets.push_back(static_cast<std::uint32_t>(bundle.references.size()));
  }
  return bundle;
}

// ---------------------------------------------------------------- prebundle.sfm

Expected<MvePrebundle> parse_mve_prebundle(std::span<const std::byte> bytes, const std::string& path) {
  static constexpr char kSignature[] = "MVE_PREBUNDLE\n";
  constexpr std::size_t kSignatureLength = sizeof(kSignature) - 1;
  if (bytes.size() < kSignatureLength || std::memcmp(bytes.data(), kSignature, kSignatureLength) != 0)
    return Error{path, "byte 0", "not an MVE prebundle: the file must start with 'MVE_PREBUNDLE'"};
  std::size_t pos = kSignatureLength;
  const auto byte_at = [](std::size_t p) { return "byte " + std::to_string(p); };
  const auto read_count = [&](std::int32_t& out, const char* what) -> Status {
    if (bytes.size() - pos < 4)
      return Error{path, byte_at(pos), std::string("unexpected end of file, expected ") + what};
    std::memcpy(&out, bytes.data() + pos, 4);
    if (out < 0) return Error{path, byte_at(pos), std::string("negative ") + what};
    pos += 4;
    return {};
  };
  std::int32_t views = 0;
  if (Status s = read_count(views, "the view count"); !s) return s.error();
  // Every view takes at least its two counts.
  if (static_cast<std::uint64_t>(views) * 8 > bytes.size() - pos)
    return Error{path, byte_at(pos - 4),
                 "the file declares " + std::to_string(views) + " views, more than it can hold"};
  MvePrebundle pre;
  pre.offsets.reserve(static_cast<std::size_t>(views) + 1);
  pre.offsets.push_back(0);
  for (std::int32_t v = 0; v < views; ++v) {
    std::int32_t n = 0, m = 0;
    if (Status s = read_count(n, "a feature count"); !s) return s.error();
    if (static_cast<std::uint64_t>(n) * 8 > bytes.size() - pos)
      return Error{
          path, byte_at(pos - 4),
          "view " + std::to_string(v) + " declares " + std::to_string(n) + " features, more than the file holds"};
    const std::size_t start = pre.positions.size();
    pre.positions.resize(start + 2 * static_cast<std::size_t>(n));
    if (n > 0) std::memcpy(pre.positions.data() + start, bytes.data() + pos, 8 * static_cast<std::size_t>(n));
    for (std::size_t i = start; i < pre.positions.size(); ++i)
      if (!std::isfinite(pre.positions[i]))
        return Error{path, byte_at(pos + 4 * (i - start)), "a feature position is not a finite number"};
    pos += 8 * static_cast<std::size_t>(n);
    if (pre.positions.size() / 2 > 0xFFFFFFF0u) return Error{path, byte_at(pos), "too many features"};
    pre.offsets.push_back(static_cast<std::uint32_t>(pre.positions.size() / 2));
    if (Status s = read_count(m, "a colour count"); !s) return s.error();
    if (static_cast<std::uint64_t>(m) * 3 > bytes.size() - pos)
      return Error{
          path, byte_at(pos - 4),
          "view " + std::to_string(v) + " declares " + std::to_string(m) + " colours, more than the file holds"};
    pos += 3 * static_cast<std::size_t>(m);
  }
  return pre;
}

// ---------------------------------------------------------------- folder

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  return s;
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// The view's photo STEM.png, .jpg or .jpeg (any case); empty when there is none.
std::string find_view_photo(const fs::path& dir, const std::string& stem) {
  for (const char* ext : {".png", ".jpg", ".jpeg"}) {
    std::error_code ec;
    for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
      if (lower(e.path().filename().string()) == stem + ext && e.is_regular_file(ec)) return e.path().string();
    }
  }
  return {};
}

Expected<View> load_mve_view(const fs::path& dir, const SceneLoadOptions& options, std::vector<std::string>& warnings) {
  const std::string meta_path = (dir / "meta.ini").string();
  Expected<MappedFile> file = MappedFile::open(meta_path);
  if (!file) return file.error();
  const std::string_view text(reinterpret_cast<const char*>(file->bytes().data()), file->bytes().size());
  Expected<MveViewMeta> meta = parse_mve_meta(text, meta_path);
  if (!meta) return meta.error();
  View view;
  view.id = meta->id;
  view.name = meta->name;
  view.registered = meta->focal_length > 0;
  // MVE's "undistorted" embedding first, else the "original" photo (distorted).
  const std::string undistorted = find_view_photo(dir, "undistorted");
  const std::string original = find_view_photo(dir, "original");
  const bool is_original = undistorted.empty();
  const std::string image = is_original ? original : undistorted;
  std::uint32_t width = 0, height = 0;
  if (!image.empty()) {
    Expected<ImageInfo> info = read_image_info(image);
    if (info && !undistorted.empty() && !original.empty()) {
      // The two must show the same frame; their sizes may differ by a scale (both are
      // calibrated relative to their size), not by the aspect.
      Expected<ImageInfo> other = read_image_info(original);
      if (other && std::abs(double(info->width) * other->height - double(other->width) * info->height) >
                       double(std::max(info->width, other->width)))
        info = Error{image,
                     {},
                     "the photo is " + std::to_string(info->width) + "x" + std::to_string(info->height) +
                         " but original is " + std::to_string(other->width) + "x" + std::to_string(other->height) +
                         ": their aspects disagree"};
    }
    if (info) {
      view.image_path = image;
      width = info->width;
      height = info->height;
    } else if (options.require_images && view.registered) {
      return info.error();
    } else {
      warnings.push_back(info.error().message());
    }
  }
  if (!view.registered) return view;
  if (view.image_path.empty()) {
    if (options.require_images) return Error{dir.string(), {}, "no undistorted.* or original.* photo (PNG or JPEG)"};
    width = options.fallback_width;
    height = options.fallback_height;
    if (width == 0 || height == 0)
      return Error{dir.string(), {}, "no photo to take the image size from (give the image size)"};
  }
  view.camera = calibrate_mve_view(*meta, width, height);
  view.features_camera = view.camera;
  view.features_camera.model = CameraModel::kRadial;
  view.features_camera.distortion = {meta->k1, meta->k2, 0, 0};
  if (is_original && !view.image_path.empty()) view.camera = view.features_camera;  // a distorted photo
  view.camera_R_world = meta->rotation;
  view.camera_t_world = meta->translation;
  // makescene keeps the photo's EXIF in exif.blob (the stored images ignore its orientation).
  const fs::path exif = dir / "exif.blob";
  std::error_code ec;
  if (fs::exists(exif, ec)) {
    Expected<std::uint8_t> orientation = read_mve_exif_orientation(exif.string());
    if (orientation)
      view.exif_orientation = *orientation;
    else
      warnings.push_back(orientation.error().message() + " (orientation taken as stored)");
  }
  return view;
}

// Sparse points from synth_0.out, observed positions from prebundle.sfm.
void load_mve_points(const fs::path& root, Scene& scene) {
  const std::string bundle_path = (root / "synth_0.out").string();
  if (!fs::exists(bundle_path)) {
    scene.warnings.push_back(root.string() + ": no synth_0.out, so no sparse points");
    return;
  }
  Expected<MappedFile> bundle_file = MappedFile::open(bundle_path);
  if (!bundle_file) {
    scene.warnings.push_back(bundle_file.error().message() + " (no sparse points)");
    return;
  }
  Expected<MveBundle> bundle = parse_mve_bundle(
      std::string_view(reinterpret_cast<const char*>(bundle_file->bytes().data()), bundle_file->bytes().size()),
      bundle_path);
  if (!bundle) {
    scene.warnings.push_back(bundle.error().message() + " (no sparse points)");
    return;
  }
  const std::string pre_path = (root / "prebundle.sfm").string();
  MvePrebundle pre;
  bool have_features = false;
  if (fs::exists(pre_path)) {
    Expected<MappedFile> pre_file = MappedFile::open(pre_path);
    Expected<MvePrebundle> parsed =
        pre_file ? parse_mve_prebundle(pre_file->bytes(), pre_path) : Expected<MvePrebundle>(pre_file.error());
    if (parsed) {
      pre = std::move(*parsed);
      have_features = true;
    } else {
      scene.warnings.push_back(parsed.error().message() + " (sparse points without observations)");
    }
  } else {
    scene.warnings.push_back(root.string() + ": no prebundle.sfm, so the sparse points have no observed positions");
  }
  std::unordered_map<std::uint32_t, std::uint32_t> index_of_id;
  for (std::uint32_t i = 0; i < scene.views.size(); ++i) {
    const View& v = scene.views[i];
    if (!v.registered) continue;
    index_of_id.emplace(v.id, i);
    // The bundle keeps 6 digits of the poses meta.ini keeps 10 of: a larger difference means
    // the files come from different runs, and the observations would not fit the cameras.
    if (v.id < bundle->cameras.size() &&
        (bundle->cameras[v.id].rotation - v.camera_R_world).cwiseAbs().maxCoeff() > 1e-4)
      scene.warnings.push_back(bundle_path + ": camera " + std::to_string(v.id) +
                               " has another rotation than its meta.ini (are the files from different runs?)");
  }

  std::vector<SparsePoint> points;
  std::vector<Observation> observations;
  points.reserve(bundle->point_count());
  std::uint64_t dropped = 0;
  for (std::uint32_t p = 0; p < bundle->point_count(); ++p) {
    SparsePoint point;
    point.position = bundle->positions[p];
    point.color = bundle->colors[p];
    point.first_observation = static_cast<std::uint32_t>(observations.size());
    for (std::uint32_t r = bundle->reference_offsets[p]; r < bundle->reference_offsets[p + 1] && have_features; ++r) {
      const MveBundle::Reference ref = bundle->references[r];
      if (ref.view >= pre.view_count() || ref.feature >= pre.feature_count(ref.view)) {
        scene.warnings.push_back(bundle_path + ": point " + std::to_string(p) + " refers to feature " +
                                 std::to_string(ref.feature) + " of view " + std::to_string(ref.view) +
                                 ", which prebundle.sfm does not have (the two files do not belong together; "
                                 "sparse points without observations)");
        have_features = false;
        observations.clear();
        for (SparsePoint& q : points) q.first_observation = q.observation_count = 0;
        point.first_observation = 0;
        break;
      }
      const auto it = index_of_id.find(ref.view);
      if (it == index_of_id.end()) {
        ++dropped;
        continue;
      }
      const Intrinsics& k = scene.views[it->second].features_camera;
      const double scale = std::max(k.width, k.height);
      const std::size_t f = pre.offsets[ref.view] + std::size_t{ref.feature};
      observations.push_back(Observation{it->second, pre.positions[2 * f] * scale + 0.5 * k.width,
                                         pre.positions[2 * f + 1] * scale + 0.5 * k.height});
    }
    point.observation_count = static_cast<std::uint32_t>(observations.size()) - point.first_observation;
    points.push_back(point);
  }
  if (dropped > 0)
    scene.warnings.push_back(bundle_path + ": " + std::to_string(dropped) +
                             " observations in views that did not load were left out");
  scene.points = std::move(points);
  scene.observations = std::move(observations);
}

}  // namespace

std::string find_mesh_in_folder(const std::string& folder, std::string* why) {
  std::vector<fs::directory_entry> plys;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(folder, ec))
    if (e.is_regular_file(ec) && lower(e.path().extension().string()) == ".ply") plys.push_back(e);
  const auto newest = [&](auto&& matches) -> std::string {
    std::string best;
    fs::file_time_type best_time{};
    for (const fs::directory_entry& e : plys) {
      const std::string name = e.path().filename().string();
      if (!matches(name)) continue;
      const fs::file_time_type t = e.last_write_time(ec);
      // Newest first; equal times by name, so the choice does not depend on listing order.
      if (best.empty() || t > best_time || (t == best_time && e.path().string() > best)) {
        best = e.path().string();
        best_time = t;
      }
    }
    return best;
  };
  std::string mesh = newest([](const std::string& n) { return ends_with(lower(n), "-clean.ply"); });
  if (mesh.empty()) mesh = newest([](const std::string& n) { return n.rfind("surface-", 0) == 0; });
  if (mesh.empty()) mesh = newest([](const std::string& n) { return n.rfind("meshed-", 0) == 0; });  // COLMAP
  if (mesh.empty() && plys.size() == 1) mesh = plys[0].path().string();
  if (mesh.empty() && why != nullptr)
    *why = plys.empty() ? folder + ": no mesh (*.ply) in the folder; give one with --mesh"
                        : folder + ": " + std::to_string(plys.size()) +
                              " PLY files but no *-clean.ply, surface-*.ply or meshed-*.ply; choose one with --mesh";
  return mesh;
}

Expected<Scene> load_mve_scene(const std::string& folder, const SceneLoadOptions& options) {
  const fs::path root(folder);
  const fs::path views_dir = root / "views";
  std::error_code ec;
  if (!fs::is_directory(views_dir, ec)) return Error{folder, {}, "not an MVE scene: there is no views/ folder"};
  std::vector<fs::path> dirs;
  for (const fs::directory_entry& e : fs::directory_iterator(views_dir, ec)) {
    const std::string name = e.path().filename().string();
    if (e.is_directory(ec) && name.rfind("view_", 0) == 0 && ends_with(name, ".mve")) dirs.push_back(e.path());
  }
  std::sort(dirs.begin(), dirs.end());
  if (dirs.empty()) return Error{views_dir.string(), {}, "no view_NNNN.mve folders"};

  Scene scene;
  scene.folder = folder;
  scene.format = SceneFormat::kMve;
  std::unordered_map<std::uint32_t, std::string> seen;
  for (const fs::path& dir : dirs) {
    Expected<View> view = load_mve_view(dir, options, scene.warnings);
    if (!view) {
      scene.warnings.push_back(view.error().message() + " (view skipped)");
      continue;
    }
    if (const auto [it, fresh] = seen.emplace(view->id, dir.string()); !fresh) {
      scene.warnings.push_back(dir.string() + ": view id " + std::to_string(view->id) + " is also used by " +
                               it->second + " (view skipped)");
      continue;
    }
    scene.views.push_back(std::move(*view));
  }
  if (scene.registered_view_count() == 0) {
    std::string reason = "no usable view";
    if (!scene.warnings.empty())
      reason += " (first problem: " + scene.warnings.front() + ")";
    else
      reason += ": every view is unregistered (focal_length 0)";
    return Error{folder, {}, reason};
  }
  if (Status s = io_detail::resolve_mesh({folder}, options, scene); !s) return s.error();
  if (options.load_points) load_mve_points(root, scene);
  return scene;
}

}  // namespace tangible
