// PLY reader and writer. Format: Greg Turk's PLY 1.0 (ascii, binary little and big endian), as
// libmve, MeshLab and most scanners write it. One pass over the mapped bytes: the header, then
// each element in file order; "vertex" and "face" are kept, every other element is skipped.
// Fast paths for the common binary layout (float x y z at fixed offsets, "list uchar int"
// triangles); a general path (one switch per value, no virtual calls) for everything else.
#include "tangible/io/mesh_file.h"

#include <sys/mman.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <string_view>
#include <vector>

#include "tangible/core/file_io.h"
#include "tangible/core/huge_pages.h"
#include "tangible/io/text_scan.h"

namespace tangible {
namespace {

using io_detail::is_blank;
using io_detail::parse_number;
using io_detail::quoted;

// Ids are uint32 and kInvalidId is reserved: at most this many vertices, faces or triangles.
constexpr std::uint64_t kMaxRecords = kInvalidId;
// A polygon with more vertices than this is taken for a corrupt count, not a real face.
constexpr std::uint64_t kMaxPolygonVertices = std::uint64_t{1} << 20;

enum class ScalarType : std::uint8_t { kInt8, kUInt8, kInt16, kUInt16, kInt32, kUInt32, kFloat32, kFloat64 };

std::size_t type_size(ScalarType t) {
  switch (t) {
    case ScalarType::kInt8:
    case ScalarType::kUInt8: return 1;
    case ScalarType::kInt16:
    case ScalarType::kUInt16: return 2;
    case ScalarType::kInt32:
    case ScalarType::kUInt32:
    case ScalarType::kFloat32: return 4;
    case ScalarType::kFloat64: return 8;
  }
  return 1;
}

bool is_float_type(ScalarType t) { return t == ScalarType::kFloat32 || t == ScalarType::kFloat64; }

const char* type_name(ScalarType t) {
  switch (t) {
    case ScalarType::kInt8: return "char";
    case ScalarType::kUInt8: return "uchar";
    case ScalarType::kInt16: return "short";
    case ScalarType::kUInt16: return "ushort";
    case ScalarType::kInt32: return "int";
    case ScalarType::kUInt32: return "uint";
    case ScalarType::kFloat32: return "float";
    case ScalarType::kFloat64: return "double";
  }
  return "?";
}

// PLY 1.0 names and the sized aliases most writers also use.
std::optional<ScalarType> parse_type(std::string_view name) {
  struct Entry {
    std::string_view name;
    ScalarType type;
  };
  static constexpr Entry kTypes[] = {
      {"char", ScalarType::kInt8},      {"int8", ScalarType::kInt8},       {"uchar", ScalarType::kUInt8},
      {"uint8", ScalarType::kUInt8},    {"short", ScalarType::kInt16},     {"int16", ScalarType::kInt16},
      {"ushort", ScalarType::kUInt16},  {"uint16", ScalarType::kUInt16},   {"int", ScalarType::kInt32},
      {"int32", ScalarType::kInt32},    {"uint", ScalarType::kUInt32},     {"uint32", ScalarType::kUInt32},
      {"float", ScalarType::kFloat32},  {"float32", ScalarType::kFloat32}, {"double", ScalarType::kFloat64},
      {"float64", ScalarType::kFloat64}};
  for (const Entry& e : kTypes)
    if (e.name == name) return e.type;
  return std::nullopt;
}

// Range of the integer types, for ascii values.
void integer_range(ScalarType t, std::int64_t& lo, std::int64_t& hi) {
  switch (t) {
    case ScalarType::kInt8:
      lo = -128;
      hi = 127;
      return;
    case ScalarType::kUInt8:
      lo = 0;
      hi = 255;
      return;
    case ScalarType::kInt16:
      lo = -32768;
      hi = 32767;
      return;
    case ScalarType::kUInt16:
      lo = 0;
      hi = 65535;
      return;
    case ScalarType::kInt32:
      lo = std::numeric_limits<std::int32_t>::min();
      hi = std::numeric_limits<std::int32_t>::max();
      return;
    default:
      lo = 0;
      hi = std::numeric_limits<std::uint32_t>::max();
      return;
  }
}

template <typename U>
U byteswap_unsigned(U u) {
  if constexpr (sizeof(U) == 2) return static_cast<U>(__builtin_bswap16(u));
  if constexpr (sizeof(U) == 4) return __builtin_bswap32(u);
  if constexpr (sizeof(U) == 8) return __builtin_bswap64(u);
  return u;
}

template <typename T>
T load(const std::byte* p, bool swap) {
  T value;
  if constexpr (sizeof(T) == 1) {
    std::memcpy(&value, p, 1);
  } else {
    using U = std::conditional_t<sizeof(T) == 2, std::uint16_t,
                                 std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>>;
    U u;
    std::memcpy(&u, p, sizeof(U));
    if (swap) u = byteswap_unsigned(u);
    std::memcpy(&value, &u, sizeof(T));
  }
  return value;
}

// Any PLY scalar as a double: exact for every integer type, so indices and counts survive.
double read_scalar(const std::byte* p, ScalarType t, bool swap) {
  switch (t) {
    case ScalarType::kInt8: return load<std::int8_t>(p, swap);
    case ScalarType::kUInt8: return load<std::uint8_t>(p, swap);
    case ScalarType::kInt16: return load<std::int16_t>(p, swap);
    case ScalarType::kUInt16: return load<std::uint16_t>(p, swap);
    case ScalarType::kInt32: return load<std::int32_t>(p, swap);
    case ScalarType::kUInt32: return load<std::uint32_t>(p, swap);
    case ScalarType::kFloat32: return load<float>(p, swap);
    case ScalarType::kFloat64: return load<double>(p, swap);
  }
  return 0.0;
}

enum class Role : std::uint8_t { kNone, kX, kY, kZ, kIndices };

struct Property {
  std::string name;
  ScalarType type = ScalarType::kFloat32;      // the value, or a list's items
  ScalarType count_type = ScalarType::kUInt8;  // lists only
  bool is_list = false;
  Role role = Role::kNone;
};

enum class ElementKind : std::uint8_t { kOther, kVertex, kFace };

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::size_t line = 0;  // the header line that declares it
  ElementKind kind = ElementKind::kOther;
  std::vector<Property> properties;
  bool fixed_size = true;
  std::size_t record_size = 0;      // bytes per binary record, when fixed_size
  std::size_t min_binary_size = 0;  // the fewest bytes a valid binary record takes
  std::size_t min_ascii_size = 0;   // the fewest bytes a valid ascii record takes: 2 per value
};

enum class Format : std::uint8_t { kAscii, kBinaryLittleEndian, kBinaryBigEndian };

std::string record_name(const Element& e, std::uint64_t r) { return e.name + " " + std::to_string(r); }

std::string plural(const Element& e) {
  if (e.kind == ElementKind::kVertex) return "vertices";
  if (e.kind == ElementKind::kFace) return "faces";
  return "'" + e.name + "' records";
}

std::size_t xyz_slot(Role role) { return static_cast<std::size_t>(role) - static_cast<std::size_t>(Role::kX); }

// double to float without the undefined behaviour of an out-of-range cast: too large is Inf.
float to_float(double v) {
  constexpr double kMax = std::numeric_limits<float>::max();
  if (v > kMax) return std::numeric_limits<float>::infinity();
  if (v < -kMax) return -std::numeric_limits<float>::infinity();
  return static_cast<float>(v);
}

bool all_finite(const float xyz[3]) { return std::isfinite(xyz[0]) && std::isfinite(xyz[1]) && std::isfinite(xyz[2]); }

class PlyParser {
 public:
  PlyParser(std::span<const std::byte> bytes, const std::string& path)
      : bytes_(bytes), text_(reinterpret_cast<const char*>(bytes.data())), path_(path) {}

