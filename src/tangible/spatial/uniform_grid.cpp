#include "tangible/spatial/uniform_grid.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cassert>
#include <cmath>
#include <limits>
#include <new>
#include <type_traits>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>

#include "tangible/core/huge_pages.h"
#include "tangible/spatial/tri_box_overlap.h"

// The uniform grid of paper Sec. 3.2 ("the size of the cell is determined by the highest local
// density of the mesh ... we identify the largest number of polygons in one cell ... and adjust
// the cell size based on this number"), made two-level and sparse so that the densest spot
// does not set the cell size of the whole mesh:
//   1. The top cell size from the typical density: s = sqrt(aim * a), a the median face area
//      (a cell cut by the surface holds about s^2 / a faces, counting those that straddle its
//      sides). One counting pass (every face bumps a concurrent open-addressing counter for
//      each top cell its triangle really overlaps); while the counted mean per non-empty cell
//      is off the aim by more than 1.4x the size is rescaled by (aim / mean)^(1/2) (then by the
//      exponent fitted to the last two passes) and counted again, at most 3 times.
//      The aim, bound / 4 = 16 faces per non-empty top cell, keeps the entries per face and
//      the table small, with few enough cells above the bound that refining them stays a small
//      part of the build. Why 16: docs/experiments/2026-12-two-level-grid.md.
//   2. The top level: counted keys, sorted, go one by one into the GridSlot table (its layout
//      a function of the key set), a parallel pass writes the face ids, each cell's run sorted.
//      The fill does not test triangles again: the counting pass leaves each face's cells as a
//      2 x 2 x 2 block mask (CellCounts::face_cells). Both passes probe their tables in
//      prefetched batches, so the cache misses of random slots overlap.
//   3. Every top cell over the bound is refined on its own (in parallel over such cells):
//      r = 2, 4, .. 32 sub-cells per axis, each of its faces tested against the sub-cells of
//      its bounding box, until every sub-cell holds <= bound faces, the most faces on one
//      vertex (no refinement gets under that), or a doubling of r no longer lowers the fullest
//      sub-cell (coincident faces). Its sub-cells are stored densely (r^3 + 1 offsets).
//   4. The final cell_faces: cells in key order, each unrefined cell's run or a refined cell's
//      sub-cell runs, so the bytes are the same whatever the number of threads.
namespace tangible {
namespace {

constexpr std::uint32_t kMaxCellsPerAxis = 1u << 21;  // dims product < 2^63: keys never reach kEmptyCellKey
constexpr int kMaxSearchIterations = 8;
constexpr std::uint64_t kMaxPairsPerFace = 64;
constexpr int kMaxRescales = 3;  // counting passes after the first, to bring the mean near the aim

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

// The boundaries of one level's lattice (grid_boundary with `level`) and the index range the
// faces are limited to: the whole grid for the top level, one top cell for its sub-cells.
// boundary() is grid_boundary(origin, cell_size, level, k), with the leaf size computed once.
struct Lattice {
  std::array<float, 3> origin{};
  double size = 0;      // grid_leaf_size(cell_size, level)
  double inv_size = 0;  // 1 / size, for first guesses only
  std::uint64_t first[3] = {0, 0, 0};
  std::uint64_t last[3] = {0, 0, 0};

