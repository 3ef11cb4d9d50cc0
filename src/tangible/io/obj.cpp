// OBJ reader (Wavefront OBJ as Blender, MeshLab and photogrammetry tools write it): "v x y z"
// and "f" lines; every other line (vt, vn, g, o, s, usemtl, mtllib, l, p, #) is ignored.
// Face corners may be v, v/vt, v/vt/vn or v//vn, with 1-based or negative (relative) indices.
#include "tangible/io/mesh_file.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string_view>
#include <vector>

#include "tangible/io/text_scan.h"

namespace tangible {
namespace {

using io_detail::is_blank;
using io_detail::parse_number;
using io_detail::quoted;

// Ids are uint32 and kInvalidId is reserved: at most this many vertices or triangles.
constexpr std::uint64_t kMaxRecords = kInvalidId;

class ObjParser {
 public:
  ObjParser(std::span<const std::byte> bytes, const std::string& path)
      : p_(reinterpret_cast<const char*>(bytes.data())), end_(p_ + bytes.size()), path_(path) {}

  Expected<TriangleMesh> run() {
    while (p_ != end_) {
      ++line_;
      const void* found = std::memchr(p_, '\n', static_cast<std::size_t>(end_ - p_));
      const char* line_end = found != nullptr ? static_cast<const char*>(found) : end_;
      if (Status s = parse_line(line_end); !s) return s.error();
      p_ = found != nullptr ? line_end + 1 : end_;
    }
    if (mesh_.positions.empty())
      return at_line(std::max<std::size_t>(line_, 1), "empty mesh: the file has no 'v' lines");
    if (mesh_.faces.empty())
      return at_line(line_, "empty mesh: the file has no 'f' lines (a point cloud, not a surface)");
    return std::move(mesh_);
  }

 private:
  Error at_line(std::size_t line, std::string reason) const {
    return Error{path_, "line " + std::to_string(line), std::move(reason)};
  }

  // The next word before `line_end`; empty at the line's end.
  std::string_view word(const char* line_end) {
    while (p_ != line_end && is_blank(*p_)) ++p_;
    const char* start = p_;
    while (p_ != line_end && !is_blank(*p_)) ++p_;
    return {start, static_cast<std::size_t>(p_ - start)};
  }

  Status parse_line(const char* line_end) {
    const std::string_view key = word(line_end);
    if (key == "v") return parse_vertex(line_end);
    if (key == "f") return parse_face(line_end);
    return {};
  }

  Status parse_vertex(const char* line_end) {
    float xyz[3];
    for (float& value : xyz) {
      const std::string_view w = word(line_end);
      if (w.empty()) return at_line(line_, "a 'v' line needs three coordinates");
      if (!parse_number(w, value)) return at_line(line_, quoted(w) + " is not a number");
    }
    if (!std::isfinite(xyz[0]) || !std::isfinite(xyz[1]) || !std::isfinite(xyz[2]))
      return at_line(line_, "vertex " + std::to_string(vertex_count()) + " has a non-finite coordinate");
    if (vertex_count() >= kMaxRecords) return at_line(line_, "more vertices than 32-bit ids can number");
    mesh_.positions.insert(mesh_.positions.end(), xyz, xyz + 3);  // a 4th value (w) or colours are ignored
    return {};
  }

  Status parse_face(const char* line_end) {
    const std::uint64_t face = face_lines_++;
    const std::uint64_t vertices = vertex_count();
    corners_.clear();
    for (std::string_view w = word(line_end); !w.empty() && w.front() != '#'; w = word(line_end)) {
      const std::string_view number = w.substr(0, w.find('/'));
      std::int64_t index = 0;
      if (!parse_number(number, index))
        return at_line(line_, "face " + std::to_string(face) + ": " + quoted(w) + " is not a vertex reference");
      if (index == 0)
        return at_line(line_, "face " + std::to_string(face) + " references vertex 0; OBJ indices start at 1");
      // Positive indices count from 1; negative ones back from the last vertex defined so far.
      const std::int64_t resolved = index > 0 ? index - 1 : static_cast<std::int64_t>(vertices) + index;
      if (resolved < 0 || resolved >= static_cast<std::int64_t>(vertices))
        return at_line(line_, "face " + std::to_string(face) + " references vertex " + std::to_string(index) +
                                  " but only " + std::to_string(vertices) + " vertices are defined above it");
      corners_.push_back(static_cast<std::uint32_t>(resolved));
    }
    if (corners_.size() < 3)
      return at_line(line_, "face " + std::to_string(face) + " has " + std::to_string(corners_.size()) +
                                " vertices; a face needs at least 3");
    if (mesh_.faces.size() / 3 + (corners_.size() - 2) > kMaxRecords)
      return at_line(line_, "more triangles than 32-bit ids can number");
    // Fan triangulation from the first corner keeps the polygon's winding.
    for (std::size_t k = 2; k < corners_.size(); ++k) {
      const std::uint32_t t[3] = {corners_[0], corners_[k - 1], corners_[k]};
      mesh_.faces.insert(mesh_.faces.end(), t, t + 3);
    }
    return {};
  }

  std::uint64_t vertex_count() const { return mesh_.positions.size() / 3; }

  const char* p_;
  const char* end_;
  const std::string& path_;
  std::size_t line_ = 0;
  std::uint64_t face_lines_ = 0;
  std::vector<std::uint32_t> corners_;
  TriangleMesh mesh_;
};

}  // namespace

Expected<TriangleMesh> parse_obj(std::span<const std::byte> bytes, const std::string& path) {
  return ObjParser(bytes, path).run();
}

}  // namespace tangible