  Expected<TriangleMesh> run() {
    if (Status s = parse_header(); !s) return s.error();
    if (Status s = finish_header(); !s) return s.error();
    swap_ = (format_ == Format::kBinaryBigEndian) != (std::endian::native == std::endian::big);
    Status body = format_ == Format::kAscii ? read_ascii() : read_binary();
    if (!body) return body.error();
    mesh_.faces.resize(3 * triangles_);
    return std::move(mesh_);
  }

 private:
  Error at_line(std::size_t line, std::string reason) const {
    return Error{path_, "line " + std::to_string(line), std::move(reason)};
  }
  Error at_byte(std::size_t offset, std::string reason) const {
    return Error{path_, "byte " + std::to_string(offset), std::move(reason)};
  }

  // ---- header ----

  Status parse_header() {
    const std::size_t size = bytes_.size();
    const bool magic =
        (size >= 4 && std::memcmp(text_, "ply\n", 4) == 0) || (size >= 5 && std::memcmp(text_, "ply\r\n", 5) == 0);
    if (!magic) return at_line(1, "not a PLY file: it does not begin with the line \"ply\"");
    std::size_t pos = text_[3] == '\n' ? 4 : 5;
    std::size_t line = 1;
    bool have_format = false;
    std::vector<std::string_view> tokens;
    while (true) {
      ++line;
      const void* found = pos < size ? std::memchr(text_ + pos, '\n', size - pos) : nullptr;
      if (found == nullptr) {
        std::string_view rest(text_ + pos, size - pos);
        while (!rest.empty() && is_blank(rest.back())) rest.remove_suffix(1);
        if (rest == "end_header") return at_line(line, "premature end of file right after end_header");
        return at_line(line, "the header has no end_header line (the file is truncated or not a PLY file)");
      }
      const std::size_t next = static_cast<std::size_t>(static_cast<const char*>(found) - text_) + 1;
      tokens.clear();
      for (std::size_t i = pos; i + 1 < next;) {
        while (i + 1 < next && is_blank(text_[i])) ++i;
        const std::size_t start = i;
        while (i + 1 < next && !is_blank(text_[i])) ++i;
        if (i > start) tokens.emplace_back(text_ + start, i - start);
      }
      pos = next;
      if (tokens.empty()) continue;
      const std::string_view key = tokens[0];
      if (key == "comment" || key == "obj_info") continue;
      if (key == "format") {
        if (have_format) return at_line(line, "a second format line");
        if (tokens.size() != 3)
          return at_line(line, "a format line needs a format and a version, as in \"format binary_little_endian 1.0\"");
        if (tokens[1] == "ascii")
          format_ = Format::kAscii;
        else if (tokens[1] == "binary_little_endian")
          format_ = Format::kBinaryLittleEndian;
        else if (tokens[1] == "binary_big_endian")
          format_ = Format::kBinaryBigEndian;
        else
          return at_line(line, "unknown PLY format " + quoted(tokens[1]) +
                                   " (expected ascii, binary_little_endian or binary_big_endian)");
        have_format = true;
      } else if (key == "element") {
        if (Status s = parse_element(tokens, line); !s) return s;
      } else if (key == "property") {
        if (Status s = parse_property(tokens, line); !s) return s;
      } else if (key == "end_header") {
        if (tokens.size() != 1) return at_line(line, "end_header followed by other words");
        if (!have_format) return at_line(line, "the header has no format line");
        data_offset_ = pos;
        data_line_ = line + 1;
        end_header_line_ = line;
        return {};
      } else {
        return at_line(line, "unknown header line starting with " + quoted(key));
      }
    }
  }

