#include "tangible/io/colmap_model.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <unordered_map>

#include "tangible/core/file_io.h"
#include "tangible/io/exif.h"
#include "tangible/io/image_info.h"
#include "tangible/io/line_reader.h"
#include "tangible/io/scene_checks.h"

namespace tangible {
namespace fs = std::filesystem;
using io_detail::LineReader;
using io_detail::parse_number;
using io_detail::quoted;
using io_detail::split_tokens;

namespace {

struct ModelInfo {
  CameraModel model;
  const char* name;
  std::uint32_t id;
  std::size_t params;
};
constexpr ModelInfo kModels[] = {
    {CameraModel::kSimplePinhole, "SIMPLE_PINHOLE", 0, 3},
    {CameraModel::kPinhole, "PINHOLE", 1, 4},
    {CameraModel::kSimpleRadial, "SIMPLE_RADIAL", 2, 4},
    {CameraModel::kRadial, "RADIAL", 3, 5},
    {CameraModel::kOpenCv, "OPENCV", 4, 8},
};

const ModelInfo& info_of(CameraModel model) {
  for (const ModelInfo& m : kModels)
    if (m.model == model) return m;
  return kModels[1];
}

}  // namespace

std::uint32_t colmap_model_id(CameraModel model) { return info_of(model).id; }
std::size_t colmap_param_count(CameraModel model) { return info_of(model).params; }

bool colmap_model_from_name(std::string_view name, CameraModel& out) {
  for (const ModelInfo& m : kModels)
    if (name == m.name) {
      out = m.model;
      return true;
    }
  return false;
}

bool colmap_model_from_id(std::int32_t id, CameraModel& out) {
  for (const ModelInfo& m : kModels)
    if (static_cast<std::int64_t>(m.id) == id) {
      out = m.model;
      return true;
    }
  return false;
}

Intrinsics colmap_intrinsics(CameraModel model, std::uint64_t width, std::uint64_t height, std::span<const double> p) {
  Intrinsics k;
  k.width = static_cast<std::uint32_t>(std::min<std::uint64_t>(width, 0xFFFFFFFFu));
  k.height = static_cast<std::uint32_t>(std::min<std::uint64_t>(height, 0xFFFFFFFFu));
  k.model = model;
  switch (model) {
    case CameraModel::kSimplePinhole:
    case CameraModel::kSimpleRadial:
    case CameraModel::kRadial:
      k.fx = k.fy = p[0];
      k.cx = p[1];
      k.cy = p[2];
      if (model == CameraModel::kSimpleRadial) k.distortion = {p[3], 0, 0, 0};
      if (model == CameraModel::kRadial) k.distortion = {p[3], p[4], 0, 0};
      break;
    case CameraModel::kPinhole:
    case CameraModel::kOpenCv:
      k.fx = p[0];
      k.fy = p[1];
      k.cx = p[2];
      k.cy = p[3];
      if (model == CameraModel::kOpenCv) k.distortion = {p[4], p[5], p[6], p[7]};
      break;
  }
  return k;
}

Eigen::Matrix3d colmap_rotation(const std::array<double, 4>& q) {
  const Eigen::Quaterniond quat(q[0], q[1], q[2], q[3]);
  return quat.normalized().toRotationMatrix();
}

// ---------------------------------------------------------------- text

namespace {

bool is_comment_or_empty(std::string_view line) {
  line = io_detail::trim(line);
  return line.empty() || line.front() == '#';
}

template <typename T>
Status number_at(const std::vector<std::string_view>& tokens, std::size_t i, const char* field, const std::string& path,
                 const LineReader& in, T& out) {
  if (!parse_number(tokens[i], out))
    return Error{path, in.location(), std::string(field) + ": " + quoted(tokens[i]) + " is not a valid number"};
  if constexpr (std::is_floating_point_v<T>) {
    if (!std::isfinite(out)) return Error{path, in.location(), std::string(field) + ": not a finite number"};
  }
  return {};
}

Status check_camera(const ColmapCamera& cam, const std::string& path, const std::string& location) {
  for (double p : cam.params)
    if (!std::isfinite(p))
      return Error{path, location, "camera " + std::to_string(cam.id) + ": a non-finite parameter"};
  if (cam.width == 0 || cam.height == 0 || cam.width > (1u << 20) || cam.height > (1u << 20))
    return Error{path, location,
                 "camera " + std::to_string(cam.id) + ": image size " + std::to_string(cam.width) + "x" +
                     std::to_string(cam.height) + " is not plausible"};
  const bool two_focals = cam.model == CameraModel::kPinhole || cam.model == CameraModel::kOpenCv;
  if (cam.params[0] <= 0 || (two_focals && cam.params[1] <= 0))
    return Error{path, location, "camera " + std::to_string(cam.id) + ": the focal length must be positive"};
  return {};
}

}  // namespace

Status parse_colmap_cameras_text(std::string_view text, const std::string& path, ColmapModel& model) {
  LineReader in(text);
  std::string_view line;
  std::vector<std::string_view> t;
  while (in.next(line)) {
    if (is_comment_or_empty(line)) continue;
    split_tokens(line, t);
    if (t.size() < 4)
      return Error{path, in.location(),
                   "expected CAMERA_ID MODEL WIDTH HEIGHT PARAMS[], found " + std::to_string(t.size()) + " fields"};
    ColmapCamera cam;
    if (Status s = number_at(t, 0, "CAMERA_ID", path, in, cam.id); !s) return s;
    if (!colmap_model_from_name(t[1], cam.model))
      return Error{path, in.location(),
                   "camera model " + quoted(t[1]) +
                       " is not one tangible reads (SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV)"};
    if (Status s = number_at(t, 2, "WIDTH", path, in, cam.width); !s) return s;
    if (Status s = number_at(t, 3, "HEIGHT", path, in, cam.height); !s) return s;
    const std::size_t n = colmap_param_count(cam.model);
    if (t.size() != 4 + n)
      return Error{
          path, in.location(),
          std::string(t[1]) + " has " + std::to_string(n) + " parameters, found " + std::to_string(t.size() - 4)};
    cam.params.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      if (Status s = number_at(t, 4 + i, "PARAMS", path, in, cam.params[i]); !s) return s;
    if (Status s = check_camera(cam, path, in.location()); !s) return s;
    model.cameras.push_back(std::move(cam));
  }
  return {};
}

Status parse_colmap_images_text(std::string_view text, const std::string& path, ColmapModel& model) {
  LineReader in(text);
  std::string_view line;
  std::vector<std::string_view> t;
  while (in.next(line)) {
    if (is_comment_or_empty(line)) continue;
    split_tokens(line, t);
    if (t.size() < 10)
      return Error{
          path, in.location(),
          "expected IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME, found " + std::to_string(t.size()) + " fields"};
    ColmapImage image;
    if (Status s = number_at(t, 0, "IMAGE_ID", path, in, image.id); !s) return s;
    for (std::size_t i = 0; i < 4; ++i)
      if (Status s = number_at(t, 1 + i, "Q", path, in, image.q[i]); !s) return s;
    for (int i = 0; i < 3; ++i)
      if (Status s = number_at(t, 5 + static_cast<std::size_t>(i), "T", path, in, image.t[i]); !s) return s;
    if (Status s = number_at(t, 8, "CAMERA_ID", path, in, image.camera_id); !s) return s;
    // The name is the rest of the line, so names with spaces survive.
    image.name = std::string(io_detail::trim(line.substr(static_cast<std::size_t>(t[9].data() - line.data()))));
    if (image.q[0] == 0 && image.q[1] == 0 && image.q[2] == 0 && image.q[3] == 0)
      return Error{path, in.location(), "the quaternion is zero"};
    // The next line always holds the keypoints (COLMAP writes it even when empty).
    if (!in.next(line))
      return Error{path, in.location(),
                   "unexpected end of file: image " + std::to_string(image.id) + " has no POINTS2D line"};
    split_tokens(line, t);
    if (t.size() % 3 != 0)
      return Error{path, in.location(),
                   "POINTS2D must be triples X Y POINT3D_ID, found " + std::to_string(t.size()) + " fields"};
    image.first_keypoint = static_cast<std::uint32_t>(model.keypoints.size());
    for (std::size_t i = 0; i < t.size(); i += 3) {
      ColmapKeypoint kp;
      std::int64_t id = 0;
      if (Status s = number_at(t, i, "X", path, in, kp.x); !s) return s;
      if (Status s = number_at(t, i + 1, "Y", path, in, kp.y); !s) return s;
      if (Status s = number_at(t, i + 2, "POINT3D_ID", path, in, id); !s) return s;
      if (id < -1) return Error{path, in.location(), "POINT3D_ID " + std::to_string(id) + " is negative"};
      kp.point3d_id = id == -1 ? kColmapNoPoint : static_cast<std::uint64_t>(id);
      model.keypoints.push_back(kp);
    }
    if (model.keypoints.size() > 0xFFFFFFF0u) return Error{path, in.location(), "too many keypoints"};
    image.keypoint_count = static_cast<std::uint32_t>(model.keypoints.size()) - image.first_keypoint;
    model.images.push_back(std::move(image));
  }
  return {};
}

Status parse_colmap_points_text(std::string_view text, const std::string& path, ColmapModel& model) {
  LineReader in(text);
  std::string_view line;
  std::vector<std::string_view> t;
  while (in.next(line)) {
    if (is_comment_or_empty(line)) continue;
    split_tokens(line, t);
    if (t.size() < 8)
      return Error{path, in.location(),
                   "expected POINT3D_ID X Y Z R G B ERROR TRACK[], found " + std::to_string(t.size()) + " fields"};
    if ((t.size() - 8) % 2 != 0)
      return Error{path, in.location(), "TRACK[] must be pairs IMAGE_ID POINT2D_IDX, found an odd number of fields"};
    ColmapPoint p;
    if (Status s = number_at(t, 0, "POINT3D_ID", path, in, p.id); !s) return s;
    for (int i = 0; i < 3; ++i)
      if (Status s = number_at(t, 1 + static_cast<std::size_t>(i), "XYZ", path, in, p.xyz[i]); !s) return s;
    for (std::size_t i = 0; i < 3; ++i)
      if (Status s = number_at(t, 4 + i, "RGB", path, in, p.rgb[i]); !s) return s;
    if (Status s = number_at(t, 7, "ERROR", path, in, p.error); !s) return s;
    p.first_track = static_cast<std::uint32_t>(model.tracks.size());
    for (std::size_t i = 8; i < t.size(); i += 2) {
      ColmapTrackElement e;
      if (Status s = number_at(t, i, "IMAGE_ID", path, in, e.image_id); !s) return s;
      if (Status s = number_at(t, i + 1, "POINT2D_IDX", path, in, e.point2d_idx); !s) return s;
      model.tracks.push_back(e);
    }
    if (model.tracks.size() > 0xFFFFFFF0u) return Error{path, in.location(), "too many track elements"};
    p.track_count = static_cast<std::uint32_t>(model.tracks.size()) - p.first_track;
    model.points.push_back(p);
  }
  return {};
}

// ---------------------------------------------------------------- binary

namespace {

class ByteReader {
 public:
  ByteReader(std::span<const std::byte> bytes, const std::string& path) : bytes_(bytes), path_(path) {}