  Lattice(const std::array<float, 3>& origin_in, float cell_size, std::uint32_t level)
      : origin(origin_in), size(grid_leaf_size(cell_size, level)), inv_size(1.0 / size) {}
  double boundary(int axis, std::uint64_t k) const { return grid_leaf_boundary(origin[axis], size, k); }
};

Lattice top_lattice(const Layout& layout) {
  Lattice l(layout.origin, layout.cell_size, 0);
  for (int axis = 0; axis < 3; ++axis) l.last[axis] = layout.dims[axis] - 1;
  return l;
}

// Cells [first, last] on one axis whose closed extent meets [lo, hi]; exact against the planes.
void cell_range(const Lattice& lattice, int axis, double lo, double hi, std::uint64_t& first, std::uint64_t& last) {
  const std::uint64_t bottom = lattice.first[axis];
  const std::uint64_t top = lattice.last[axis];
  const auto guess = [&](double x) {
    const double u = std::floor((x - lattice.boundary(axis, 0)) * lattice.inv_size);
    return u <= static_cast<double>(bottom) ? bottom
                                            : (u >= static_cast<double>(top) ? top : static_cast<std::uint64_t>(u));
  };
  first = guess(lo);
  while (first > bottom && lattice.boundary(axis, first) >= lo) --first;
  while (first < top && lattice.boundary(axis, first + 1) < lo) ++first;
  last = guess(hi);
  while (last < top && lattice.boundary(axis, last + 1) <= hi) ++last;
  while (last > bottom && lattice.boundary(axis, last) > hi) --last;
}

// A convex polygon: a triangle clipped by at most four axis-aligned planes (7 corners when exact;
// rounding in the clips can add a few, hence the room).
struct ClipPolygon {
  static constexpr int kCapacity = 16;
  std::array<Vec3d, kCapacity> corner;
  int count = 0;
};

// The part of `in` on the side of the plane p[axis] = bound where sign * (p[axis] - bound) >= 0
// (Sutherland-Hodgman); points made on the plane get exactly `bound` on that axis.
void clip_half_space(const ClipPolygon& in, int axis, double bound, double sign, ClipPolygon& out) {
  out.count = 0;
  for (int i = 0; i < in.count; ++i) {
    const Vec3d& s = in.corner[i];
    const Vec3d& e = in.corner[(i + 1) % in.count];
    const double ds = sign * (s[axis] - bound), de = sign * (e[axis] - bound);
    if (ds >= 0 && out.count < ClipPolygon::kCapacity) out.corner[out.count++] = s;
    if ((ds >= 0) != (de >= 0) && out.count < ClipPolygon::kCapacity) {
      Vec3d q = s + (ds / (ds - de)) * (e - s);
      q[axis] = bound;
      out.corner[out.count++] = q;
    }
  }
}

// The part of `in` within lo <= p[axis] <= hi.
void clip_to_slab(const ClipPolygon& in, int axis, double lo, double hi, ClipPolygon& out) {
  ClipPolygon above;
  clip_half_space(in, axis, lo, 1, above);
  clip_half_space(above, axis, hi, -1, out);
}

// The cells [first, last] on `axis` whose extent meets the polygon's there widened by `margin`,
// within the triangle's own [lo, hi] on that axis.
void polygon_cell_range(const Lattice& lattice, const ClipPolygon& p, int axis, double margin, double lo, double hi,
                        std::uint64_t& first, std::uint64_t& last) {
  double a = p.corner[0][axis], b = a;
  for (int i = 1; i < p.count; ++i) a = std::min(a, p.corner[i][axis]), b = std::max(b, p.corner[i][axis]);
  cell_range(lattice, axis, std::max(a - margin, lo), std::min(b + margin, hi), first, last);
}

// A triangle whose box spans more cells than this has its candidate cells found by clipping it
// to each slab and column of cells, so the cells it is tested against grow with the cells it
// crosses, not with its box's volume (a long thin wall crosses few of its box's cells).
constexpr std::uint64_t kSlabCandidateCells = 64;

// Calls emit(x, y, z) (lattice indices) for every cell of the lattice's range whose closed box
// the closed triangle a, b, c overlaps, in increasing z, then y, then x.
template <typename Emit>
void for_each_cell_of_triangle(const Lattice& lattice, const Vec3d& a, const Vec3d& b, const Vec3d& c, Emit&& emit) {
  const Vec3d lo = a.cwiseMin(b).cwiseMin(c);
  const Vec3d hi = a.cwiseMax(b).cwiseMax(c);
  std::uint64_t first[3];
  std::uint64_t last[3];
  for (int axis = 0; axis < 3; ++axis) cell_range(lattice, axis, lo[axis], hi[axis], first[axis], last[axis]);
  if (first[0] == last[0] && first[1] == last[1] && first[2] == last[2]) {
    // One cell on every axis: a corner of the triangle lies in it (the whole grid's box holds
    // the triangle; a top cell's sub-range is only asked for faces overlapping the top cell,
    // whose overlap with it then lies in this one sub-cell).
    emit(first[0], first[1], first[2]);
    return;
  }
  // A cell holding a corner overlaps without further test (most cells of a small face); the
  // separating-axis test is set up only when a cell holds none.
  // Not std::optional: that zeroes its 770 bytes for every face, most of which never need it.
  union LazyTest {
    LazyTest() {}
    TriangleBoxTest test;
  } triangle;
  static_assert(std::is_trivially_destructible_v<TriangleBoxTest>);
  bool made = false;
  const auto inside = [](const Vec3d& p, const Vec3d& lo_box, const Vec3d& hi_box) {
    return (p.array() >= lo_box.array()).all() && (p.array() <= hi_box.array()).all();
  };
  Vec3d cell_lo;
  Vec3d cell_hi;
  // The exact test of cell (x, y, z), whose z and y bounds are already in cell_lo / cell_hi.
  const auto test_row = [&](std::uint64_t x0, std::uint64_t x1, std::uint64_t y, std::uint64_t z) {
    for (std::uint64_t x = x0; x <= x1; ++x) {
      cell_lo.x() = lattice.boundary(0, x);
      cell_hi.x() = lattice.boundary(0, x + 1);
      if (inside(a, cell_lo, cell_hi) || inside(b, cell_lo, cell_hi) || inside(c, cell_lo, cell_hi)) {
        emit(x, y, z);
        continue;
      }
      if (!made) {
        new (&triangle.test) TriangleBoxTest(a, b, c);
        made = true;
      }
      if (triangle.test.overlaps(cell_lo, cell_hi)) emit(x, y, z);
    }
  };
  const std::uint64_t box_cells = (last[0] - first[0] + 1) * (last[1] - first[1] + 1) * (last[2] - first[2] + 1);
  if (box_cells <= kSlabCandidateCells) {
    for (std::uint64_t z = first[2]; z <= last[2]; ++z) {
      cell_lo.z() = lattice.boundary(2, z);
      cell_hi.z() = lattice.boundary(2, z + 1);
      for (std::uint64_t y = first[1]; y <= last[1]; ++y) {
        cell_lo.y() = lattice.boundary(1, y);
        cell_hi.y() = lattice.boundary(1, y + 1);
        test_row(first[0], last[0], y, z);
      }
    }
    return;
  }
  // Candidates by clipping: the triangle's part in each z slab, that part's in each y column;
  // the slabs are widened by a margin far above the clipping's rounding (which grows with the
  // coordinates, not the cell), so no overlapping cell is left out, and every candidate still
  // gets the exact test above: the cells emitted are the same as the loop over the whole box
  // would emit, in the same order.
  const double margin =
      1e-3 * lattice.size + 1e-9 * std::max({lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff(), 1.0});
  ClipPolygon tri;
  tri.corner[0] = a, tri.corner[1] = b, tri.corner[2] = c;
  tri.count = 3;
  ClipPolygon slab, column;
  for (std::uint64_t z = first[2]; z <= last[2]; ++z) {
    cell_lo.z() = lattice.boundary(2, z);
    cell_hi.z() = lattice.boundary(2, z + 1);
    clip_to_slab(tri, 2, cell_lo.z() - margin, cell_hi.z() + margin, slab);
    if (slab.count == 0) continue;
    std::uint64_t y0, y1;
    polygon_cell_range(lattice, slab, 1, margin, lo.y(), hi.y(), y0, y1);
    for (std::uint64_t y = std::max(y0, first[1]); y <= std::min(y1, last[1]); ++y) {
      cell_lo.y() = lattice.boundary(1, y);
      cell_hi.y() = lattice.boundary(1, y + 1);
      clip_to_slab(slab, 1, cell_lo.y() - margin, cell_hi.y() + margin, column);
      if (column.count == 0) continue;
      std::uint64_t x0, x1;
      polygon_cell_range(lattice, column, 0, margin, lo.x(), hi.x(), x0, x1);
      test_row(std::max(x0, first[0]), std::min(x1, last[0]), y, z);
    }
  }
}

// Calls emit(x, y, z) for every top cell whose closed box the face's closed triangle overlaps.
template <typename Emit>
void for_each_cell_of_face(const Lattice& lattice, const MeshView& mesh, std::size_t f, Emit&& emit) {
  for_each_cell_of_triangle(lattice, mesh.vertex(mesh.faces[3 * f]).cast<double>(),
                            mesh.vertex(mesh.faces[3 * f + 1]).cast<double>(),
                            mesh.vertex(mesh.faces[3 * f + 2]).cast<double>(), emit);
}

// The same, emit(key).
template <typename Emit>
void for_each_cell_of_face(const Layout& layout, const Lattice& lattice, const MeshView& mesh, std::size_t f,
                           Emit&& emit) {
  for_each_cell_of_face(lattice, mesh, f, [&](std::uint64_t x, std::uint64_t y, std::uint64_t z) {
    emit(x + std::uint64_t{layout.dims[0]} * (y + std::uint64_t{layout.dims[1]} * z));
  });
}

// The face cell code of CellCounts::face_cells: keys below 2^56 leave the top byte for the mask.
constexpr int kFaceCellMaskShift = 56;
bool fits_face_cell_code(const Layout& layout) {
  return static_cast<double>(layout.dims[0]) * layout.dims[1] * layout.dims[2] <
         static_cast<double>(std::uint64_t{1} << kFaceCellMaskShift);
}

// The cells of one face as they are emitted, coded when they fit a 2 x 2 x 2 block.
struct CellBlock {
  static constexpr int kMax = 8;
  std::uint64_t cell[kMax][3];
  int n = 0;