  Status parse_element(const std::vector<std::string_view>& tokens, std::size_t line) {
    if (tokens.size() != 3)
      return at_line(line, "an element line needs a name and a count, as in \"element vertex 100\"");
    Element e;
    e.name = std::string(tokens[1]);
    e.line = line;
    std::int64_t count = 0;
    if (!parse_number(tokens[2], count))
      return at_line(line, "the count " + quoted(tokens[2]) + " of element '" + e.name + "' is not an integer");
    if (count < 0)
      return at_line(line, "element '" + e.name + "' has a negative count (" + std::to_string(count) + ")");
    e.count = static_cast<std::uint64_t>(count);
    if (e.name == "vertex" || e.name == "face") {
      const ElementKind kind = e.name == "vertex" ? ElementKind::kVertex : ElementKind::kFace;
      for (const Element& other : elements_)
        if (other.kind == kind) return at_line(line, "a second '" + e.name + "' element");
      e.kind = kind;
      if (e.count == 0) return at_line(line, "empty mesh: the header declares 0 " + plural(e));
      if (e.count > kMaxRecords)
        return at_line(line, "the header declares " + std::to_string(e.count) + " " + plural(e) +
                                 ", more than 32-bit ids can number");
    }
    elements_.push_back(std::move(e));
    return {};
  }

  Status parse_property(const std::vector<std::string_view>& tokens, std::size_t line) {
    if (elements_.empty()) return at_line(line, "a property line before any element line");
    Property p;
    const bool is_list = tokens.size() >= 2 && tokens[1] == "list";
    if (tokens.size() != (is_list ? 5u : 3u))
      return at_line(line,
                     "a property line needs a type and a name, as in \"property float x\" or \"property list uchar int "
                     "vertex_indices\"");
    const std::string_view type_token = is_list ? tokens[3] : tokens[1];
    const auto type = parse_type(type_token);
    if (!type) return at_line(line, "unknown property type " + quoted(type_token));
    p.type = *type;
    p.is_list = is_list;
    p.name = std::string(is_list ? tokens[4] : tokens[2]);
    if (is_list) {
      const auto count_type = parse_type(tokens[2]);
      if (!count_type) return at_line(line, "unknown property type " + quoted(tokens[2]));
      if (is_float_type(*count_type))
        return at_line(line, "list '" + p.name + "' has count type " + type_name(*count_type) +
                                 "; a list count must be an integer type");
      p.count_type = *count_type;
    }
    elements_.back().properties.push_back(std::move(p));
    return {};
  }

