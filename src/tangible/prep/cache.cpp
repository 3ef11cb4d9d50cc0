#include "tangible/prep/cache.h"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <memory>
#include <new>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include "tangible/core/file_io.h"
#include "tangible/core/huge_pages.h"

// File layout (little-endian; version kCacheVersion):
//   CacheHeader                        fixed size, starts with kMagic
//   SectionEntry[section_count]        one per array (for_each_model_array's order), then the
//                                      report
//   array data                         each section at a 64-byte aligned offset
// header_checksum covers the header (with that field zero) and the section table; each
// section has its own checksum. Every index is checked against its range on load, so a
// cache that passes is as safe for the servo loop as a freshly built model. The report
// section is text, one "name value" line per field, so it is read by name, not by position.

namespace tangible {

static_assert(std::endian::native == std::endian::little, "the .tgc cache is little-endian");

namespace {

constexpr char kMagic[8] = {'T', 'G', 'C', 'A', 'C', 'H', 'E', '\x1a'};
constexpr std::uint64_t kAlignment = 64;

// The sections: every array of the model, then the report.
std::uint32_t array_section_count() {
  static const std::uint32_t count = [] {
    std::uint32_t n = 0;
    for_each_model_array(HapticModel{}, [&](const char*, auto) { ++n; });
    return n;
  }();
  return count;
}
std::uint32_t section_count() { return array_section_count() + 1; }

// Scalars of the model's arrays, fixed-width.
struct CacheScalars {
  float bbox_min[3], bbox_max[3];
  float median_edge_length;
  std::uint32_t max_vertex_valence, max_edge_valence;
  float grid_origin[3];
  float grid_cell_size;
  std::uint32_t grid_dims[3];
  std::uint32_t grid_max_faces_per_cell, grid_nonempty_cells;
  std::uint32_t grid_refined_cells, grid_leaf_cells, grid_max_level, grid_reserved;
};
static_assert(sizeof(CacheScalars) == 88, "no padding: the header checksum covers every byte");

struct CacheHeader {
  char magic[8];
  std::uint32_t version;
  std::uint32_t header_bytes;
  std::uint32_t section_count;
  std::uint32_t reserved;
  std::uint64_t file_bytes;
  std::uint64_t header_checksum;
  CacheScalars scalars;
};

struct SectionEntry {
  std::uint32_t id;
  std::uint32_t element_bytes;
  std::uint64_t count;
  std::uint64_t offset;
  std::uint64_t checksum;
};

// A fast 64-bit checksum: four independent multiply-rotate lanes over 8-byte words.
std::uint64_t checksum_of_block(const std::byte* data, std::size_t size) {
  constexpr std::uint64_t kPrime1 = 0x9E3779B185EBCA87ULL, kPrime2 = 0xC2B2AE3D27D4EB4FULL;
  std::uint64_t lane[4] = {kPrime1, kPrime2, kPrime1 ^ kPrime2, ~kPrime1};
  std::size_t i = 0;
  for (; i + 32 <= size; i += 32)
    for (int k = 0; k < 4; ++k) {
      std::uint64_t w;
      std::memcpy(&w, data + i + 8 * k, 8);
      lane[k] = std::rotl(lane[k] + w * kPrime2, 31) * kPrime1;
    }
  std::uint64_t h = size * kPrime1;
  for (int k = 0; k < 4; ++k) h = std::rotl(h ^ lane[k], 27) * kPrime1 + kPrime2;
  for (; i < size; ++i) h = (h ^ static_cast<std::uint64_t>(data[i])) * kPrime2;
  h ^= h >> 29;
  return h * kPrime1;
}

// A section's checksum: the checksum of its 1 MiB blocks' checksums, so that loading checks
// the blocks on all cores; the value does not depend on the number of threads.
constexpr std::size_t kChecksumBlock = std::size_t{1} << 20;

std::uint64_t checksum(const std::byte* data, std::size_t size) {
  if (size <= kChecksumBlock) return checksum_of_block(data, size);
  std::vector<std::uint64_t> blocks((size + kChecksumBlock - 1) / kChecksumBlock);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks.size()), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t b = r.begin(); b != r.end(); ++b) {
      const std::size_t at = b * kChecksumBlock;
      blocks[b] = checksum_of_block(data + at, std::min(kChecksumBlock, size - at));
    }
  });
  return checksum_of_block(reinterpret_cast<const std::byte*>(blocks.data()), blocks.size() * sizeof(std::uint64_t)) ^
         size;
}