  void add(std::uint64_t x, std::uint64_t y, std::uint64_t z) {
    if (n < kMax) {
      cell[n][0] = x;
      cell[n][1] = y;
      cell[n][2] = z;
    }
    ++n;
  }
  std::uint64_t code(const Layout& layout) const {
    if (n == 0 || n > kMax) return 0;
    std::uint64_t lo[3] = {cell[0][0], cell[0][1], cell[0][2]};
    for (int i = 1; i < n; ++i)
      for (int axis = 0; axis < 3; ++axis) lo[axis] = std::min(lo[axis], cell[i][axis]);
    std::uint64_t mask = 0;
    for (int i = 0; i < n; ++i) {
      const std::uint64_t dx = cell[i][0] - lo[0], dy = cell[i][1] - lo[1], dz = cell[i][2] - lo[2];
      if (dx > 1 || dy > 1 || dz > 1) return 0;
      mask |= std::uint64_t{1} << (dx + 2 * dy + 4 * dz);
    }
    return mask << kFaceCellMaskShift |
           (lo[0] + std::uint64_t{layout.dims[0]} * (lo[1] + std::uint64_t{layout.dims[1]} * lo[2]));
  }
};

// Calls emit(key) for the cells of a face code (nonzero); the same set as for_each_cell_of_face.
template <typename Emit>
void for_each_cell_of_code(const Layout& layout, std::uint64_t code, Emit&& emit) {
  const std::uint64_t base = code & ((std::uint64_t{1} << kFaceCellMaskShift) - 1);
  const std::uint64_t step_y = layout.dims[0], step_z = std::uint64_t{layout.dims[0]} * layout.dims[1];
  for (std::uint64_t mask = code >> kFaceCellMaskShift; mask != 0; mask &= mask - 1) {
    const int bit = std::countr_zero(mask);
    emit(base + static_cast<std::uint64_t>(bit & 1) + ((bit >> 1) & 1) * step_y + ((bit >> 2) & 1) * step_z);
  }
}

std::uint64_t next_power_of_two(std::uint64_t n) {
  std::uint64_t p = 1;
  while (p < n) p <<= 1;
  return p;
}

// Faces per cell for one layout, in a concurrent linear-probing table (key and count in one
// 16-byte slot, so an insertion misses the cache once; any capacity, so it can be sized
// tightly). Which slot a key lands in depends on thread timing; the set of (key, count) does
// not, nor does anything computed from it.
struct CountSlot {
  std::uint64_t key;
  std::uint32_t count;
  std::uint32_t unused;
};

struct CellCounts {
  std::vector<CountSlot> slots;
  // Per face, the cells the counting pass found, for the fill pass to reuse without testing
  // the triangle again: mask << 56 | key of the lowest cell, bit dx + 2 dy + 4 dz of the mask
  // set for cell (x + dx, y + dy, z + dz), when the face's cells fit in a 2 x 2 x 2 block
  // (almost all faces, cells being several faces wide); 0 otherwise (the fill tests again).
  // Empty when keys need more than 56 bits.
  std::unique_ptr<std::uint64_t[]> face_cells;
  bool overflow = false;  // more than capacity / 2 cells: retry with a bigger table
  std::uint32_t max_count = 0;
  std::uint64_t pairs = 0;
  std::uint64_t cells = 0;