  // Roles of the properties we keep, record sizes, and the checks that need the whole header.
  Status finish_header() {
    for (Element& e : elements_) {
      if (e.properties.empty()) return at_line(e.line, "element '" + e.name + "' has no properties");
      for (Property& p : e.properties) {
        Role role = Role::kNone;
        if (e.kind == ElementKind::kVertex && (p.name == "x" || p.name == "y" || p.name == "z"))
          role = p.name == "x" ? Role::kX : p.name == "y" ? Role::kY : Role::kZ;
        if (e.kind == ElementKind::kFace && (p.name == "vertex_indices" || p.name == "vertex_index"))
          role = Role::kIndices;
        if (role != Role::kNone) {
          for (const Property& q : e.properties)
            if (q.role == role) return at_line(e.line, "element '" + e.name + "' has two '" + p.name + "' properties");
          if (role == Role::kIndices && !p.is_list)
            return at_line(e.line, "face property '" + p.name + "' must be a list");
          if (role == Role::kIndices && is_float_type(p.type))
            return at_line(e.line, "face property '" + p.name + "' has item type " + type_name(p.type) +
                                       "; vertex indices must be integers");
          if (role != Role::kIndices && p.is_list)
            return at_line(e.line, "vertex property '" + p.name + "' must be a scalar, not a list");
        }
        p.role = role;
        const std::size_t values = p.is_list ? 1 + (role == Role::kIndices ? 3 : 0) : 1;
        if (p.is_list) {
          e.fixed_size = false;
          e.min_binary_size += type_size(p.count_type) + (role == Role::kIndices ? 3 * type_size(p.type) : 0);
        } else {
          e.record_size += type_size(p.type);
          e.min_binary_size += type_size(p.type);
        }
        e.min_ascii_size += 2 * values;
      }
      const auto has = [&](Role r) {
        return std::any_of(e.properties.begin(), e.properties.end(), [r](const Property& p) { return p.role == r; });
      };
      if (e.kind == ElementKind::kVertex) {
        for (const auto& [role, name] : {std::pair{Role::kX, "x"}, std::pair{Role::kY, "y"}, std::pair{Role::kZ, "z"}})
          if (!has(role)) return at_line(e.line, std::string("element 'vertex' has no property '") + name + "'");
        vertex_count_ = e.count;
      }
      if (e.kind == ElementKind::kFace && !has(Role::kIndices))
        return at_line(e.line, "element 'face' has no list property 'vertex_indices' (or 'vertex_index')");
    }
    const auto has_kind = [&](ElementKind k) {
      return std::any_of(elements_.begin(), elements_.end(), [k](const Element& e) { return e.kind == k; });
    };
    if (!has_kind(ElementKind::kVertex))
      return at_line(end_header_line_, "empty mesh: the header declares no 'vertex' element");
    if (!has_kind(ElementKind::kFace))
      return at_line(end_header_line_,
                     "empty mesh: the header declares no 'face' element (a point cloud, not a surface)");
    return {};
  }

  // Before any reserve: every record needs at least `min` bytes, so the count must fit the rest.
  Status check_capacity(const Element& e, std::size_t remaining) const {
    const std::size_t min = format_ == Format::kAscii ? e.min_ascii_size : e.min_binary_size;
    if (e.count > remaining / min)
      return at_line(e.line, "the header declares " + std::to_string(e.count) + " " + plural(e) + " (at least " +
                                 std::to_string(min) + " bytes each) but only " + std::to_string(remaining) +
                                 " bytes follow: the file is truncated or the count is wrong");
    return {};
  }

  // Storage for the kept elements, sized once the capacity check has passed.
  void allocate(const Element& e) {
    if (e.kind == ElementKind::kVertex) resize_with_huge_pages(mesh_.positions, 3 * e.count);
    if (e.kind == ElementKind::kFace) resize_with_huge_pages(mesh_.faces, 3 * e.count);
  }

  // ---- shared by the paths ----

  std::string index_reason(std::uint64_t face, std::int64_t index) const {
    return "face " + std::to_string(face) + " references vertex " + std::to_string(index) + " but the file declares " +
           std::to_string(vertex_count_) + " vertices";
  }

  // Empty when a polygon of n vertices is acceptable, else the reason.
  static std::string polygon_problem(std::uint64_t face, std::uint64_t n) {
    if (n < 3)
      return "face " + std::to_string(face) + " has " + std::to_string(n) + " vertices; a face needs at least 3";
    if (n > kMaxPolygonVertices)
      return "face " + std::to_string(face) + " declares " + std::to_string(n) + " vertices, more than the " +
             std::to_string(kMaxPolygonVertices) + " a polygon may have (a corrupt count?)";
    return {};
  }

