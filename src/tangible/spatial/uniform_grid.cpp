#include "tangible/spatial/uniform_grid.h"

#include <algorithm>
#include <atomic>
#include <cassert>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>

#include "tangible/core/huge_pages.h"
#include "tangible/spatial/tri_box_overlap.h"

// The uniform grid of paper Sec. 3.2 ("the size of the cell is determined by the highest local
// density of the mesh ... we identify the largest number of polygons in one cell ... and adjust
// the cell size based on this number"), stored sparsely:
//   1. A counting pass per trial cell size: every face visits the cells of its bounding box that
//      its triangle really overlaps (triangle_overlaps_box) and bumps a counter in a concurrent
//      open-addressing table. Only counts are kept, no (cell, face) pairs.
//   2. The size search: faces per cell scale with cell area on a surface, so the size is scaled
//      by sqrt(0.9 * bound / max), within the bracket of the largest size that fits and the smallest that does not, until the fullest
//      cell holds between 80% and 100% of the bound, at most 8 sizes.
//   3. The final pass: the counted keys, sorted, are inserted one by one into the GridSlot table
//      (so its layout does not depend on thread timing), each cell gets its range of cell_faces,
//      a second parallel pass writes the face ids and each cell's range is sorted.

namespace tangible {
namespace {

constexpr std::uint32_t kMaxCellsPerAxis = 1u << 21;  // dims product < 2^63: keys never reach kEmptyCellKey
constexpr int kMaxSearchIterations = 8;
constexpr std::uint64_t kMaxPairsPerFace = 64;

// Where the cells lie: origin, cell size and dims, from the vertices' bounding box.
struct Layout {
  std::array<float, 3> origin{};
  float cell_size = 0;
  std::array<std::uint32_t, 3> dims{};