  // Home slot: the hash scaled to [0, capacity) (multiply-high, no division).
  static std::uint64_t home(std::uint64_t key, std::uint64_t capacity) {
    __extension__ using Wide = unsigned __int128;
    return static_cast<std::uint64_t>((static_cast<Wide>(grid_cell_hash(key)) * capacity) >> 64);
  }
};

// Probing a hash table costs a cache miss per key; keys are gathered in batches of this many
// and their slots prefetched before the first is probed, so the misses overlap.
constexpr std::size_t kProbeBatch = 32;
// A counted key merges with the same key among the last few pending ones (consecutive faces).
constexpr std::size_t kMergeWindow = 4;

// Cells of the faces' bounding boxes, summed over faces, stopping early past `limit`: a cheap
// guard run before a counting pass, which would take forever where cells are far smaller than
// some faces (the counting pass visits every one of them).
std::uint64_t candidate_cells(const Layout& layout, const MeshView& mesh, std::uint64_t limit) {
  const double inv = 1.0 / static_cast<double>(layout.cell_size);
  std::atomic<std::uint64_t> total{0};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mesh.face_count(), 16384),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      if (total.load(std::memory_order_relaxed) > limit) return;
                      double local = 0;
                      for (std::size_t f = r.begin(); f != r.end(); ++f) {
                        const Vec3f a = mesh.vertex(mesh.faces[3 * f]), b = mesh.vertex(mesh.faces[3 * f + 1]),
                                    c = mesh.vertex(mesh.faces[3 * f + 2]);
                        const Vec3f lo = a.cwiseMin(b).cwiseMin(c), hi = a.cwiseMax(b).cwiseMax(c);
                        double cells = 1;
                        for (int axis = 0; axis < 3; ++axis)
                          cells *= std::floor(double(hi[axis] - lo[axis]) * inv) + 2.0;
                        local += cells;
                      }
                      total.fetch_add(static_cast<std::uint64_t>(std::min(local, 1e18)), std::memory_order_relaxed);
                    });
  return total.load();
}

CellCounts count_cells(const Layout& layout, const MeshView& mesh, std::uint64_t capacity) {
  CellCounts out;
  assign_with_huge_pages(out.slots, capacity, CountSlot{kEmptyCellKey, 0, 0});
  const std::uint64_t limit = capacity / 2;
  std::atomic<std::uint64_t> occupied{0};
  std::atomic<bool> overflow{false};
  CountSlot* slots = out.slots.data();
  const Lattice lattice = top_lattice(layout);
  const bool coded = fits_face_cell_code(layout);
  if (coded) {
    // Not value-initialized: the pass below writes every entry, first touch spread over the threads.
    out.face_cells.reset(new std::uint64_t[mesh.face_count()]);
    advise_huge_pages(out.face_cells.get(), mesh.face_count() * sizeof(std::uint64_t));
  }
  std::uint64_t* face_cells = out.face_cells.get();

  const auto insert = [&](std::uint64_t key, std::uint32_t count) {
    for (std::uint64_t h = CellCounts::home(key, capacity);; h = h + 1 == capacity ? 0 : h + 1) {
      std::atomic_ref<std::uint64_t> slot(slots[h].key);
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
        std::atomic_ref<std::uint32_t>(slots[h].count).fetch_add(count, std::memory_order_relaxed);
        return;
      }
    }
  };
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, mesh.face_count()), [&](const tbb::blocked_range<std::size_t>& r) {
        // Consecutive faces mostly lie in the same few cells: a key already pending adds to its
        // count, so most pairs cost no atomic operation on the table.
        std::uint64_t pending[kProbeBatch];
        std::uint32_t pending_count[kProbeBatch];
        std::size_t n = 0;
        const auto flush = [&] {
          for (std::size_t i = 0; i < n; ++i) __builtin_prefetch(&slots[CellCounts::home(pending[i], capacity)], 1);
          for (std::size_t i = 0; i < n; ++i) insert(pending[i], pending_count[i]);
          n = 0;
        };
        for (std::size_t f = r.begin(); f != r.end(); ++f) {
          if (overflow.load(std::memory_order_relaxed)) return;
          CellBlock block;
          for_each_cell_of_face(lattice, mesh, f, [&](std::uint64_t x, std::uint64_t y, std::uint64_t z) {
            if (coded) block.add(x, y, z);
            const std::uint64_t key =
                layout.key(static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(y), static_cast<std::uint32_t>(z));
            for (std::size_t i = n, end = n > kMergeWindow ? n - kMergeWindow : 0; i-- > end;)
              if (pending[i] == key) {
                ++pending_count[i];
                return;
              }
            if (n == kProbeBatch) flush();
            pending[n] = key;
            pending_count[n++] = 1;
          });
          if (coded) face_cells[f] = block.code(layout);
        }
        flush();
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
          s.max_count = std::max(s.max_count, slots[i].count);
          s.pairs += slots[i].count;
        }
        return s;
      },
      [](Sums x, const Sums& y) {
        return Sums{std::max(x.max_count, y.max_count), x.pairs + y.pairs};
      });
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