  template <typename T>
  Status read(T& out, const char* what) {
    if (bytes_.size() - pos_ < sizeof(T))
      return Error{path_, location(), std::string("unexpected end of file, expected ") + what};
    std::memcpy(&out, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    if constexpr (std::is_floating_point_v<T>) {
      if (!std::isfinite(out)) return Error{path_, location(sizeof(T)), std::string(what) + " is not a finite number"};
    }
    return {};
  }
  // A count of records of at least `record_bytes` each, checked against the bytes left.
  Status read_count(std::uint64_t& out, std::size_t record_bytes, const char* what) {
    if (Status s = read(out, what); !s) return s;
    if (out > (bytes_.size() - pos_) / record_bytes)
      return Error{path_, location(8),
                   std::string("the file declares ") + std::to_string(out) + " " + what + ", more than its " +
                       std::to_string(bytes_.size() - pos_) + " remaining bytes can hold"};
    return {};
  }
  Status read_string(std::string& out, const char* what) {
    const std::byte* begin = bytes_.data() + pos_;
    const void* nul = std::memchr(begin, 0, bytes_.size() - pos_);
    if (nul == nullptr) return Error{path_, location(), std::string("unterminated ") + what};
    const std::size_t n = static_cast<std::size_t>(static_cast<const std::byte*>(nul) - begin);
    out.assign(reinterpret_cast<const char*>(begin), n);
    pos_ += n + 1;
    return {};
  }
  std::string location(std::size_t back = 0) const { return "byte " + std::to_string(pos_ - back); }
  bool at_end() const { return pos_ == bytes_.size(); }

 private:
  std::span<const std::byte> bytes_;
  const std::string& path_;
  std::size_t pos_ = 0;
};

Status trailing(const ByteReader& in, const std::string& path) {
  if (!in.at_end()) return Error{path, in.location(), "unexpected bytes after the last record"};
  return {};
}

}  // namespace

Status parse_colmap_cameras_binary(std::span<const std::byte> bytes, const std::string& path, ColmapModel& model) {
  ByteReader in(bytes, path);
  std::uint64_t n = 0;
  if (Status s = in.read_count(n, 24, "cameras"); !s) return s;
  model.cameras.reserve(model.cameras.size() + n);
  for (std::uint64_t i = 0; i < n; ++i) {
    ColmapCamera cam;
    std::int32_t model_id = 0;
    const std::string at = in.location();
    if (Status s = in.read(cam.id, "camera_id"); !s) return s;
    if (Status s = in.read(model_id, "model_id"); !s) return s;
    if (!colmap_model_from_id(model_id, cam.model))
      return Error{path, at,
                   "camera model id " + std::to_string(model_id) +
                       " is not one tangible reads (0..4: SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV)"};
    if (Status s = in.read(cam.width, "width"); !s) return s;
    if (Status s = in.read(cam.height, "height"); !s) return s;
    cam.params.resize(colmap_param_count(cam.model));
    for (double& p : cam.params)
      if (Status s = in.read(p, "a camera parameter"); !s) return s;
    if (Status s = check_camera(cam, path, at); !s) return s;
    model.cameras.push_back(std::move(cam));
  }
  return trailing(in, path);
}

Status parse_colmap_images_binary(std::span<const std::byte> bytes, const std::string& path, ColmapModel& model) {
  ByteReader in(bytes, path);
  std::uint64_t n = 0;
  // image_id, 7 doubles, camera_id, at least a NUL name, the keypoint count.
  if (Status s = in.read_count(n, 4 + 56 + 4 + 1 + 8, "images"); !s) return s;
  model.images.reserve(model.images.size() + n);
  for (std::uint64_t i = 0; i < n; ++i) {
    ColmapImage image;
    if (Status s = in.read(image.id, "image_id"); !s) return s;
    for (double& q : image.q)
      if (Status s = in.read(q, "a quaternion component"); !s) return s;
    for (int k = 0; k < 3; ++k)
      if (Status s = in.read(image.t[k], "a translation component"); !s) return s;
    if (image.q[0] == 0 && image.q[1] == 0 && image.q[2] == 0 && image.q[3] == 0)
      return Error{path, in.location(), "image " + std::to_string(image.id) + ": the quaternion is zero"};
    if (Status s = in.read(image.camera_id, "camera_id"); !s) return s;
    if (Status s = in.read_string(image.name, "image name"); !s) return s;
    std::uint64_t m = 0;
    if (Status s = in.read_count(m, 24, "keypoints"); !s) return s;
    if (model.keypoints.size() + m > 0xFFFFFFF0u) return Error{path, in.location(), "too many keypoints"};
    image.first_keypoint = static_cast<std::uint32_t>(model.keypoints.size());
    image.keypoint_count = static_cast<std::uint32_t>(m);
    model.keypoints.reserve(model.keypoints.size() + m);
    for (std::uint64_t k = 0; k < m; ++k) {
      ColmapKeypoint kp;
      if (Status s = in.read(kp.x, "keypoint x"); !s) return s;
      if (Status s = in.read(kp.y, "keypoint y"); !s) return s;
      if (Status s = in.read(kp.point3d_id, "keypoint point3D_id"); !s) return s;
      model.keypoints.push_back(kp);
    }
    model.images.push_back(std::move(image));
  }
  return trailing(in, path);
}

Status parse_colmap_points_binary(std::span<const std::byte> bytes, const std::string& path, ColmapModel& model) {
  ByteReader in(bytes, path);
  std::uint64_t n = 0;
  if (Status s = in.read_count(n, 8 + 24 + 3 + 8 + 8, "points"); !s) return s;
  model.points.reserve(model.points.size() + n);
  for (std::uint64_t i = 0; i < n; ++i) {
    ColmapPoint p;
    if (Status s = in.read(p.id, "point3D_id"); !s) return s;
    for (int k = 0; k < 3; ++k)
      if (Status s = in.read(p.xyz[k], "a coordinate"); !s) return s;
    for (std::uint8_t& c : p.rgb)
      if (Status s = in.read(c, "a colour"); !s) return s;
    if (Status s = in.read(p.error, "error"); !s) return s;
    std::uint64_t m = 0;
    if (Status s = in.read_count(m, 8, "track elements"); !s) return s;
    if (model.tracks.size() + m > 0xFFFFFFF0u) return Error{path, in.location(), "too many track elements"};
    p.first_track = static_cast<std::uint32_t>(model.tracks.size());
    p.track_count = static_cast<std::uint32_t>(m);
    model.tracks.reserve(model.tracks.size() + m);
    for (std::uint64_t k = 0; k < m; ++k) {
      ColmapTrackElement e;
      if (Status s = in.read(e.image_id, "track image_id"); !s) return s;
      if (Status s = in.read(e.point2d_idx, "track point2D_idx"); !s) return s;
      model.tracks.push_back(e);
    }
    model.points.push_back(p);
  }
  return trailing(in, path);
}

namespace {

template <typename T>
void put(std::string& out, const T& value) {
  out.append(reinterpret_cast<const char*>(&value), sizeof(T));
}

}  // namespace

std::string encode_colmap_cameras_binary(const ColmapModel& model) {
  std::string out;
  put(out, static_cast<std::uint64_t>(model.cameras.size()));
  for (const ColmapCamera& cam : model.cameras) {
    put(out, cam.id);
    put(out, static_cast<std::int32_t>(colmap_model_id(cam.model)));
    put(out, cam.width);
    put(out, cam.height);
    for (double p : cam.params) put(out, p);
  }
  return out;
}

std::string encode_colmap_images_binary(const ColmapModel& model) {
  std::string out;
  put(out, static_cast<std::uint64_t>(model.images.size()));
  for (const ColmapImage& image : model.images) {
    put(out, image.id);
    for (double q : image.q) put(out, q);
    for (int k = 0; k < 3; ++k) put(out, image.t[k]);
    put(out, image.camera_id);
    out.append(image.name);
    out.push_back('\0');
    put(out, static_cast<std::uint64_t>(image.keypoint_count));
    for (std::uint32_t k = 0; k < image.keypoint_count; ++k) {
      const ColmapKeypoint& kp = model.keypoints[image.first_keypoint + k];
      put(out, kp.x);
      put(out, kp.y);
      put(out, kp.point3d_id);
    }
  }
  return out;
}

std::string encode_colmap_points_binary(const ColmapModel& model) {
  std::string out;
  put(out, static_cast<std::uint64_t>(model.points.size()));
  for (const ColmapPoint& p : model.points) {
    put(out, p.id);
    for (int k = 0; k < 3; ++k) put(out, p.xyz[k]);
    for (std::uint8_t c : p.rgb) put(out, c);
    put(out, p.error);
    put(out, static_cast<std::uint64_t>(p.track_count));
    for (std::uint32_t k = 0; k < p.track_count; ++k) {
      put(out, model.tracks[p.first_track + k].image_id);
      put(out, model.tracks[p.first_track + k].point2d_idx);
    }
  }
  return out;
}

Status write_colmap_binary(const std::string& folder, const ColmapModel& model) {
  const std::pair<const char*, std::string> files[] = {
      {"cameras.bin", encode_colmap_cameras_binary(model)},
      {"images.bin", encode_colmap_images_binary(model)},
      {"points3D.bin", encode_colmap_points_binary(model)},
  };
  for (const auto& [name, bytes] : files) {
    Status s = write_file_atomic((fs::path(folder) / name).string(),
                                 [&bytes = bytes](FileWriter& w) {  // clang 14 cannot capture a structured binding
                                   w.write(bytes);
                                   return Status{};
                                 });
    if (!s) return s;
  }
  return {};
}

// ---------------------------------------------------------------- folder

bool is_colmap_model_folder(const std::string& folder) {
  std::error_code ec;
  return fs::is_regular_file(fs::path(folder) / "cameras.bin", ec) ||
         fs::is_regular_file(fs::path(folder) / "cameras.txt", ec);
}

Expected<ColmapModel> read_colmap_model(const std::string& folder, bool* binary_out, bool* has_points) {
  std::error_code ec;
  const bool binary = fs::is_regular_file(fs::path(folder) / "cameras.bin", ec);
  if (!binary && !fs::is_regular_file(fs::path(folder) / "cameras.txt", ec))
    return Error{folder, {}, "not a COLMAP model: there is no cameras.txt or cameras.bin"};
  if (binary_out) *binary_out = binary;
  ColmapModel model;
  using TextParser = Status (*)(std::string_view, const std::string&, ColmapModel&);
  using BinaryParser = Status (*)(std::span<const std::byte>, const std::string&, ColmapModel&);
  struct Part {
    const char* stem;
    TextParser text;
    BinaryParser bin;
    bool required;
  };
  const Part parts[] = {{"cameras", parse_colmap_cameras_text, parse_colmap_cameras_binary, true},
                        {"images", parse_colmap_images_text, parse_colmap_images_binary, true},
                        {"points3D", parse_colmap_points_text, parse_colmap_points_binary, false}};
  for (const Part& part : parts) {
    const std::string path = (fs::path(folder) / (std::string(part.stem) + (binary ? ".bin" : ".txt"))).string();
    if (!fs::exists(path, ec)) {
      if (part.required) return Error{path, {}, "missing: a COLMAP model needs cameras, images and points3D"};
      if (has_points) *has_points = false;
      continue;
    }
    Expected<MappedFile> file = MappedFile::open(path);
    if (!file) return file.error();
    const Status s =
        binary ? part.bin(file->bytes(), path, model)
               : part.text(std::string_view(reinterpret_cast<const char*>(file->bytes().data()), file->bytes().size()),
                           path, model);
    if (!s) return s.error();
    if (!part.required && has_points) *has_points = true;
  }
  return model;
}

namespace {

// Where a COLMAP model's photos and mesh are looked for: the model folder and the two above
// it (a workspace keeps images/ beside sparse/, and the model is sparse/ or sparse/0/).
std::vector<fs::path> workspace_folders(const std::string& folder) {
  std::error_code ec;
  const fs::path base = fs::absolute(folder, ec).lexically_normal();
  std::vector<fs::path> out = {base};
  if (base.has_parent_path() && base.parent_path() != base) out.push_back(base.parent_path());
  if (out.back().has_parent_path() && out.back().parent_path() != out.back()) out.push_back(out.back().parent_path());
  return out;
}

std::string size_text(std::uint32_t width, std::uint32_t height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

// A photo resized from its camera's image as a whole (a COLMAP model made from full-size
// photos, shown with smaller copies): both sides scale by one factor, to the pixel.
bool is_scaled_copy(std::uint32_t width, std::uint32_t height, const Intrinsics& camera) {
  if (width == 0 || height == 0 || camera.width == 0 || camera.height == 0) return false;
  const double s = static_cast<double>(width) / camera.width;
  return std::abs(s * camera.height - height) <= 1.0;
}

// The calibration of the same camera for an image of width x height: continuous pixel
// coordinates scale with the image, lens distortion (on normalised coordinates) does not.
Intrinsics scaled_to(const Intrinsics& camera, std::uint32_t width, std::uint32_t height) {
  const double sx = static_cast<double>(width) / camera.width, sy = static_cast<double>(height) / camera.height;
  Intrinsics out = camera;
  out.width = width;
  out.height = height;
  out.fx *= sx;
  out.cx *= sx;
  out.fy *= sy;
  out.cy *= sy;
  return out;
}

struct ImageDir {
  std::string dir;                    // empty: none found
  std::vector<std::string> searched;  // every candidate looked at
};

ImageDir find_image_dir(const std::string& folder, const SceneLoadOptions& options) {
  if (!options.image_dir.empty()) return {options.image_dir, {}};
  ImageDir out;
  std::error_code ec;
  for (const fs::path& base : workspace_folders(folder)) {
    const fs::path candidate = base / "images";
    out.searched.push_back(candidate.string());
    if (fs::is_directory(candidate, ec)) {
      out.dir = candidate.string();
      return out;
    }
  }
  return out;
}

}  // namespace

Expected<Scene> colmap_to_scene(const ColmapModel& model, const std::string& folder, const SceneLoadOptions& options) {
  Scene scene;
  scene.folder = folder;
  scene.format = SceneFormat::kColmap;
  std::unordered_map<std::uint32_t, const ColmapCamera*> cameras;
  for (const ColmapCamera& cam : model.cameras)
    if (!cameras.emplace(cam.id, &cam).second)
      scene.warnings.push_back(folder + ": camera " + std::to_string(cam.id) + " is defined twice (the first is used)");

  const ImageDir found = find_image_dir(folder, options);
  const std::string& image_dir = found.dir;
  const std::string no_photo_folder =
      "no photo folder: looked for " + io_detail::join_places(found.searched) + "; give it with --images DIR";
  if (image_dir.empty() && (options.require_images || options.note_missing_photos))
    scene.warnings.push_back(folder + ": " + no_photo_folder);
  std::vector<const ColmapImage*> images;
  for (const ColmapImage& image : model.images) images.push_back(&image);
  std::stable_sort(images.begin(), images.end(),
                   [](const ColmapImage* a, const ColmapImage* b) { return a->id < b->id; });

  struct {
    std::uint32_t count = 0;
    std::string example;
  } scaled;  // photos smaller or larger than their camera, scaled to it
  std::unordered_map<std::uint32_t, std::uint32_t> view_of_image;  // image id -> view index
  std::unordered_map<std::uint32_t, const ColmapImage*> image_of_id;
  for (const ColmapImage* image : images) {
    const std::string where = folder + ": image " + std::to_string(image->id) + " (" + image->name + ")";
    if (!image_of_id.emplace(image->id, image).second) {
      scene.warnings.push_back(where + ": the image id is used twice (view skipped)");
      continue;
    }
    const auto cam = cameras.find(image->camera_id);
    if (cam == cameras.end()) {
      scene.warnings.push_back(where + ": camera " + std::to_string(image->camera_id) +
                               " is not in cameras (view skipped)");
      continue;
    }
    View view;
    view.id = image->id;
    view.name = image->name;
    view.registered = true;
    view.camera = colmap_intrinsics(cam->second->model, cam->second->width, cam->second->height, cam->second->params);
    view.features_camera = view.camera;
    view.camera_R_world = colmap_rotation(image->q);
    view.camera_t_world = image->t;
    if (!image_dir.empty()) {
      const std::string photo = (fs::path(image_dir) / image->name).string();
      std::error_code ec;
      if (fs::is_regular_file(photo, ec)) {
        Expected<ImageInfo> info = read_image_info(photo);
        std::string problem;
        if (!info) {
          problem = info.error().message();
        } else if (info->width != view.camera.width || info->height != view.camera.height) {
          if (is_scaled_copy(info->width, info->height, view.camera)) {
            view.camera = scaled_to(view.camera, info->width, info->height);
            if (scaled.count++ == 0) scaled.example = photo + " is " + size_text(info->width, info->height);
          } else {
            problem = photo + ": the photo is " + size_text(info->width, info->height) + " but its camera is " +
                      size_text(view.camera.width, view.camera.height) + ", another shape";
          }
        }
        if (problem.empty()) {
          view.image_path = photo;
          view.exif_orientation = read_photo_exif_orientation(photo);
        } else if (options.require_images) {
          scene.warnings.push_back(problem + " (view skipped)");
          continue;
        } else {
          scene.warnings.push_back(problem + " (the view has no photo)");
        }
      } else if (options.require_images) {
        scene.warnings.push_back(photo + ": the photo is missing (view skipped)");
        continue;
      }
    } else if (options.require_images) {
      scene.warnings.push_back(where + ": no photo (" + no_photo_folder + ") (view skipped)");
      continue;
    }
    view_of_image.emplace(image->id, static_cast<std::uint32_t>(scene.views.size()));
    scene.views.push_back(std::move(view));
  }
  if (scaled.count > 0)
    scene.warnings.push_back(folder + ": " + std::to_string(scaled.count) + " photo" + (scaled.count == 1 ? "" : "s") +
                             " of another size than the camera, the same shape (" + scaled.example +
                             "): the camera is scaled to the photo, lens distortion kept");
  if (scene.views.empty()) {
    std::string reason = "no usable view";
    if (!scene.warnings.empty()) reason += " (first problem: " + scene.warnings.back() + ")";
    return Error{folder, {}, reason};
  }
  // The mesh: in the model folder, else in the workspace whose images/ was found (its root,
  // then COLMAP's dense/0/), never in a folder above that may hold another frame's mesh.
  std::vector<std::string> mesh_search = {folder};
  if (!image_dir.empty() && options.image_dir.empty()) {
    const fs::path root = fs::path(image_dir).parent_path();
    if (root != workspace_folders(folder).front()) mesh_search.push_back(root.string());
    mesh_search.push_back((root / "dense" / "0").string());
  }
  if (Status s = io_detail::resolve_mesh(mesh_search, options, scene); !s) return s.error();
  if (!options.load_points) return scene;

  scene.points.reserve(model.points.size());
  std::uint64_t bad_refs = 0, dropped = 0;
  for (const ColmapPoint& p : model.points) {
    SparsePoint point;
    point.position = p.xyz;
    point.color = p.rgb;
    point.reported_error_px = p.error;
    point.first_observation = static_cast<std::uint32_t>(scene.observations.size());
    for (std::uint32_t k = 0; k < p.track_count; ++k) {
      const ColmapTrackElement& e = model.tracks[p.first_track + k];
      const auto image = image_of_id.find(e.image_id);
      if (image == image_of_id.end() || e.point2d_idx >= image->second->keypoint_count) {
        if (bad_refs++ == 0)
          scene.warnings.push_back(folder + ": point " + std::to_string(p.id) + " refers to keypoint " +
                                   std::to_string(e.point2d_idx) + " of image " + std::to_string(e.image_id) +
                                   ", which the images file does not have (such observations are left out)");
        continue;
      }
      const auto view = view_of_image.find(e.image_id);
      if (view == view_of_image.end()) {
        ++dropped;
        continue;
      }
      const ColmapKeypoint& kp = model.keypoints[image->second->first_keypoint + e.point2d_idx];
      scene.observations.push_back(Observation{view->second, kp.x, kp.y});
    }
    point.observation_count = static_cast<std::uint32_t>(scene.observations.size()) - point.first_observation;
    scene.points.push_back(point);
  }
  if (bad_refs > 1)
    scene.warnings.push_back(folder + ": " + std::to_string(bad_refs) + " observations with invalid references in all");
  if (dropped > 0)
    scene.warnings.push_back(folder + ": " + std::to_string(dropped) +
                             " observations in views that did not load were left out");
  return scene;
}

Expected<Scene> load_colmap_scene(const std::string& folder, const SceneLoadOptions& options) {
  bool has_points = false;
  Expected<ColmapModel> model = read_colmap_model(folder, nullptr, &has_points);
  if (!model) return model.error();
  Expected<Scene> scene = colmap_to_scene(*model, folder, options);
  if (scene && !has_points && options.load_points)
    scene->warnings.push_back(folder + ": no points3D file, so no sparse points");
  return scene;
}

}  // namespace tangible