  double boundary(int axis, std::uint32_t k) const { return grid_boundary(origin[axis], cell_size, k); }
  std::uint64_t key(std::uint32_t x, std::uint32_t y, std::uint32_t z) const {
    return x + std::uint64_t{dims[0]} * (y + std::uint64_t{dims[1]} * z);
  }
};

struct MeshView {
  std::span<const float> positions;
  std::span<const std::uint32_t> faces;
  std::size_t face_count() const { return faces.size() / 3; }
  Vec3f vertex(std::uint32_t v) const { return {positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]}; }
};

// Cells per axis and an origin that put every vertex strictly inside the box, with at least a
// quarter cell of margin (dims = ceil(extent / size + 0.5), box centred on the vertices). A flat
// mesh (extent 0) gets one cell on that axis.
Layout make_layout(const Aabb& box, double cell_size) {
  Layout layout;
  layout.cell_size = static_cast<float>(cell_size);
  const double size = layout.cell_size;
  for (int axis = 0; axis < 3; ++axis) {
    const double lo = box.min[axis];
    const double hi = box.max[axis];
    const double cells = std::ceil((hi - lo) / size + 0.5);
    std::uint32_t n = static_cast<std::uint32_t>(std::clamp(cells, 1.0, static_cast<double>(kMaxCellsPerAxis)));
    float origin = static_cast<float>(0.5 * (lo + hi) - 0.5 * n * size);
    // Float rounding of the origin must not push a vertex onto or outside the box.
    while (!(grid_boundary(origin, layout.cell_size, 0) < lo))
      origin = std::nextafter(origin, -std::numeric_limits<float>::infinity());
    while (n < kMaxCellsPerAxis && !(grid_boundary(origin, layout.cell_size, n) > hi)) ++n;
    layout.origin[axis] = origin;
    layout.dims[axis] = n;
  }
  return layout;
}

// The smallest cell size for which make_layout stays within kMaxCellsPerAxis on every axis.
double min_cell_size(const Aabb& box) {
  const double extent = box.extent().cast<double>().maxCoeff();
  return extent / static_cast<double>(kMaxCellsPerAxis - 2);
}

// Cells [first, last] on one axis whose closed extent meets [lo, hi]; exact against the planes.
void cell_range(const Layout& layout, int axis, double lo, double hi, std::uint32_t& first, std::uint32_t& last) {
  const std::uint32_t top = layout.dims[axis] - 1;
  const double inv = 1.0 / static_cast<double>(layout.cell_size);
  const auto guess = [&](double x) {
    const double u = std::floor((x - layout.boundary(axis, 0)) * inv);
    return u <= 0.0 ? 0u : (u >= static_cast<double>(top) ? top : static_cast<std::uint32_t>(u));
  };
  first = guess(lo);
  while (first > 0 && layout.boundary(axis, first) >= lo) --first;
  while (first < top && layout.boundary(axis, first + 1) < lo) ++first;
  last = guess(hi);
  while (last < top && layout.boundary(axis, last + 1) <= hi) ++last;
  while (last > 0 && layout.boundary(axis, last) > hi) --last;
}

// Calls emit(key) for every cell whose closed box the face's closed triangle overlaps.
template <typename Emit>
void for_each_cell_of_face(const Layout& layout, const MeshView& mesh, std::size_t f, Emit&& emit) {
  const Vec3d a = mesh.vertex(mesh.faces[3 * f]).cast<double>();
  const Vec3d b = mesh.vertex(mesh.faces[3 * f + 1]).cast<double>();
  const Vec3d c = mesh.vertex(mesh.faces[3 * f + 2]).cast<double>();
  const Vec3d lo = a.cwiseMin(b).cwiseMin(c);
  const Vec3d hi = a.cwiseMax(b).cwiseMax(c);
  std::uint32_t first[3];
  std::uint32_t last[3];
  for (int axis = 0; axis < 3; ++axis) cell_range(layout, axis, lo[axis], hi[axis], first[axis], last[axis]);
  if (first[0] == last[0] && first[1] == last[1] && first[2] == last[2]) {
    // Inside one cell's box on every axis: the overlap test's first exact check says yes.
    emit(layout.key(first[0], first[1], first[2]));
    return;
  }
  // A cell holding a corner overlaps without further test (most cells of a small face); the
  // separating-axis test is set up only when a cell holds none.
  std::optional<TriangleBoxTest> triangle;
  const auto inside = [](const Vec3d& p, const Vec3d& lo_box, const Vec3d& hi_box) {
    return (p.array() >= lo_box.array()).all() && (p.array() <= hi_box.array()).all();
  };
  Vec3d cell_lo;
  Vec3d cell_hi;
  for (std::uint32_t z = first[2]; z <= last[2]; ++z) {
    cell_lo.z() = layout.boundary(2, z);
    cell_hi.z() = layout.boundary(2, z + 1);
    for (std::uint32_t y = first[1]; y <= last[1]; ++y) {
      cell_lo.y() = layout.boundary(1, y);
      cell_hi.y() = layout.boundary(1, y + 1);
      for (std::uint32_t x = first[0]; x <= last[0]; ++x) {
        cell_lo.x() = layout.boundary(0, x);
        cell_hi.x() = layout.boundary(0, x + 1);
        if (inside(a, cell_lo, cell_hi) || inside(b, cell_lo, cell_hi) || inside(c, cell_lo, cell_hi)) {
          emit(layout.key(x, y, z));
          continue;
        }
        if (!triangle) triangle.emplace(a, b, c);
        if (triangle->overlaps(cell_lo, cell_hi)) emit(layout.key(x, y, z));
      }
    }
  }
}

std::uint64_t next_power_of_two(std::uint64_t n) {
  std::uint64_t p = 1;
  while (p < n) p <<= 1;
  return p;
}

// Faces per cell for one layout, in a concurrent linear-probing table (keys and counts in two
// arrays, 12 bytes a slot; any capacity, so it can be sized tightly). Which slot a key lands in
// depends on thread timing; the set of (key, count) does not, nor does anything computed from it.
struct CellCounts {
  std::vector<std::uint64_t> keys;
  std::vector<std::uint32_t> counts;
  bool overflow = false;  // more than capacity / 2 cells: retry with a bigger table
  std::uint32_t max_count = 0;
  std::uint64_t pairs = 0;
  std::uint64_t cells = 0;