// The largest number of faces sharing one vertex, among the vertices of these heavy cells'
// faces (each cell's faces in `faces`, [begins[i], begins[i] + counts[i])). A cell holding a
// vertex holds all its faces, whatever its size, so refinement cannot go below it. Counted
// within each heavy cell's list: a vertex with more than `bound` faces makes the cell holding
// it heavy, and no vertex occurs in a cell's list more often than it has faces, so this is the
// maximum over the whole mesh whenever that exceeds the bound, and within the bound otherwise.
std::uint32_t max_faces_on_a_vertex(const MeshView& mesh, std::span<const std::uint32_t> faces,
                                    std::span<const std::uint64_t> begins, std::span<const std::uint32_t> counts,
                                    std::span<const std::size_t> heavy) {
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, heavy.size(), 16), std::uint32_t{0},
      [&](const tbb::blocked_range<std::size_t>& r, std::uint32_t most) {
        std::vector<std::uint32_t> corners;
        for (std::size_t h = r.begin(); h != r.end(); ++h) {
          corners.clear();
          for (const std::uint32_t f : faces.subspan(begins[heavy[h]], counts[heavy[h]]))
            corners.insert(corners.end(), mesh.faces.begin() + 3 * std::size_t{f},
                           mesh.faces.begin() + 3 * std::size_t{f} + 3);
          std::sort(corners.begin(), corners.end());
          for (std::size_t i = 0; i < corners.size();) {
            std::size_t j = i + 1;
            while (j < corners.size() && corners[j] == corners[i]) ++j;
            most = std::max(most, static_cast<std::uint32_t>(j - i));
            i = j;
          }
        }
        return most;
      },
      [](std::uint32_t x, std::uint32_t y) { return std::max(x, y); });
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

// The median area of (up to 2^18 evenly spaced) faces with positive area; 0 when none has any.
double median_face_area(const MeshView& mesh) {
  const std::size_t face_count = mesh.face_count();
  const std::size_t stride = std::max<std::size_t>(1, face_count >> 18);
  std::vector<double> areas;
  areas.reserve(face_count / stride + 1);
  for (std::size_t f = 0; f < face_count; f += stride) {
    const Vec3d a = mesh.vertex(mesh.faces[3 * f]).cast<double>();
    const Vec3d b = mesh.vertex(mesh.faces[3 * f + 1]).cast<double>();
    const Vec3d c = mesh.vertex(mesh.faces[3 * f + 2]).cast<double>();
    const double area = 0.5 * (b - a).cross(c - a).norm();
    if (area > 0 && std::isfinite(area)) areas.push_back(area);
  }
  if (areas.empty()) return 0;
  const auto mid = areas.begin() + static_cast<std::ptrdiff_t>(areas.size() / 2);
  std::nth_element(areas.begin(), mid, areas.end());
  return *mid;
}

// The top level (step 2): slots, and each cell's sorted faces in a temporary cell_faces.
struct TopLevel {
  std::vector<GridSlot> slots;
  std::vector<std::uint32_t> faces;       // cell_faces of the top cells, in key order
  std::vector<std::uint64_t> keys;        // the cells in key order
  std::vector<std::uint32_t> counts;      // faces of each cell
  std::vector<std::uint64_t> begins;      // its first entry in `faces`
  std::vector<std::uint64_t> slot_index;  // its slot
  std::uint32_t max_count = 0;
};

TopLevel assemble_top(const Layout& layout, const MeshView& mesh, CellCounts counts) {
  TopLevel top;
  {
    std::vector<CountSlot> cells;
    cells.reserve(counts.cells);
    for (const CountSlot& slot : counts.slots)
      if (slot.key != kEmptyCellKey) cells.push_back(slot);
    // The counting table goes before the slots are allocated; the face codes stay for the fill.
    std::vector<CountSlot>().swap(counts.slots);
    tbb::parallel_sort(cells.begin(), cells.end(),
                       [](const CountSlot& x, const CountSlot& y) { return x.key < y.key; });
    top.keys.resize(cells.size());
    top.counts.resize(cells.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells.size()), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i) {
        top.keys[i] = cells[i].key;
        top.counts[i] = cells[i].count;
      }
    });
  }
  top.max_count = counts.max_count;

  const std::uint64_t capacity = next_power_of_two(std::max<std::uint64_t>(2, 2 * top.keys.size()));
  const std::uint64_t mask = capacity - 1;
  assign_with_huge_pages(top.slots, capacity, GridSlot{kEmptyCellKey, 0, 0});
  top.begins.resize(top.keys.size());
  top.slot_index.resize(top.keys.size());
  std::uint64_t begin = 0;
  // Serial, in key order: the table's layout is a function of the key set alone.
  constexpr std::size_t kAhead = 16;  // prefetch distance, as kProbeBatch
  for (std::size_t i = 0; i < top.keys.size(); ++i) {
    if (i + kAhead < top.keys.size()) __builtin_prefetch(&top.slots[grid_cell_hash(top.keys[i + kAhead]) & mask], 1);
    std::uint64_t h = grid_cell_hash(top.keys[i]) & mask;
    while (top.slots[h].key != kEmptyCellKey) h = (h + 1) & mask;
    top.slots[h] = GridSlot{top.keys[i], 0, 0};  // begin and count: in the final step
    top.slot_index[i] = h;
    top.begins[i] = begin;
    begin += top.counts[i];
  }
  resize_with_huge_pages(top.faces, begin);

  // Fill: the slot's count serves as the fill cursor, begin holds the cell's first entry
  // (32-bit, as cell_faces offsets are); assemble() sets both for good.
  GridSlot* slots = top.slots.data();
  for (std::size_t i = 0; i < top.keys.size(); ++i)
    slots[top.slot_index[i]].begin = static_cast<std::uint32_t>(top.begins[i]);
  std::uint32_t* cell_faces = top.faces.data();
  const Lattice lattice = top_lattice(layout);
  const std::uint64_t* face_cells = counts.face_cells.get();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mesh.face_count()),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      std::uint64_t pending_key[kProbeBatch];
                      std::uint32_t pending_face[kProbeBatch];
                      std::size_t n = 0;
                      const auto flush = [&] {
                        for (std::size_t i = 0; i < n; ++i)
                          __builtin_prefetch(&slots[grid_cell_hash(pending_key[i]) & mask], 1);
                        for (std::size_t i = 0; i < n; ++i) {
                          const std::uint64_t key = pending_key[i];
                          std::uint64_t h = grid_cell_hash(key) & mask;
                          while (slots[h].key != key) h = (h + 1) & mask;
                          const std::uint32_t k =
                              std::atomic_ref<std::uint32_t>(slots[h].count).fetch_add(1, std::memory_order_relaxed);
                          cell_faces[std::uint64_t{slots[h].begin} + k] = pending_face[i];
                        }
                        n = 0;
                      };
                      for (std::size_t f = r.begin(); f != r.end(); ++f) {
                        const auto put = [&](std::uint64_t key) {
                          if (n == kProbeBatch) flush();
                          pending_key[n] = key;
                          pending_face[n++] = static_cast<std::uint32_t>(f);
                        };
                        const std::uint64_t code = face_cells ? face_cells[f] : 0;
                        if (code != 0)
                          for_each_cell_of_code(layout, code, put);
                        else
                          for_each_cell_of_face(layout, lattice, mesh, f, put);
                      }
                      flush();
                    });
  const std::uint64_t* begins = top.begins.data();
  counts = CellCounts{};
  // Threads wrote each cell's faces in any order: sort them, so the result is deterministic.
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, top.keys.size(), 1024),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t i = r.begin(); i != r.end(); ++i)
                        std::sort(cell_faces + begins[i], cell_faces + begins[i] + top.counts[i]);
                    });
  return top;
}