  // Room for `now` triangles plus one for each of the `later` faces still to come.
  bool make_room(std::uint64_t now, std::uint64_t later) {
    const std::uint64_t need = triangles_ + now + later;
    if (need > kMaxRecords) return false;
    if (3 * need > mesh_.faces.size())
      mesh_.faces.resize(std::min<std::size_t>(
          std::max<std::size_t>(3 * need, mesh_.faces.size() + mesh_.faces.size() / 2), 3 * kMaxRecords));
    return true;
  }

  std::string too_many_triangles(std::uint64_t face) const {
    return "face " + std::to_string(face) + " brings the triangle count past what 32-bit ids can number";
  }

  void emit(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    std::uint32_t* out = mesh_.faces.data() + 3 * triangles_;
    out[0] = a;
    out[1] = b;
    out[2] = c;
    ++triangles_;
  }

  std::string non_finite_reason(std::uint64_t vertex, const float xyz[3]) const {
    return "vertex " + std::to_string(vertex) + " has a non-finite coordinate (" + std::to_string(xyz[0]) + ", " +
           std::to_string(xyz[1]) + ", " + std::to_string(xyz[2]) + ")";
  }

  // ---- binary ----

  Status read_binary() {
    std::size_t pos = data_offset_;
    for (const Element& e : elements_) {
      if (Status s = check_capacity(e, bytes_.size() - pos); !s) return s;
      allocate(e);
      Status s;
      if (e.kind == ElementKind::kVertex && e.fixed_size && !swap_ && all_xyz_float(e))
        s = binary_vertices_fast(e, pos);
      else if (e.kind == ElementKind::kFace && !swap_ && is_fast_face_layout(e))
        s = binary_faces_fast(e, pos);
      else if (e.kind == ElementKind::kOther && e.fixed_size)
        pos += e.count * e.record_size;  // fits: checked above
      else
        s = binary_general(e, pos);
      if (!s) return s;
    }
    return {};  // bytes after the last element are ignored, as other readers do
  }

  static bool all_xyz_float(const Element& e) {
    return std::all_of(e.properties.begin(), e.properties.end(),
                       [](const Property& p) { return p.role == Role::kNone || p.type == ScalarType::kFloat32; });
  }

  // "property list uchar int vertex_indices" (or uint) and nothing else: libmve's and our own.
  static bool is_fast_face_layout(const Element& e) {
    if (e.properties.size() != 1) return false;
    const Property& p = e.properties[0];
    return p.count_type == ScalarType::kUInt8 && (p.type == ScalarType::kInt32 || p.type == ScalarType::kUInt32);
  }

  Status truncated(const Element& e, std::uint64_t r, std::size_t pos) const {
    return at_byte(pos, "premature end of file in " + record_name(e, r) + " (the header declares " +
                            std::to_string(e.count) + " " + plural(e) + ")");
  }

  // Fixed-size records with float x, y, z: three copies at the stride, then one pass for NaN/Inf.
  Status binary_vertices_fast(const Element& e, std::size_t& pos) {
    std::size_t offset[3] = {0, 0, 0};
    std::size_t at = 0;
    for (const Property& p : e.properties) {
      if (p.role != Role::kNone) offset[xyz_slot(p.role)] = at;
      at += type_size(p.type);
    }
    const std::size_t stride = e.record_size;
    const std::size_t n = e.count;
    const std::byte* src = bytes_.data() + pos;
    float* out = mesh_.positions.data();
    if (stride == 12 && offset[0] == 0 && offset[1] == 4 && offset[2] == 8) {
      std::memcpy(out, src, 12 * n);
    } else if (offset[1] == offset[0] + 4 && offset[2] == offset[0] + 8) {
      for (std::size_t i = 0; i < n; ++i) std::memcpy(out + 3 * i, src + i * stride + offset[0], 12);
    } else {
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t k = 0; k < 3; ++k) std::memcpy(out + 3 * i + k, src + i * stride + offset[k], 4);
    }
    // NaN and Inf are the floats whose exponent bits are all ones.
    const std::size_t values = 3 * n;
    std::uint32_t bad = 0;
    for (std::size_t i = 0; i < values; ++i) {
      std::uint32_t bits;
      std::memcpy(&bits, out + i, 4);
      bad |= static_cast<std::uint32_t>((bits & 0x7f800000u) == 0x7f800000u);
    }
    if (bad != 0) {
      for (std::size_t v = 0; v < n; ++v)
        if (!all_finite(out + 3 * v)) return at_byte(pos + v * stride, non_finite_reason(v, out + 3 * v));
    }
    pos += n * stride;
    return {};
  }