  // Home slot: the hash scaled to [0, capacity) (multiply-high, no division).
  static std::uint64_t home(std::uint64_t key, std::uint64_t capacity) {
    __extension__ using Wide = unsigned __int128;
    return static_cast<std::uint64_t>((static_cast<Wide>(grid_cell_hash(key)) * capacity) >> 64);
  }
  std::uint32_t count_of(std::uint64_t key) const {
    const std::uint64_t capacity = keys.size();
    for (std::uint64_t h = home(key, capacity);; h = h + 1 == capacity ? 0 : h + 1) {
      if (keys[h] == key) return counts[h];
      if (keys[h] == kEmptyCellKey) return 0;
    }
  }
};

// Cells of the faces' bounding boxes, summed over faces, stopping early past `limit`: a cheap
// guard run before a counting pass, which would take forever where cells are far smaller than
// some faces (the counting pass visits every one of them).
std::uint64_t candidate_cells(const Layout& layout, const MeshView& mesh, std::uint64_t limit) {
  const double inv = 1.0 / static_cast<double>(layout.cell_size);
  std::atomic<std::uint64_t> total{0};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mesh.face_count(), 16384), [&](const tbb::blocked_range<std::size_t>& r) {
    if (total.load(std::memory_order_relaxed) > limit) return;
    double local = 0;
    for (std::size_t f = r.begin(); f != r.end(); ++f) {
      const Vec3f a = mesh.vertex(mesh.faces[3 * f]), b = mesh.vertex(mesh.faces[3 * f + 1]),
                  c = mesh.vertex(mesh.faces[3 * f + 2]);
      const Vec3f lo = a.cwiseMin(b).cwiseMin(c), hi = a.cwiseMax(b).cwiseMax(c);
      double cells = 1;
      for (int axis = 0; axis < 3; ++axis) cells *= std::floor(double(hi[axis] - lo[axis]) * inv) + 2.0;
      local += cells;
    }
    total.fetch_add(static_cast<std::uint64_t>(std::min(local, 1e18)), std::memory_order_relaxed);
  });
  return total.load();
}

CellCounts count_cells(const Layout& layout, const MeshView& mesh, std::uint64_t capacity) {
  CellCounts out;
  assign_with_huge_pages(out.keys, capacity, kEmptyCellKey);
  assign_with_huge_pages(out.counts, capacity, std::uint32_t{0});
  const std::uint64_t limit = capacity / 2;
  std::atomic<std::uint64_t> occupied{0};
  std::atomic<bool> overflow{false};
  std::uint64_t* keys = out.keys.data();
  std::uint32_t* counts = out.counts.data();

  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mesh.face_count()), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t f = r.begin(); f != r.end(); ++f) {
      if (overflow.load(std::memory_order_relaxed)) return;
      for_each_cell_of_face(layout, mesh, f, [&](std::uint64_t key) {
        for (std::uint64_t h = CellCounts::home(key, capacity);; h = h + 1 == capacity ? 0 : h + 1) {
          std::atomic_ref<std::uint64_t> slot(keys[h]);
          std::uint64_t seen = slot.load(std::memory_order_relaxed);
          if (seen == kEmptyCellKey) {
            if (occupied.load(std::memory_order_relaxed) >= limit) {
              overflow.store(true, std::memory_order_relaxed);
              return;
            }
            if (slot.compare_exchange_strong(seen, key, std::memory_order_relaxed)) {
              occupied.fetch_add(1, std::memory_order_relaxed);
              seen = key;
            }
          }
          if (seen == key) {
            std::atomic_ref<std::uint32_t>(counts[h]).fetch_add(1, std::memory_order_relaxed);
            return;
          }
        }
      });
    }
  });
  out.overflow = overflow.load();
  if (out.overflow) return out;

  struct Sums {
    std::uint32_t max_count = 0;
    std::uint64_t pairs = 0;
  };
  const Sums sums = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, capacity), Sums{},
      [&](const tbb::blocked_range<std::size_t>& r, Sums s) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
          s.max_count = std::max(s.max_count, counts[i]);
          s.pairs += counts[i];
        }
        return s;
      },
      [](Sums x, const Sums& y) { return Sums{std::max(x.max_count, y.max_count), x.pairs + y.pairs}; });
  out.max_count = sums.max_count;
  out.pairs = sums.pairs;
  out.cells = occupied.load();
  return out;
}