// One refined top cell (step 3): sub-cell offsets relative to its own `faces`.
struct Refinement {
  std::uint32_t level = 0;  // 0: left unrefined
  std::vector<std::uint32_t> offsets;
  std::vector<std::uint32_t> faces;
  std::uint32_t max_count = 0;
  std::uint32_t nonempty = 0;
};

Refinement refine_cell(const Layout& layout, const MeshView& mesh, std::uint64_t key,
                       std::span<const std::uint32_t> cell_faces, std::uint32_t bound, std::uint32_t stop_at) {
  const std::uint64_t nx = layout.dims[0], ny = layout.dims[1];
  const std::uint64_t cell[3] = {key % nx, key / nx % ny, key / nx / ny};
  Refinement best;
  best.max_count = static_cast<std::uint32_t>(cell_faces.size());
  std::vector<std::uint32_t> counts;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;  // (sub-cell, face), faces increasing
  for (std::uint32_t level = 1; level <= kMaxRefinementLevel; ++level) {
    const std::uint64_t r = std::uint64_t{1} << level;
    Lattice lattice(layout.origin, layout.cell_size, level);
    for (int axis = 0; axis < 3; ++axis) {
      lattice.first[axis] = cell[axis] << level;
      lattice.last[axis] = lattice.first[axis] + r - 1;
    }
    counts.assign(r * r * r, 0);
    pairs.clear();
    for (const std::uint32_t f : cell_faces) {
      for_each_cell_of_triangle(
          lattice, mesh.vertex(mesh.faces[3 * f]).cast<double>(), mesh.vertex(mesh.faces[3 * f + 1]).cast<double>(),
          mesh.vertex(mesh.faces[3 * f + 2]).cast<double>(), [&](std::uint64_t x, std::uint64_t y, std::uint64_t z) {
            const auto s = static_cast<std::uint32_t>((x - lattice.first[0]) +
                                                      r * ((y - lattice.first[1]) + r * (z - lattice.first[2])));
            ++counts[s];
            pairs.emplace_back(s, f);
          });
    }
    const std::uint32_t max_count = *std::max_element(counts.begin(), counts.end());
    if (max_count >= best.max_count) break;  // no progress: coincident or fanned faces
    best.level = level;
    best.max_count = max_count;
    best.offsets.assign(r * r * r + 1, 0);
    best.nonempty = 0;
    for (std::size_t s = 0; s < counts.size(); ++s) {
      best.offsets[s + 1] = best.offsets[s] + counts[s];
      best.nonempty += counts[s] > 0 ? 1u : 0u;
    }
    best.faces.resize(pairs.size());
    for (std::size_t s = 0; s < counts.size(); ++s) counts[s] = best.offsets[s];
    for (const auto& [s, f] : pairs) best.faces[counts[s]++] = f;  // stable: faces stay increasing
    if (max_count <= bound || max_count <= stop_at) break;
  }
  return best;
}

struct Storage {
  std::vector<GridSlot> slots;
  std::vector<std::uint32_t> cell_faces;
  std::vector<std::uint32_t> sub_offsets;
};

struct BuildStats {
  std::uint32_t max_count = 0;
  std::uint64_t entries = 0;
  std::uint64_t leaves = 0;
};