  // Triangles read 13 bytes at a time with all three indices checked; other counts drop to
  // the per-polygon code inside the same loop.
  Status binary_faces_fast(const Element& e, std::size_t& pos) {
    const std::byte* const data = bytes_.data();
    const std::byte* const end = data + bytes_.size();
    const std::byte* p = data + pos;
    const bool is_signed = e.properties[0].type == ScalarType::kInt32;
    // A negative int32 read as uint32 is >= 2^31, so this limit rejects it too.
    const std::uint32_t limit = static_cast<std::uint32_t>(
        is_signed ? std::min<std::uint64_t>(vertex_count_, std::uint64_t{1} << 31) : vertex_count_);
    const auto as_index = [is_signed](std::uint32_t raw) -> std::int64_t {
      return is_signed ? static_cast<std::int64_t>(static_cast<std::int32_t>(raw)) : static_cast<std::int64_t>(raw);
    };
    std::uint32_t* out = mesh_.faces.data() + 3 * triangles_;
    const std::uint64_t count = e.count;
    for (std::uint64_t f = 0; f < count; ++f) {
      if (end - p >= 13 && static_cast<std::uint8_t>(p[0]) == 3) {
        std::uint32_t a, b, c;  // three locals, not an array, so they stay in registers
        std::memcpy(&a, p + 1, 4);
        std::memcpy(&b, p + 5, 4);
        std::memcpy(&c, p + 9, 4);
        if ((a >= limit) | (b >= limit) | (c >= limit)) {
          const std::uint32_t raw = a >= limit ? a : b >= limit ? b : c;
          return at_byte(static_cast<std::size_t>(p - data), index_reason(f, as_index(raw)));
        }
        out[0] = a;
        out[1] = b;
        out[2] = c;
        out += 3;
        p += 13;
        continue;
      }
      const std::size_t record = static_cast<std::size_t>(p - data);
      if (p == end) return truncated(e, f, record);
      const std::uint64_t n = static_cast<std::uint8_t>(p[0]);
      if (std::string why = polygon_problem(f, n); !why.empty()) return at_byte(record, std::move(why));
      if (static_cast<std::uint64_t>(end - p - 1) / 4 < n) return truncated(e, f, record + 1);
      triangles_ = static_cast<std::size_t>(out - mesh_.faces.data()) / 3;
      if (!make_room(n - 2, count - f - 1)) return at_byte(record, too_many_triangles(f));
      std::uint32_t v[3];
      for (std::uint64_t k = 0; k < n; ++k) {
        std::uint32_t raw;
        std::memcpy(&raw, p + 1 + 4 * k, 4);
        if (raw >= limit) return at_byte(record, index_reason(f, as_index(raw)));
        if (k < 2) {
          v[k] = raw;
          continue;
        }
        emit(v[0], v[1], raw);
        v[1] = raw;
      }
      out = mesh_.faces.data() + 3 * triangles_;
      p += 1 + 4 * n;
    }
    triangles_ = static_cast<std::size_t>(out - mesh_.faces.data()) / 3;
    pos = static_cast<std::size_t>(p - data);
    return {};
  }

  // Any binary element, any types and endianness: one record at a time, one switch per value.
  Status binary_general(const Element& e, std::size_t& pos) {
    const std::byte* const data = bytes_.data();
    const std::size_t size = bytes_.size();
    for (std::uint64_t r = 0; r < e.count; ++r) {
      const std::size_t record = pos;
      float xyz[3] = {0.0f, 0.0f, 0.0f};
      for (const Property& prop : e.properties) {
        if (!prop.is_list) {
          const std::size_t n = type_size(prop.type);
          if (size - pos < n) return truncated(e, r, pos);
          if (prop.role != Role::kNone) xyz[xyz_slot(prop.role)] = to_float(read_scalar(data + pos, prop.type, swap_));
          pos += n;
          continue;
        }
        const std::size_t count_size = type_size(prop.count_type);
        if (size - pos < count_size) return truncated(e, r, pos);
        const double count = read_scalar(data + pos, prop.count_type, swap_);
        if (count < 0)
          return at_byte(pos, record_name(e, r) + " has a negative count (" +
                                  std::to_string(static_cast<std::int64_t>(count)) + ") for list '" + prop.name + "'");
        pos += count_size;
        const auto n = static_cast<std::uint64_t>(count);
        const std::size_t item = type_size(prop.type);
        if (prop.role == Role::kIndices) {
          if (std::string why = polygon_problem(r, n); !why.empty()) return at_byte(record, std::move(why));
        }
        if ((size - pos) / item < n) return truncated(e, r, pos);
        if (prop.role == Role::kIndices) {
          if (!make_room(n - 2, e.count - r - 1)) return at_byte(record, too_many_triangles(r));
          std::uint32_t v[3] = {0, 0, 0};
          for (std::uint64_t k = 0; k < n; ++k) {
            const double index = read_scalar(data + pos + k * item, prop.type, swap_);
            if (!(index >= 0 && index < static_cast<double>(vertex_count_)))
              return at_byte(record, index_reason(r, static_cast<std::int64_t>(index)));
            const auto id = static_cast<std::uint32_t>(index);
            if (k < 2) {
              v[k] = id;
              continue;
            }
            emit(v[0], v[1], id);
            v[1] = id;
          }
        }
        pos += n * item;
      }
      if (e.kind == ElementKind::kVertex) {
        if (!all_finite(xyz)) return at_byte(record, non_finite_reason(r, xyz));
        std::memcpy(mesh_.positions.data() + 3 * r, xyz, sizeof(xyz));
      }
    }
    return {};
  }