// Counts with a table for about `expected_cells` (load 0.45), doubling it until the cells fit.
CellCounts count_cells_retrying(const Layout& layout, const MeshView& mesh, std::uint64_t expected_cells) {
  std::uint64_t capacity = std::max<std::uint64_t>(1024, expected_cells + expected_cells * 11 / 10);
  for (;;) {
    CellCounts counts = count_cells(layout, mesh, capacity);
    if (!counts.overflow) return counts;
    capacity *= 2;
  }
}

// A first cell size: twice the median edge length of (up to 2^18 evenly spaced) faces.
double median_edge_cell_size(const MeshView& mesh, const Aabb& box) {
  const std::size_t face_count = mesh.face_count();
  const std::size_t stride = std::max<std::size_t>(1, face_count >> 18);
  std::vector<float> lengths;
  lengths.reserve(3 * (face_count / stride + 1));
  for (std::size_t f = 0; f < face_count; f += stride) {
    const Vec3f a = mesh.vertex(mesh.faces[3 * f]);
    const Vec3f b = mesh.vertex(mesh.faces[3 * f + 1]);
    const Vec3f c = mesh.vertex(mesh.faces[3 * f + 2]);
    lengths.push_back((b - a).norm());
    lengths.push_back((c - b).norm());
    lengths.push_back((a - c).norm());
  }
  std::nth_element(lengths.begin(), lengths.begin() + static_cast<std::ptrdiff_t>(lengths.size() / 2), lengths.end());
  double size = 2.0 * lengths[lengths.size() / 2];
  if (!(size > 0.0) || !std::isfinite(size)) size = box.extent().cast<double>().maxCoeff();
  if (!(size > 0.0)) size = std::max(1e-6, 1e-3 * box.max.cwiseAbs().cast<double>().maxCoeff());
  return size;
}

// A first cell size aimed at the densest region, so the search starts near its answer: a cell
// of size s cut by a surface holds about 2 s^2 / a faces of area a (the plane's section of a
// cube is between s^2 and 1.7 s^2, plus the faces straddling its sides), and the densest
// region's faces have about the 2nd-percentile area.
double dense_region_cell_size(const MeshView& mesh, const Aabb& box, std::uint32_t target) {
  const std::size_t face_count = mesh.face_count();
  const std::size_t stride = std::max<std::size_t>(1, face_count >> 18);
  std::vector<double> areas;
  areas.reserve(face_count / stride + 1);
  for (std::size_t f = 0; f < face_count; f += stride) {
    const Vec3d a = mesh.vertex(mesh.faces[3 * f]).cast<double>();
    const Vec3d b = mesh.vertex(mesh.faces[3 * f + 1]).cast<double>();
    const Vec3d c = mesh.vertex(mesh.faces[3 * f + 2]).cast<double>();
    const double area = 0.5 * (b - a).cross(c - a).norm();
    if (area > 0) areas.push_back(area);
  }
  if (areas.empty()) return median_edge_cell_size(mesh, box);
  const auto nth = areas.begin() + static_cast<std::ptrdiff_t>(areas.size() / 50);
  std::nth_element(areas.begin(), nth, areas.end());
  const double size = std::sqrt(0.9 * double(target) * *nth / 2.0);
  return std::isfinite(size) && size > 0 ? size : median_edge_cell_size(mesh, box);
}

// The largest number of faces sharing one vertex: a cell holding that vertex holds them all,
// whatever its size, so the search cannot go below it.
std::uint32_t max_faces_on_a_vertex(const MeshView& mesh) {
  std::vector<std::uint32_t> incident(mesh.positions.size() / 3, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mesh.faces.size()), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i)
      std::atomic_ref<std::uint32_t>(incident[mesh.faces[i]]).fetch_add(1, std::memory_order_relaxed);
  });
  return incident.empty() ? 0 : *std::max_element(incident.begin(), incident.end());
}