// Steps 3 and 4.
UniformGrid assemble(const Layout& layout, const MeshView& mesh, TopLevel top, std::uint32_t bound, BuildStats& stats) {
  std::vector<std::size_t> heavy;
  for (std::size_t i = 0; i < top.keys.size(); ++i)
    if (top.counts[i] > bound) heavy.push_back(i);
  // A vertex with many faces puts them all in one leaf, plus its neighbours' faces:
  // refinement stops within a quarter more than that instead of chasing it.
  const std::uint32_t vertex_faces = max_faces_on_a_vertex(mesh, top.faces, top.begins, top.counts, heavy);
  const std::uint32_t stop_at = vertex_faces > bound ? vertex_faces + vertex_faces / 4 : bound;
  std::vector<Refinement> refined(heavy.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, heavy.size(), 1), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t h = r.begin(); h != r.end(); ++h) {
      const std::size_t i = heavy[h];
      refined[h] =
          refine_cell(layout, mesh, top.keys[i],
                      std::span<const std::uint32_t>(top.faces).subspan(top.begins[i], top.counts[i]), bound, stop_at);
    }
  });

  // Where each cell goes in the final arrays, in key order.
  const std::size_t n = top.keys.size();
  std::vector<std::uint64_t> begin(n), sub_begin(n);
  std::vector<std::uint32_t> refinement_of(n, ~0u);
  for (std::size_t h = 0; h < heavy.size(); ++h)
    if (refined[h].level > 0) refinement_of[heavy[h]] = static_cast<std::uint32_t>(h);
  std::uint64_t entries = 0, offsets = 0, leaves = 0;
  std::uint32_t max_count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    begin[i] = entries;
    sub_begin[i] = offsets;
    if (refinement_of[i] == ~0u) {
      entries += top.counts[i];
      leaves += 1;
      max_count = std::max(max_count, top.counts[i]);
    } else {
      const Refinement& ref = refined[refinement_of[i]];
      entries += ref.faces.size();
      offsets += ref.offsets.size();
      leaves += ref.nonempty;
      max_count = std::max(max_count, ref.max_count);
    }
  }
  // 32-bit offsets: should refinement ever overflow them, the top level stays unrefined.
  if (entries > std::numeric_limits<std::uint32_t>::max() || offsets > std::numeric_limits<std::uint32_t>::max()) {
    refinement_of.assign(n, ~0u);
    entries = top.faces.size();
    offsets = 0;
    leaves = n;
    max_count = top.max_count;
    for (std::size_t i = 0; i < n; ++i) begin[i] = top.begins[i];
  }
  stats = BuildStats{max_count, entries, leaves};

  auto storage = std::make_shared<Storage>();
  storage->slots = std::move(top.slots);
  resize_with_huge_pages(storage->cell_faces, entries);
  resize_with_huge_pages(storage->sub_offsets, offsets);
  std::uint32_t refined_cells = 0;
  std::uint32_t max_level = 0;
  for (std::size_t i = 0; i < n; ++i) {
    GridSlot& slot = storage->slots[top.slot_index[i]];
    if (refinement_of[i] == ~0u) {
      slot.begin = static_cast<std::uint32_t>(begin[i]);
      slot.count = top.counts[i];
    } else {
      const std::uint32_t level = refined[refinement_of[i]].level;
      slot.begin = static_cast<std::uint32_t>(sub_begin[i]);
      slot.count = kRefinedCell | level;
      ++refined_cells;
      max_level = std::max(max_level, level);
    }
  }
  std::uint32_t* cell_faces = storage->cell_faces.data();
  std::uint32_t* sub_offsets = storage->sub_offsets.data();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 256), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      if (refinement_of[i] == ~0u) {
        std::copy_n(top.faces.data() + top.begins[i], top.counts[i], cell_faces + begin[i]);
        continue;
      }
      const Refinement& ref = refined[refinement_of[i]];
      std::copy(ref.faces.begin(), ref.faces.end(), cell_faces + begin[i]);
      for (std::size_t s = 0; s < ref.offsets.size(); ++s)
        sub_offsets[sub_begin[i] + s] = static_cast<std::uint32_t>(begin[i] + ref.offsets[s]);
    }
  });

  UniformGrid::Arrays arrays;
  arrays.slots = storage->slots;
  arrays.cell_faces = storage->cell_faces;
  arrays.sub_offsets = storage->sub_offsets;
  arrays.origin = layout.origin;
  arrays.cell_size = layout.cell_size;
  arrays.dims = layout.dims;
  arrays.max_faces_per_cell = max_count;
  arrays.nonempty_cells = static_cast<std::uint32_t>(n);
  arrays.refined_cells = refined_cells;
  arrays.leaf_cells =
      static_cast<std::uint32_t>(std::min<std::uint64_t>(leaves, std::numeric_limits<std::uint32_t>::max()));
  arrays.max_level = max_level;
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

bool UniformGrid::leaf_of(const Vec3f& p, GridLeaf& out) const noexcept {
  CellCoord c;
  if (!cell_of(p, c)) return false;
  out = GridLeaf{c, level_of(c), {0, 0, 0}};
  if (out.level == 0) return true;
  const std::uint32_t index[3] = {c.x, c.y, c.z};
  std::uint32_t sub[3];
  const std::uint64_t r = std::uint64_t{1} << out.level;
  for (int axis = 0; axis < 3; ++axis) {
    const double x = p[axis];
    const std::uint64_t first = std::uint64_t{index[axis]} << out.level;
    const std::uint64_t last = first + r - 1;
    const double u = std::floor((x - grid_boundary(a_.origin[axis], a_.cell_size, 0)) /
                                std::ldexp(static_cast<double>(a_.cell_size), -static_cast<int>(out.level)));
    std::uint64_t k = u <= static_cast<double>(first)
                          ? first
                          : (u >= static_cast<double>(last) ? last : static_cast<std::uint64_t>(u));
    while (k > first && x < grid_boundary(a_.origin[axis], a_.cell_size, out.level, k)) --k;
    while (k < last && x >= grid_boundary(a_.origin[axis], a_.cell_size, out.level, k + 1)) ++k;
    sub[axis] = static_cast<std::uint32_t>(k - first);
  }
  out.sub = CellCoord{sub[0], sub[1], sub[2]};
  return true;
}

std::uint32_t UniformGrid::level_of(const CellCoord& c) const noexcept {
  const GridSlot* slot = find_slot(c);
  return slot != nullptr && (slot->count & kRefinedCell) != 0 ? slot->count & ~kRefinedCell : 0;
}