std::uint64_t align_up(std::uint64_t x) { return (x + kAlignment - 1) / kAlignment * kAlignment; }

struct SectionSource {
  std::span<const std::byte> bytes;
  std::uint32_t element_bytes;
};

// f(name, field) for each field of the report the cache keeps (the rest is derived on load).
template <typename Report, typename F>
requires std::same_as<std::remove_const_t<Report>, PrepReport>
void for_each_stored_field(Report& r, F&& f) {
  for_each_field(r.clean, [&](const char* name, auto& v) { f(std::string("clean.") + name, v); });
  for_each_field(r.topology, [&](const char* name, auto& v) { f(std::string("topology.") + name, v); });
  f("grid.bound", r.grid.bound);
  f("grid.bound_reached", r.grid.bound_reached);
  f("grid.mean_faces_per_nonempty_cell", r.grid.mean_faces_per_nonempty_cell);
}

template <typename T>
void append_field(std::string& out, const std::string& name, T value) {
  char buffer[40];
  std::to_chars_result end{};
  if constexpr (std::is_same_v<T, bool>)
    end = std::to_chars(buffer, buffer + sizeof buffer, value ? 1 : 0);
  else
    end = std::to_chars(buffer, buffer + sizeof buffer, value);  // shortest round-trip form
  out += name;
  out += ' ';
  out.append(buffer, end.ptr);
  out += '\n';
}

std::string report_text(const PrepReport& r) {
  std::string out;
  for_each_stored_field(r, [&](const std::string& name, auto v) { append_field(out, name, v); });
  return out;
}

std::vector<SectionSource> sections_of(const HapticModel& m, const std::string& report) {
  std::vector<SectionSource> out;
  for_each_model_array(m, [&](const char*, auto s) {
    out.push_back({std::as_bytes(s), static_cast<std::uint32_t>(sizeof(typename decltype(s)::element_type))});
  });
  out.push_back({std::as_bytes(std::span<const char>(report)), 1});
  return out;
}

CacheScalars scalars_of(const HapticModel& m) {
  CacheScalars s{};
  const auto& a = m.mesh.arrays();
  const auto& g = m.grid.arrays();
  for (int i = 0; i < 3; ++i) {
    s.bbox_min[i] = a.bbox_min[i];
    s.bbox_max[i] = a.bbox_max[i];
    s.grid_origin[i] = g.origin[i];
    s.grid_dims[i] = g.dims[i];
  }
  s.median_edge_length = a.median_edge_length;
  s.max_vertex_valence = a.max_vertex_valence;
  s.max_edge_valence = a.max_edge_valence;
  s.grid_cell_size = g.cell_size;
  s.grid_max_faces_per_cell = g.max_faces_per_cell;
  s.grid_nonempty_cells = g.nonempty_cells;
  s.grid_refined_cells = g.refined_cells;
  s.grid_leaf_cells = g.leaf_cells;
  s.grid_max_level = g.max_level;
  return s;
}

Error corrupt(const std::string& path, std::uint64_t offset, const std::string& reason) {
  return Error{path, "byte " + std::to_string(offset),
               reason + "; the cache is corrupt: delete it and run `tangible prep` again"};
}

// Range checks run in parallel chunks: on a 10M-face cache they read about a gigabyte.
constexpr std::size_t kCheckGrain = std::size_t{1} << 18;

// The largest key(s[i]), on all cores (a branch-free max: vectorises).
template <typename T, typename Key>
T largest(std::span<const T> s, Key&& key) {
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, s.size(), kCheckGrain), T{0},
      [&](const tbb::blocked_range<std::size_t>& r, T w) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) w = key(s[i]) > w ? key(s[i]) : w;
        return w;
      },
      [](T a, T b) { return a > b ? a : b; });
}

template <typename T>
bool all_below(std::span<const T> s, std::uint64_t limit) {
  return s.empty() || largest(s, [](T x) { return x; }) < limit;
}

// Every id below `limit` or kInvalidId (the face neighbours' mark for no face across).
bool all_below_or_invalid(std::span<const std::uint32_t> s, std::uint64_t limit) {
  return s.empty() || largest(s, [](std::uint32_t x) { return x == kInvalidId ? 0u : x; }) < limit;
}