double total_area(const MeshView& mesh) {
  return tbb::parallel_deterministic_reduce(
      tbb::blocked_range<std::size_t>(0, mesh.face_count(), 4096), 0.0,
      [&](const tbb::blocked_range<std::size_t>& r, double sum) {
        for (std::size_t f = r.begin(); f != r.end(); ++f) {
          const Vec3d a = mesh.vertex(mesh.faces[3 * f]).cast<double>();
          const Vec3d b = mesh.vertex(mesh.faces[3 * f + 1]).cast<double>();
          const Vec3d c = mesh.vertex(mesh.faces[3 * f + 2]).cast<double>();
          sum += 0.5 * (b - a).cross(c - a).norm();
        }
        return sum;
      },
      [](double x, double y) { return x + y; });
}

struct Storage {
  std::vector<GridSlot> slots;
  std::vector<std::uint32_t> cell_faces;
};

// Step 3: the GridSlot table and cell_faces from the counts of the chosen layout.
UniformGrid assemble(const Layout& layout, const MeshView& mesh, CellCounts counts) {
  // The cells in key order with their counts, then the counting table goes before the slots
  // are allocated.
  std::vector<std::uint64_t> cell_keys;
  cell_keys.reserve(counts.cells);
  for (std::uint64_t key : counts.keys)
    if (key != kEmptyCellKey) cell_keys.push_back(key);
  tbb::parallel_sort(cell_keys.begin(), cell_keys.end());
  std::vector<std::uint32_t> cell_counts(cell_keys.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cell_keys.size()), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) cell_counts[i] = counts.count_of(cell_keys[i]);
  });
  const std::uint32_t max_count = counts.max_count;
  const std::uint64_t pairs = counts.pairs;
  counts = CellCounts{};

  auto storage = std::make_shared<Storage>();
  const std::uint64_t capacity = next_power_of_two(std::max<std::uint64_t>(2, 2 * cell_keys.size()));
  const std::uint64_t mask = capacity - 1;
  assign_with_huge_pages(storage->slots, capacity, GridSlot{kEmptyCellKey, 0, 0});
  std::uint64_t begin = 0;
  // Serial, in key order: the table's layout is a function of the key set alone, and cells
  // close in x, y, z get close ranges of cell_faces.
  for (std::size_t i = 0; i < cell_keys.size(); ++i) {
    std::uint64_t h = grid_cell_hash(cell_keys[i]) & mask;
    while (storage->slots[h].key != kEmptyCellKey) h = (h + 1) & mask;
    storage->slots[h] = GridSlot{cell_keys[i], static_cast<std::uint32_t>(begin), 0};  // count fills below
    begin += cell_counts[i];
  }
  assert(begin == pairs && begin <= std::numeric_limits<std::uint32_t>::max());
  (void)pairs;
  const std::size_t cell_count = cell_keys.size();
  std::vector<std::uint64_t>().swap(cell_keys);
  std::vector<std::uint32_t>().swap(cell_counts);
  resize_with_huge_pages(storage->cell_faces, begin);

  GridSlot* slots = storage->slots.data();
  std::uint32_t* cell_faces = storage->cell_faces.data();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mesh.face_count()), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t f = r.begin(); f != r.end(); ++f) {
      for_each_cell_of_face(layout, mesh, f, [&](std::uint64_t key) {
        std::uint64_t h = grid_cell_hash(key) & mask;
        while (slots[h].key != key) h = (h + 1) & mask;
        const std::uint32_t k = std::atomic_ref<std::uint32_t>(slots[h].count).fetch_add(1, std::memory_order_relaxed);
        cell_faces[slots[h].begin + k] = static_cast<std::uint32_t>(f);
      });
    }
  });
  // Threads wrote each cell's faces in any order: sort them, so the result is deterministic.
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, capacity, 1024), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i)
      if (slots[i].key != kEmptyCellKey && slots[i].count > 1)
        std::sort(cell_faces + slots[i].begin, cell_faces + slots[i].begin + slots[i].count);
  });

  UniformGrid::Arrays arrays;
  arrays.slots = storage->slots;
  arrays.cell_faces = storage->cell_faces;
  arrays.origin = layout.origin;
  arrays.cell_size = layout.cell_size;
  arrays.dims = layout.dims;
  arrays.max_faces_per_cell = max_count;
  arrays.nonempty_cells = static_cast<std::uint32_t>(cell_count);
  return UniformGrid(arrays, std::move(storage));
}

}  // namespace