std::span<const FaceId> UniformGrid::faces_in_leaf(const GridLeaf& leaf) const noexcept {
  const GridSlot* slot = find_slot(leaf.cell);
  if (slot == nullptr) return {};
  if ((slot->count & kRefinedCell) == 0)
    return leaf.level == 0 ? a_.cell_faces.subspan(slot->begin, slot->count) : std::span<const FaceId>();
  const std::uint32_t level = slot->count & ~kRefinedCell;
  const std::uint32_t r = 1u << level;
  if (leaf.level != level || leaf.sub.x >= r || leaf.sub.y >= r || leaf.sub.z >= r) return {};
  const std::uint32_t s = leaf.sub.x + r * (leaf.sub.y + r * leaf.sub.z);
  const std::uint32_t* offsets = a_.sub_offsets.data() + slot->begin;
  return a_.cell_faces.subspan(offsets[s], offsets[s + 1] - offsets[s]);
}

void UniformGrid::cell_bounds(const CellCoord& c, Vec3d& lo, Vec3d& hi) const noexcept {
  leaf_bounds(GridLeaf{c, 0, {0, 0, 0}}, lo, hi);
}

void UniformGrid::leaf_bounds(const GridLeaf& leaf, Vec3d& lo, Vec3d& hi) const noexcept {
  const std::uint32_t index[3] = {leaf.cell.x, leaf.cell.y, leaf.cell.z};
  const std::uint32_t sub[3] = {leaf.sub.x, leaf.sub.y, leaf.sub.z};
  for (int axis = 0; axis < 3; ++axis) {
    const std::uint64_t k = (std::uint64_t{index[axis]} << leaf.level) + sub[axis];
    lo[axis] = grid_boundary(a_.origin[axis], a_.cell_size, leaf.level, k);
    hi[axis] = grid_boundary(a_.origin[axis], a_.cell_size, leaf.level, k + 1);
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
      [](Aabb x, const Aabb& y) {
        x.extend(y);
        return x;
      });

  const std::uint32_t bound = std::max<std::uint32_t>(1, options.max_faces_per_cell);
  const double floor_size = min_cell_size(box);
  const double ceiling_size = std::max(2.0 * box.extent().cast<double>().maxCoeff(), floor_size);
  const std::uint64_t max_pairs =
      std::min<std::uint64_t>(kMaxPairsPerFace * face_count, std::numeric_limits<std::uint32_t>::max());
  const double area = total_area(mesh);
  // Nonempty cells of size s on a surface of area A: about 2 A / s^2, plus the faces that
  // each sit in a cell of their own; only sizes the first table (retries double it).
  const auto expected_cells = [&](double s) {
    return static_cast<std::uint64_t>(std::min(2.0 * area / (s * s) + 1.0, static_cast<double>(max_pairs))) +
           face_count / 4;
  };

  // Step 1: the top cell size.
  const double aim = std::max(4.0, bound / 4.0);
  const bool given = options.cell_size > 0;
  double size = given ? static_cast<double>(options.cell_size) : std::sqrt(aim * median_face_area(mesh));
  if (!(size > 0) || !std::isfinite(size)) size = box.extent().cast<double>().maxCoeff() / 64.0;
  if (!(size > 0)) size = std::max(1e-6, 1e-3 * box.max.cwiseAbs().cast<double>().maxCoeff());
  size = std::clamp(size, floor_size, ceiling_size);
  CellCounts counts;
  Layout layout;
  int rescales = 0;
  double previous_size = 0, previous_mean = 0;
  for (;;) {
    layout = make_layout(box, size);
    ++rep.iterations;
    // Far too fine for some faces (the counting pass would visit every cell of their boxes):
    // grow without counting.
    if (candidate_cells(layout, mesh, 8 * max_pairs) > 8 * max_pairs && size < ceiling_size) {
      size = std::min(ceiling_size, 2.0 * layout.cell_size);
      continue;
    }
    counts = count_cells_retrying(layout, mesh, expected_cells(layout.cell_size));
    if (counts.pairs > max_pairs && size < ceiling_size) {
      // cell_faces offsets are 32-bit, and memory: grow until the pairs fit.
      size = std::min(ceiling_size, 2.0 * layout.cell_size);
      continue;
    }
    const double mean = counts.cells ? static_cast<double>(counts.pairs) / static_cast<double>(counts.cells) : aim;
    if (given || rescales == kMaxRescales || (mean > aim / 1.4 && mean < aim * 1.4)) break;
    // Faces per cell go as cell area on a surface (exponent 2); where large faces span many
    // cells the mean grows more slowly, so after two passes the exponent is fitted to them.
    double exponent = 2.0;
    if (previous_size > 0 && previous_mean > 0 && mean != previous_mean && layout.cell_size != previous_size)
      exponent = std::clamp(std::log(mean / previous_mean) / std::log(layout.cell_size / previous_size), 0.5, 2.0);
    previous_size = layout.cell_size;
    previous_mean = mean;
    ++rescales;
    const double next =
        std::clamp(layout.cell_size * std::pow(aim / mean, 1.0 / exponent),
                   std::max(floor_size, layout.cell_size / 8.0), std::min(ceiling_size, layout.cell_size * 8.0));
    if (next == layout.cell_size) break;
    size = next;
  }
  rep.mean_faces_per_nonempty_top_cell =
      counts.cells ? static_cast<double>(counts.pairs) / static_cast<double>(counts.cells) : 0.0;

  // Steps 2 to 4.
  TopLevel top = assemble_top(layout, mesh, std::move(counts));
  BuildStats stats;
  UniformGrid grid = assemble(layout, mesh, std::move(top), bound, stats);
  rep.bound_reached = stats.max_count <= bound;
  rep.mean_faces_per_nonempty_cell =
      stats.leaves ? static_cast<double>(stats.entries) / static_cast<double>(stats.leaves) : 0.0;
  return grid;
}

}  // namespace tangible