// Whether check(i) holds for every i in [0, n).
template <typename Check>
bool all_of_range(std::size_t n, Check&& check) {
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, n, kCheckGrain), true,
      [&](const tbb::blocked_range<std::size_t>& r, bool ok) {
        for (std::size_t i = r.begin(); i != r.end() && ok; ++i) ok = check(i);
        return ok;
      },
      [](bool a, bool b) { return a && b; });
}

bool offsets_valid(std::span<const std::uint32_t> offsets, std::uint64_t total) {
  if (offsets.empty() || offsets[0] != 0 || offsets.back() != total) return false;
  return all_of_range(offsets.size() - 1, [&](std::size_t i) { return offsets[i + 1] >= offsets[i]; });
}

}  // namespace

Status save_cache(const std::string& path, const HapticModel& model) {
  const std::string report = report_text(model.report);
  const std::vector<SectionSource> sources = sections_of(model, report);
  const std::uint32_t sections = section_count();
  CacheHeader header{};
  std::memcpy(header.magic, kMagic, sizeof kMagic);
  header.version = kCacheVersion;
  header.header_bytes = sizeof(CacheHeader);
  header.section_count = sections;
  header.scalars = scalars_of(model);
  std::vector<SectionEntry> table(sections);
  std::uint64_t offset = align_up(sizeof(CacheHeader) + sections * sizeof(SectionEntry));
  for (std::uint32_t i = 0; i < sections; ++i) {
    table[i] = SectionEntry{i, sources[i].element_bytes, sources[i].bytes.size() / sources[i].element_bytes, offset,
                            checksum(sources[i].bytes.data(), sources[i].bytes.size())};
    offset = align_up(offset + sources[i].bytes.size());
  }
  header.file_bytes = offset;
  std::vector<std::byte> head(sizeof(CacheHeader) + table.size() * sizeof(SectionEntry));
  std::memcpy(head.data(), &header, sizeof header);
  std::memcpy(head.data() + sizeof header, table.data(), table.size() * sizeof(SectionEntry));
  header.header_checksum = checksum(head.data(), head.size());
  std::memcpy(head.data(), &header, sizeof header);

  return write_file_atomic(path, [&](FileWriter& out) {
    static const std::byte kZeros[kAlignment] = {};
    out.write(head.data(), head.size());
    std::uint64_t at = head.size();
    for (std::uint32_t i = 0; i < sections; ++i) {
      out.write(kZeros, table[i].offset - at);
      out.write(sources[i].bytes);
      at = table[i].offset + sources[i].bytes.size();
    }
    out.write(kZeros, header.file_bytes - at);
    return Status{};
  });
}

bool is_cache_file(const std::string& path) {
  auto file = MappedFile::open(path);
  return file && file->bytes().size() >= sizeof kMagic && std::memcmp(file->bytes().data(), kMagic, sizeof kMagic) == 0;
}