  // ---- ascii: one record per line, values by std::from_chars ----

  struct Cursor {
    const char* p;
    const char* end;
    std::size_t line;

    // Skips blank lines; false at the end of the data.
    bool next_record() {
      while (p != end) {
        if (*p == '\n') {
          ++line;
        } else if (!is_blank(*p)) {
          return true;
        }
        ++p;
      }
      return false;
    }
    // The next word on this line; empty at the line's end or the data's end.
    std::string_view word() {
      while (p != end && is_blank(*p)) ++p;
      const char* start = p;
      while (p != end && *p != '\n' && !is_blank(*p)) ++p;
      return {start, static_cast<std::size_t>(p - start)};
    }
  };

  Status ascii_value(const Element& e, std::uint64_t r, const Property& prop, ScalarType type, Cursor& c,
                     double& out) const {
    const std::string_view w = c.word();
    if (w.empty()) {
      if (c.p == c.end)
        return at_line(c.line, "premature end of file in " + record_name(e, r) + " (the header declares " +
                                   std::to_string(e.count) + " " + plural(e) + ")");
      return at_line(c.line, record_name(e, r) + " ends before the values of property '" + prop.name + "'");
    }
    bool ok = false;
    if (type == ScalarType::kFloat32) {
      float f = 0.0f;
      ok = parse_number(w, f);
      out = f;
    } else if (type == ScalarType::kFloat64) {
      ok = parse_number(w, out);
    } else {
      std::int64_t i = 0;
      std::int64_t lo = 0;
      std::int64_t hi = 0;
      integer_range(type, lo, hi);
      ok = parse_number(w, i) && i >= lo && i <= hi;
      out = static_cast<double>(i);
    }
    if (!ok)
      return at_line(c.line, record_name(e, r) + ": " + quoted(w) + " is not a valid " + type_name(type) +
                                 " value for property '" + prop.name + "'");
    return {};
  }

  Status ascii_element(const Element& e, Cursor& c) {
    for (std::uint64_t r = 0; r < e.count; ++r) {
      if (!c.next_record())
        return at_line(c.line, "premature end of file before " + record_name(e, r) + " (the header declares " +
                                   std::to_string(e.count) + " " + plural(e) + ")");
      float xyz[3] = {0.0f, 0.0f, 0.0f};
      for (const Property& prop : e.properties) {
        double value = 0.0;
        if (Status s = ascii_value(e, r, prop, prop.is_list ? prop.count_type : prop.type, c, value); !s) return s;
        if (!prop.is_list) {
          if (prop.role != Role::kNone) xyz[xyz_slot(prop.role)] = to_float(value);
          continue;
        }
        if (value < 0)
          return at_line(c.line, record_name(e, r) + " has a negative count (" +
                                     std::to_string(static_cast<std::int64_t>(value)) + ") for list '" + prop.name +
                                     "'");
        const auto n = static_cast<std::uint64_t>(value);
        if (prop.role == Role::kIndices) {
          if (std::string why = polygon_problem(r, n); !why.empty()) return at_line(c.line, std::move(why));
          if (!make_room(n - 2, e.count - r - 1)) return at_line(c.line, too_many_triangles(r));
        }
        std::uint32_t v[3] = {0, 0, 0};
        for (std::uint64_t k = 0; k < n; ++k) {
          double index = 0.0;
          if (Status s = ascii_value(e, r, prop, prop.type, c, index); !s) return s;
          if (prop.role != Role::kIndices) continue;
          if (!(index >= 0 && index < static_cast<double>(vertex_count_)))
            return at_line(c.line, index_reason(r, static_cast<std::int64_t>(index)));
          const auto id = static_cast<std::uint32_t>(index);
          if (k < 2) {
            v[k] = id;
            continue;
          }
          emit(v[0], v[1], id);
          v[1] = id;
        }
      }
      if (!c.word().empty())
        return at_line(c.line, record_name(e, r) + " has more values than the " + std::to_string(e.properties.size()) +
                                   " properties the header declares");
      // A record must end with its line: a file cut inside the last number is then an error.
      if (c.p == c.end)
        return at_line(c.line, "premature end of file: the line of " + record_name(e, r) + " has no line end");
      ++c.p;
      const std::size_t line = c.line++;
      if (e.kind == ElementKind::kVertex) {
        if (!all_finite(xyz)) return at_line(line, non_finite_reason(r, xyz));
        std::memcpy(mesh_.positions.data() + 3 * r, xyz, sizeof(xyz));
      }
    }
    return {};
  }