bool UniformGrid::cell_of(const Vec3f& p, CellCoord& out) const noexcept {
  std::uint32_t cell[3];
  for (int axis = 0; axis < 3; ++axis) {
    const std::uint32_t n = a_.dims[axis];
    if (n == 0) return false;
    const double x = p[axis];
    const double lo = grid_boundary(a_.origin[axis], a_.cell_size, 0);
    if (!(x >= lo && x <= grid_boundary(a_.origin[axis], a_.cell_size, n))) return false;  // NaN too
    const double u = std::floor((x - lo) / static_cast<double>(a_.cell_size));
    std::uint32_t i = u <= 0.0 ? 0u : (u >= static_cast<double>(n - 1) ? n - 1 : static_cast<std::uint32_t>(u));
    // Half-open cells [boundary(i), boundary(i + 1)), decided exactly; the far face joins the last.
    while (i > 0 && x < grid_boundary(a_.origin[axis], a_.cell_size, i)) --i;
    while (i + 1 < n && x >= grid_boundary(a_.origin[axis], a_.cell_size, i + 1)) ++i;
    cell[axis] = i;
  }
  out = CellCoord{cell[0], cell[1], cell[2]};
  return true;
}

std::span<const FaceId> UniformGrid::faces_in_cell(const CellCoord& c) const noexcept {
  if (a_.slots.empty() || c.x >= a_.dims[0] || c.y >= a_.dims[1] || c.z >= a_.dims[2]) return {};
  const std::uint64_t key = cell_key(c);
  const std::uint64_t mask = a_.slots.size() - 1;
  for (std::uint64_t h = grid_cell_hash(key) & mask;; h = (h + 1) & mask) {
    const GridSlot& slot = a_.slots[h];
    if (slot.key == key) return a_.cell_faces.subspan(slot.begin, slot.count);
    if (slot.key == kEmptyCellKey) return {};
  }
}

void UniformGrid::cell_bounds(const CellCoord& c, Vec3d& lo, Vec3d& hi) const noexcept {
  const std::uint32_t index[3] = {c.x, c.y, c.z};
  for (int axis = 0; axis < 3; ++axis) {
    lo[axis] = grid_boundary(a_.origin[axis], a_.cell_size, index[axis]);
    hi[axis] = grid_boundary(a_.origin[axis], a_.cell_size, index[axis] + 1);
  }
}

Vec3f UniformGrid::cell_min(const CellCoord& c) const noexcept {
  Vec3d lo;
  Vec3d hi;
  cell_bounds(c, lo, hi);
  return lo.cast<float>();
}

Vec3f UniformGrid::cell_max(const CellCoord& c) const noexcept {
  Vec3d lo;
  Vec3d hi;
  cell_bounds(c, lo, hi);
  return hi.cast<float>();
}