namespace {

// A cache's header, section table and the sections' bytes, each checked against the file's
// size and its checksum.
struct CacheLayout {
  CacheHeader header;
  std::vector<SectionEntry> table;
  std::vector<std::span<const std::byte>> sections;
};

Expected<CacheLayout> read_layout(std::span<const std::byte> bytes, const std::string& path) {
  const std::uint32_t count = section_count();
  const std::size_t head_bytes = sizeof(CacheHeader) + count * sizeof(SectionEntry);
  if (bytes.size() < sizeof kMagic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    return Error{path, "byte 0", "not a tangible cache (bad magic)"};
  if (bytes.size() < sizeof(CacheHeader)) return corrupt(path, bytes.size(), "file ends inside the header");
  CacheLayout layout;
  CacheHeader& header = layout.header;
  std::memcpy(&header, bytes.data(), sizeof header);
  if (header.version != kCacheVersion)
    return Error{path, "byte 8",
                 "cache version " + std::to_string(header.version) + " is not the supported version " +
                     std::to_string(kCacheVersion) + "; run `tangible prep` again to rebuild it"};
  if (bytes.size() < head_bytes) return corrupt(path, bytes.size(), "file ends inside the header");
  if (header.header_bytes != sizeof(CacheHeader) || header.section_count != count)
    return corrupt(path, 12, "unexpected header layout");
  if (header.file_bytes != bytes.size())
    return corrupt(path, bytes.size(),
                   "file is " + std::to_string(bytes.size()) + " bytes but the header says " +
                       std::to_string(header.file_bytes) + " (truncated?)");
  std::vector<std::byte> head(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(head_bytes));
  std::memset(head.data() + offsetof(CacheHeader, header_checksum), 0, sizeof(std::uint64_t));
  if (checksum(head.data(), head.size()) != header.header_checksum) return corrupt(path, 0, "header checksum mismatch");
  layout.table.resize(count);
  std::memcpy(layout.table.data(), bytes.data() + sizeof(CacheHeader), count * sizeof(SectionEntry));
  layout.sections.resize(count);
  for (std::uint32_t i = 0; i < count; ++i) {
    const SectionEntry& s = layout.table[i];
    const std::uint64_t entry_at = sizeof(CacheHeader) + i * sizeof(SectionEntry);
    if (s.id != i || s.element_bytes == 0 || s.offset % kAlignment != 0 || s.offset > bytes.size() ||
        s.count > (bytes.size() - s.offset) / s.element_bytes)
      return corrupt(path, entry_at, "section " + std::to_string(i) + " lies outside the file");
    layout.sections[i] = bytes.subspan(s.offset, s.count * s.element_bytes);
    if (checksum(layout.sections[i].data(), layout.sections[i].size()) != s.checksum)
      return corrupt(path, s.offset, "checksum mismatch in section " + std::to_string(i));
  }
  return layout;
}

// The model's arrays and their scalars, as views of the sections (no copy).
struct ModelArrays {
  HapticMesh::Arrays mesh;
  UniformGrid::Arrays grid;
};

Expected<ModelArrays> bind_arrays(const CacheLayout& layout, const std::string& path) {
  ModelArrays m;
  std::uint32_t i = 0;
  std::uint32_t wrong_size = kInvalidId;
  for_each_model_array(m.mesh, m.grid, [&](const char*, auto& span) {
    using Element = typename std::remove_reference_t<decltype(span)>::element_type;
    const std::span<const std::byte> b = layout.sections[i];
    if (layout.table[i].element_bytes != sizeof(Element) && wrong_size == kInvalidId) wrong_size = i;
    span = {reinterpret_cast<Element*>(b.data()), b.size() / sizeof(Element)};
    ++i;
  });
  if (wrong_size != kInvalidId)
    return corrupt(path, sizeof(CacheHeader) + wrong_size * sizeof(SectionEntry),
                   "section " + std::to_string(wrong_size) + " has the wrong element size");
  const CacheScalars& sc = layout.header.scalars;
  for (int k = 0; k < 3; ++k) {
    m.mesh.bbox_min[k] = sc.bbox_min[k];
    m.mesh.bbox_max[k] = sc.bbox_max[k];
    m.grid.origin[k] = sc.grid_origin[k];
    m.grid.dims[k] = sc.grid_dims[k];
  }
  m.mesh.median_edge_length = sc.median_edge_length;
  m.mesh.max_vertex_valence = sc.max_vertex_valence;
  m.mesh.max_edge_valence = sc.max_edge_valence;
  m.grid.cell_size = sc.grid_cell_size;
  m.grid.max_faces_per_cell = sc.grid_max_faces_per_cell;
  m.grid.nonempty_cells = sc.grid_nonempty_cells;
  m.grid.refined_cells = sc.grid_refined_cells;
  m.grid.leaf_cells = sc.grid_leaf_cells;
  m.grid.max_level = sc.grid_max_level;
  return m;
}

// Where a section starts in the file (for error messages): the sections are views of it.
template <typename T>
std::uint64_t offset_in(std::span<const std::byte> file, std::span<const T> section) {
  return static_cast<std::uint64_t>(reinterpret_cast<const std::byte*>(section.data()) - file.data());
}

// Shapes and ranges: everything the servo loop will index must be in bounds.
Status check_mesh(const HapticMesh::Arrays& a, std::span<const std::byte> file, const std::string& path) {
  const std::uint64_t V = a.positions.size() / 3, F = a.faces.size() / 3, E = a.edges.size() / 2;
  const bool shapes = a.positions.size() == 3 * V && a.vertex_normals.size() == 3 * V && a.faces.size() == 3 * F &&
                      a.face_normals.size() == 3 * F && a.face_edges.size() == 3 * F && a.edges.size() == 2 * E &&
                      a.edge_normals.size() == 3 * E && a.edge_flags.size() == E &&
                      a.vertex_face_offsets.size() == V + 1 && a.vertex_faces.size() == 3 * F &&
                      a.edge_face_offsets.size() == E + 1 && a.edge_faces.size() == 3 * F &&
                      a.face_neighbors.size() == 3 * F;
  if (!shapes) return corrupt(path, sizeof(CacheHeader), "array sizes disagree with each other");
  if (!all_below(a.faces, V) || !all_below(a.edges, V) || !all_below(a.face_edges, E) ||
      !all_below(a.vertex_faces, F) || !all_below(a.edge_faces, F) || !all_below_or_invalid(a.face_neighbors, F) ||
      !offsets_valid(a.vertex_face_offsets, 3 * F) || !offsets_valid(a.edge_face_offsets, 3 * F))
    return corrupt(path, sizeof(CacheHeader), "an index is out of range");
  if (!all_of_range(V, [&](std::size_t v) {
        return a.vertex_face_offsets[v + 1] - a.vertex_face_offsets[v] <= a.max_vertex_valence;
      }))
    return corrupt(path, offset_in(file, a.vertex_face_offsets), "vertex valence above its bound");
  if (!all_of_range(E, [&](std::size_t e) {
        const std::uint32_t n = a.edge_face_offsets[e + 1] - a.edge_face_offsets[e];
        return n <= a.max_edge_valence && n != 0;
      }))
    return corrupt(path, offset_in(file, a.edge_face_offsets), "edge valence out of range");
  return {};
}

// One refined cell's r^3 + 1 offsets must lie in sub_offsets and not decrease, and each
// sub-cell must hold at most max_faces_per_cell faces.
bool refined_cell_valid(const UniformGrid::Arrays& g, const GridSlot& s, std::uint32_t level) {
  const std::uint64_t n = (std::uint64_t{1} << (3 * level)) + 1;
  if (s.begin > g.sub_offsets.size() || n > g.sub_offsets.size() - s.begin) return false;
  const std::uint32_t* o = g.sub_offsets.data() + s.begin;
  if (o[n - 1] > g.cell_faces.size()) return false;
  for (std::uint64_t i = 0; i + 1 < n; ++i)
    if (o[i + 1] < o[i] || o[i + 1] - o[i] > g.max_faces_per_cell) return false;
  return true;
}

Status check_grid(const UniformGrid::Arrays& g, std::uint64_t faces, std::uint64_t at, const std::string& path) {
  const bool finite_frame = std::isfinite(g.cell_size) && std::isfinite(g.origin[0]) && std::isfinite(g.origin[1]) &&
                            std::isfinite(g.origin[2]);
  if (!std::has_single_bit(g.slots.size()) || !(g.cell_size > 0) || !finite_frame || g.dims[0] == 0 || g.dims[1] == 0 ||
      g.dims[2] == 0)
    return corrupt(path, at, "grid parameters out of range");
  std::uint64_t cells = 0;
  if (__builtin_mul_overflow(std::uint64_t{g.dims[0]} * g.dims[1], std::uint64_t{g.dims[2]}, &cells))
    return corrupt(path, at, "grid dimensions overflow");
  if (g.max_level > kMaxRefinementLevel) return corrupt(path, at, "grid refinement level out of range");
  // Every leaf's range must lie in cell_faces and hold at most max_faces_per_cell.
  std::uint64_t empty = 0, used = 0, refined = 0, deepest = 0;
  const std::uint64_t entries = g.cell_faces.size();
  for (const GridSlot& s : g.slots) {
    if (s.key == kEmptyCellKey) {
      ++empty;
      continue;
    }
    ++used;
    if (s.key >= cells) return corrupt(path, at, "grid cell out of range");
    if ((s.count & kRefinedCell) == 0) {
      if (s.begin > entries || s.count > entries - s.begin || s.count > g.max_faces_per_cell)
        return corrupt(path, at, "grid cell out of range");
      continue;
    }
    const std::uint32_t level = s.count & ~kRefinedCell;
    if (level == 0 || level > g.max_level) return corrupt(path, at, "grid refinement level out of range");
    if (!refined_cell_valid(g, s, level)) return corrupt(path, at, "grid sub-cell out of range");
    ++refined;
    deepest = std::max<std::uint64_t>(deepest, level);
  }
  if (empty == 0 || used != g.nonempty_cells || refined != g.refined_cells || deepest != g.max_level)
    return corrupt(path, at, "grid table is inconsistent");
  if (!all_below(g.cell_faces, faces)) return corrupt(path, at, "grid face id out of range");
  return {};
}

template <typename T>
bool parse_field(std::string_view text, T& value) {
  if constexpr (std::is_same_v<T, bool>) {
    if (text != "0" && text != "1") return false;
    value = text == "1";
    return true;
  } else {
    const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
    return error == std::errc{} && end == text.data() + text.size();
  }
}

// The report section: "name value" lines; every stored field must be there, read by name.
Status read_report(std::span<const std::byte> section, std::uint64_t at, const std::string& path, PrepReport& r) {
  const std::string_view text(reinterpret_cast<const char*>(section.data()), section.size());
  Status status;
  for_each_stored_field(r, [&](const std::string& name, auto& value) {
    if (!status) return;
    std::size_t line = 0;
    while (line < text.size()) {
      const std::size_t end = std::min(text.find('\n', line), text.size());
      const std::string_view entry = text.substr(line, end - line);
      if (entry.size() > name.size() && entry.substr(0, name.size()) == name && entry[name.size()] == ' ') {
        if (!parse_field(entry.substr(name.size() + 1), value))
          status = corrupt(path, at + line, "report field " + name + " has a bad value");
        return;
      }
      line = end + 1;
    }
    status = corrupt(path, at, "report field " + name + " is missing");
  });
  return status;
}

// Validates `bytes` (kept alive by `owner`, which the model then holds) and builds the model
// on them without copying.
Expected<HapticModel> model_from_bytes(std::span<const std::byte> bytes, std::shared_ptr<const void> owner,
                                       const std::string& path) {
  Expected<CacheLayout> layout = read_layout(bytes, path);
  if (!layout) return layout.error();
  Expected<ModelArrays> arrays = bind_arrays(*layout, path);
  if (!arrays) return arrays.error();
  const ModelArrays& m = *arrays;
  const std::uint64_t faces = m.mesh.faces.size() / 3;
  if (Status s = check_mesh(m.mesh, bytes, path); !s) return s.error();
  if (Status s = check_grid(m.grid, faces, offset_in(bytes, m.grid.slots), path); !s) return s.error();

  HapticModel model;
  const std::span<const std::byte> report = layout->sections.back();
  if (Status s = read_report(report, offset_in(bytes, report), path, model.report); !s) return s.error();
  model.mesh = HapticMesh(m.mesh, owner);
  model.grid = UniformGrid(m.grid, std::move(owner));
  set_derived_report(model);
  return model;
}

// A heap copy with the alignment the sections were written at (mmap gives page alignment),
// huge pages advised before the copy first touches it.
struct AlignedBuffer {
  explicit AlignedBuffer(std::size_t n)
      : size(n), data(static_cast<std::byte*>(::operator new (n == 0 ? 1 : n, std::align_val_t{kAlignment}))) {
    advise_huge_pages(data, n);
  }
  ~AlignedBuffer() { ::operator delete (data, std::align_val_t{kAlignment}); }
  AlignedBuffer(const AlignedBuffer&) = delete;
  AlignedBuffer& operator=(const AlignedBuffer&) = delete;
  std::size_t size;
  std::byte* data;
};

}  // namespace

Expected<HapticModel> load_cache(const std::string& path, CacheMemory memory) {
  Expected<MappedFile> mapped = MappedFile::open(path, /*populate=*/true);  // every byte is checked next
  if (!mapped) return mapped.error();
  if (memory == CacheMemory::kHugePages) return parse_cache(mapped->bytes(), path);
  auto file = std::make_shared<const MappedFile>(std::move(*mapped));
  const std::span<const std::byte> bytes = file->bytes();
  return model_from_bytes(bytes, std::move(file), path);
}

Expected<HapticModel> parse_cache(std::span<const std::byte> bytes, const std::string& path) {
  auto copy = std::make_shared<const AlignedBuffer>(bytes.size());
  if (!bytes.empty()) std::memcpy(copy->data, bytes.data(), bytes.size());
  const std::span<const std::byte> owned(copy->data, copy->size);
  return model_from_bytes(owned, std::move(copy), path);
}

std::uint64_t cache_checksum(std::span<const std::byte> bytes) { return checksum(bytes.data(), bytes.size()); }

}  // namespace tangible