  Status read_ascii() {
    Cursor c{text_ + data_offset_, text_ + bytes_.size(), data_line_};
    for (const Element& e : elements_) {
      if (Status s = check_capacity(e, static_cast<std::size_t>(c.end - c.p)); !s) return s;
      allocate(e);
      if (Status s = ascii_element(e, c); !s) return s;
    }
    if (c.next_record()) return at_line(c.line, "data after the last element (do the header's counts match the data?)");
    return {};
  }

  std::span<const std::byte> bytes_;
  const char* text_;
  const std::string& path_;
  Format format_ = Format::kAscii;
  std::vector<Element> elements_;
  std::size_t data_offset_ = 0;
  std::size_t data_line_ = 0;
  std::size_t end_header_line_ = 0;
  std::uint64_t vertex_count_ = 0;
  bool swap_ = false;
  TriangleMesh mesh_;
  std::size_t triangles_ = 0;  // triangles written to mesh_.faces so far
};

}  // namespace

Expected<TriangleMesh> parse_ply(std::span<const std::byte> bytes, const std::string& path) {
  return PlyParser(bytes, path).run();
}

Status write_ply(const std::string& path, const TriangleMesh& mesh) {
  if (mesh.positions.size() % 3 != 0 || mesh.faces.size() % 3 != 0)
    return Error{path, {}, "cannot write a mesh whose arrays are not whole triples"};
  const std::size_t vertices = mesh.positions.size() / 3;
  const std::size_t faces = mesh.faces.size() / 3;
  if (vertices == 0 || faces == 0) return Error{path, {}, "cannot write an empty mesh (the reader would reject it)"};
  if (vertices > kMaxRecords || faces > kMaxRecords)
    return Error{path, {}, "cannot write more vertices or faces than 32-bit ids can number"};
  for (std::size_t i = 0; i < mesh.faces.size(); ++i)
    if (mesh.faces[i] >= vertices)
      return Error{path,
                   {},
                   "cannot write face " + std::to_string(i / 3) + ": it references vertex " +
                       std::to_string(mesh.faces[i]) + " of " + std::to_string(vertices)};

  const std::string header = "ply\nformat binary_little_endian 1.0\ncomment written by tangible\nelement vertex " +
                             std::to_string(vertices) +
                             "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
                             std::to_string(faces) + "\nproperty list uchar uint vertex_indices\nend_header\n";
  constexpr bool kSwap = std::endian::native == std::endian::big;
  return write_file_atomic(path, [&](FileWriter& w) {
    w.write(header);
    constexpr std::size_t kChunk = 1 << 16;  // records per buffered write
    std::vector<std::byte> buffer;
    if constexpr (!kSwap) {
      w.write(mesh.positions.data(), mesh.positions.size() * sizeof(float));
    } else {
      buffer.resize(kChunk * 4);
      for (std::size_t i = 0; i < mesh.positions.size(); i += kChunk) {
        const std::size_t n = std::min(kChunk, mesh.positions.size() - i);
        for (std::size_t k = 0; k < n; ++k) {
          const std::uint32_t u = byteswap_unsigned(std::bit_cast<std::uint32_t>(mesh.positions[i + k]));
          std::memcpy(buffer.data() + 4 * k, &u, 4);
        }
        w.write(buffer.data(), 4 * n);
      }
    }
    buffer.resize(kChunk * 13);
    for (std::size_t f = 0; f < faces; f += kChunk) {
      const std::size_t n = std::min(kChunk, faces - f);
      std::byte* out = buffer.data();
      for (std::size_t k = 0; k < n; ++k, out += 13) {
        out[0] = std::byte{3};
        std::uint32_t t[3] = {mesh.faces[3 * (f + k)], mesh.faces[3 * (f + k) + 1], mesh.faces[3 * (f + k) + 2]};
        if constexpr (kSwap)
          for (std::uint32_t& u : t) u = byteswap_unsigned(u);
        std::memcpy(out + 1, t, 12);
      }
      w.write(buffer.data(), 13 * n);
    }
    return Status{};
  });
}

}  // namespace tangible