UniformGrid build_uniform_grid(std::span<const float> positions, std::span<const std::uint32_t> faces,
                               const GridBuildOptions& options, GridBuildReport* report) {
  GridBuildReport local_report;
  GridBuildReport& rep = report ? *report : local_report;
  rep = GridBuildReport{};
  const MeshView mesh{positions, faces};
  const std::size_t face_count = mesh.face_count();
  assert(faces.size() % 3 == 0 && positions.size() % 3 == 0);
  if (face_count == 0) return UniformGrid();

  // The box of the referenced vertices only.
  Aabb box = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, faces.size()), Aabb{},
      [&](const tbb::blocked_range<std::size_t>& r, Aabb b) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
          assert(faces[i] < positions.size() / 3);
          b.extend(mesh.vertex(faces[i]));
        }
        return b;
      },
      [](Aabb x, const Aabb& y) { x.extend(y); return x; });

  double floor_size = min_cell_size(box);
  const std::uint64_t max_pairs =
      std::min<std::uint64_t>(kMaxPairsPerFace * face_count, std::numeric_limits<std::uint32_t>::max());
  const double area = total_area(mesh);
  // Nonempty cells of size s on a surface of area A: about 2 A / s^2, plus the faces that
  // each sit in a cell of their own; only sizes the first table (retries double it).
  const auto expected_cells = [&](double s) {
    return static_cast<std::uint64_t>(std::min(2.0 * area / (s * s) + 1.0, static_cast<double>(max_pairs))) +
           face_count / 4;
  };

  if (options.cell_size > 0) {
    double size = std::max<double>(options.cell_size, floor_size);
    for (;;) {
      const Layout layout = make_layout(box, size);
      CellCounts counts = count_cells_retrying(layout, mesh, expected_cells(layout.cell_size));
      ++rep.iterations;
      // cell_faces offsets are 32-bit: a size too fine for that grows until the pairs fit.
      if (counts.pairs > std::numeric_limits<std::uint32_t>::max()) {
        size *= 2;
        continue;
      }
      rep.bound_reached = counts.max_count <= options.max_faces_per_cell;
      rep.mean_faces_per_nonempty_cell =
          counts.cells ? static_cast<double>(counts.pairs) / static_cast<double>(counts.cells) : 0.0;
      return assemble(layout, mesh, std::move(counts));
    }
  }

  // The size search (step 2). The target is the bound, or the most faces on one vertex when
  // that is more: no cell size gets a cell below it.
  const std::uint32_t bound = std::max<std::uint32_t>(1, options.max_faces_per_cell);
  // A vertex with many faces puts them all in one cell, plus its neighbours' faces: the
  // target leaves that a quarter more room instead of chasing it with ever smaller cells.
  const std::uint32_t vertex_faces = max_faces_on_a_vertex(mesh);
  const std::uint32_t target = std::max(bound, vertex_faces > bound ? vertex_faces + vertex_faces / 4 : bound);
  const double ceiling_size = std::max(2.0 * box.extent().cast<double>().maxCoeff(), floor_size);
  // Not below a quarter of the median-edge size: smaller starts cost many candidate cells.
  const double edge_size = median_edge_cell_size(mesh, box);
  double size = std::clamp(std::max(dense_region_cell_size(mesh, box, target), 0.25 * edge_size), floor_size, ceiling_size);

  // What to build: the largest size within the target, or, while none is, the fewest faces
  // in the fullest cell (ties: the larger size). Only the latest trial's table is kept, so a
  // best trial that is not the latest is counted again at the end.
  struct Outcome {
    double size = 0;
    std::uint32_t max_count = 0;
    std::uint64_t pairs = 0;
    std::uint64_t cells = 0;
  };
  Outcome best;
  bool have_best = false;
  bool best_fits = false;
  CellCounts latest;
  double latest_size = 0;
  double largest_fit = 0;  // the bracket of sizes: [largest_fit, smallest_miss]
  double smallest_miss = std::numeric_limits<double>::infinity();
  std::uint32_t smallest_miss_max = 0;
  int stalls = 0;
  bool outlier_limited = false;
  struct Trial {
    double size;
    std::uint32_t max_count;
    std::uint64_t pairs, cells;
  };
  std::vector<Trial> trials;
  // Cells of the next trial: the latest trial's, scaled by area.
  const auto cells_expected_at = [&](double s) {
    if (latest_size <= 0) return expected_cells(s);
    const double scaled = static_cast<double>(latest.cells) * (latest_size / s) * (latest_size / s);
    return static_cast<std::uint64_t>(std::min(scaled, static_cast<double>(max_pairs))) + 1;
  };
  for (int iteration = 0; iteration < kMaxSearchIterations || !have_best; ++iteration) {
    const Layout layout = make_layout(box, size);
    const double tried = layout.cell_size;
    const std::uint64_t expected = cells_expected_at(tried);
    latest = CellCounts{};  // one counting table at a time
    if (candidate_cells(layout, mesh, 8 * max_pairs) > 8 * max_pairs) {
      // Far too fine for some faces: grow without counting (see the pairs limit below).
      ++rep.iterations;
      floor_size = std::max(floor_size, 2.0 * tried);
      size = floor_size;
      latest_size = 0;
      continue;
    }
    latest = count_cells_retrying(layout, mesh, expected);
    latest_size = tried;
    ++rep.iterations;
    const std::uint32_t m = std::max(1u, latest.max_count);
    const std::uint64_t pairs = latest.pairs;
    if (pairs > max_pairs) {
      // Too fine for memory (cells much smaller than some faces): pairs grow about as
      // 1 / size^2, so grow past the limit and never come back below this size.
      floor_size = std::max(floor_size, tried * 1.1 * std::sqrt(static_cast<double>(pairs) / static_cast<double>(max_pairs)));
      size = std::max(floor_size, 2.0 * tried);
      if (have_best && best_fits) break;
      continue;
    }
    trials.push_back({tried, latest.max_count, pairs, latest.cells});
    const bool fits = m <= target;
    if (!have_best || (fits && (!best_fits || tried > best.size)) || (!fits && !best_fits && m < best.max_count)) {
      best = Outcome{tried, latest.max_count, pairs, latest.cells};
      have_best = true;
      best_fits = fits;
    }
    if (fits) {
      largest_fit = std::max(largest_fit, tried);
    } else if (tried < smallest_miss) {
      // On a surface the fullest cell shrinks with the cell's area. Where a smaller size
      // barely lowers it (overlapping sheets, coincident or needle faces meeting at a point),
      // a few outlier cells, not the surface density, set the max: smaller cells would
      // multiply the memory for nothing, so the search stops (the largest size with about
      // the lowest max is then built, and bound_reached reports the miss).
      if (smallest_miss_max > 0) {
        const double predicted = smallest_miss_max * (tried / smallest_miss) * (tried / smallest_miss);
        if (m > 0.5 * (smallest_miss_max + predicted) && ++stalls >= 1) {
          outlier_limited = true;
          break;
        }
      }
      smallest_miss = tried;
      smallest_miss_max = m;
    }
    // Close enough: within 80% of the target, or the bracket is narrow, or at the ceiling.
    if (largest_fit > 0 && (5 * std::uint64_t{best.max_count} >= 4 * std::uint64_t{target} ||
                            smallest_miss < 1.05 * largest_fit || largest_fit >= ceiling_size))
      break;
    // Faces per cell go as cell area on a surface: aim at 90% of the target.
    double next = tried * std::sqrt(0.9 * target / m);
    next = std::clamp(next, std::max(floor_size, tried / 16), std::min(ceiling_size, 4 * tried));
    if (largest_fit > 0 && smallest_miss < std::numeric_limits<double>::infinity() &&
        !(next > largest_fit && next < smallest_miss))
      next = std::sqrt(largest_fit * smallest_miss);  // keep inside the bracket
    if (next == tried || (!fits && !(next < tried))) break;  // at the floor
    size = next;
  }
  if (outlier_limited && !best_fits) {
    // The largest size whose max is within 10% of the lowest max seen.
    std::uint32_t lowest = ~0u;
    for (const Trial& t : trials) lowest = std::min(lowest, t.max_count);
    for (const Trial& t : trials)
      if (10 * std::uint64_t{t.max_count} <= 11 * std::uint64_t{lowest} && t.size > best.size)
        best = Outcome{t.size, t.max_count, t.pairs, t.cells};
  }
  rep.bound_reached = best.max_count <= bound;
  rep.mean_faces_per_nonempty_cell =
      best.cells ? static_cast<double>(best.pairs) / static_cast<double>(best.cells) : 0.0;
  const Layout layout = make_layout(box, best.size);
  if (latest_size != best.size) {
    latest = CellCounts{};
    latest = count_cells_retrying(layout, mesh, best.cells);
  }
  return assemble(layout, mesh, std::move(latest));
}

}  // namespace tangible
