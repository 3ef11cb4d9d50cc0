// The relief of a view (relief.h): a CPU z-buffer of the view's faces at the grid's
// resolution, the depth map resampled to the grid, a push-pull fill in inverse depth that keeps
// occlusion edges, and the height field triangulated in world coordinates.
#include "tangible/scene/relief.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace tangible {
namespace {

// The relief lies this fraction of the median edge length of the view's faces behind the mesh
// (along z): enough that the flat relief triangles between pixel centres stay behind a mesh
// that curves between them, small against a face, so a slide off the mesh drops by little.
constexpr double kOffsetEdgeFraction = 0.5;
// Two depths are across an occlusion edge when the nearer one's inverse depth is more than
// (1 + kOcclusionRatio) times the farther one's: a fixed relative jump, the same at any
// distance, well above the change between neighbouring pixels of a surface not seen edge-on.
constexpr double kOcclusionRatio = 0.1;
// The fill reaches this far from the nearest known depth, in grid pixels (chamfer distance);
// a pixel farther away gets the backdrop instead.
constexpr double kMaxFillDistance = 32;
// The backdrop: this high percentile of the known depths (not the maximum, which one outlier of
// a depth map can set) times a factor.
constexpr double kBackdropPercentile = 0.99;
constexpr double kBackdropFactor = 1.5;
// Faces with a vertex this close to the camera plane (or behind it) are not rendered.
constexpr double kMinCameraZ = 1e-6;
// Rows of the grid rasterized together by one task.
constexpr std::uint32_t kBandRows = 8;

Intrinsics scaled_pinhole(const Intrinsics& photo, std::uint32_t w, std::uint32_t h) {
  Intrinsics k = photo.pinhole();
  const double sx = static_cast<double>(w) / photo.width, sy = static_cast<double>(h) / photo.height;
  k.fx *= sx, k.cx *= sx, k.fy *= sy, k.cy *= sy;
  k.width = w, k.height = h;
  return k;
}

// The edge function of a -> b at p, with the endpoints in a canonical order so that an edge
// shared by two triangles gives exactly opposite values in the two (no pixel in both or none).
double edge_function(double ax, double ay, double bx, double by, double px, double py) {
  const bool swap = ax > bx || (ax == bx && ay > by);
  if (swap) std::swap(ax, bx), std::swap(ay, by);
  const double e = (bx - ax) * (py - ay) - (by - ay) * (px - ax);
  return swap ? -e : e;
}
// Top-left fill rule: a pixel centre exactly on an edge belongs to one of its two triangles.
// Antisymmetric in the edge's direction, which is what the rule needs.
bool owns_edge(double ax, double ay, double bx, double by) { return by < ay || (by == ay && bx > ax); }

struct ProjectedFace {
  double x[3], y[3], inv_z[3];
  std::int32_t y0 = 0, y1 = -1;  // pixel rows it may cover (y1 < y0: none)
};

// The z-buffer of the view's faces: the nearest z at each pixel centre, +inf where none.
std::vector<double> render_mesh_depth(const ViewCamera& cam, std::span<const float> positions,
                                      std::span<const std::uint32_t> faces, std::span<const FaceId> view_faces) {
  const Intrinsics& k = cam.intrinsics();
  const std::uint32_t w = k.width, h = k.height;
  std::vector<ProjectedFace> projected(view_faces.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, view_faces.size(), 4096), [&](const auto& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      ProjectedFace& p = projected[i];
      const FaceId f = view_faces[i];
      bool ok = true;
      for (int c = 0; c < 3; ++c) {
        const std::size_t v = faces[3 * std::size_t{f} + c];
        const Vec3d x = cam.camera_from_world(Vec3d(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]));
        if (!(x.z() > kMinCameraZ)) ok = false;
        p.x[c] = k.fx * x.x() / x.z() + k.cx;
        p.y[c] = k.fy * x.y() / x.z() + k.cy;
        p.inv_z[c] = 1.0 / x.z();
      }
      if (!ok) continue;
      const double lo = std::min({p.y[0], p.y[1], p.y[2]}), hi = std::max({p.y[0], p.y[1], p.y[2]});
      // Rows whose centre y + 0.5 lies in [lo, hi].
      if (!(hi >= 0.5 && lo <= h - 0.5)) continue;
      p.y0 = static_cast<std::int32_t>(std::max(0.0, std::ceil(lo - 0.5)));
      p.y1 = static_cast<std::int32_t>(std::min(h - 1.0, std::floor(hi - 0.5)));
    }
  });
  // Faces binned by bands of rows, so each band is rasterized by one task with no races.
  const std::uint32_t bands = (h + kBandRows - 1) / kBandRows;
  std::vector<std::vector<std::uint32_t>> band_faces(bands);
  for (std::uint32_t i = 0; i < projected.size(); ++i) {
    const ProjectedFace& p = projected[i];
    if (p.y1 < p.y0) continue;
    for (std::uint32_t b = static_cast<std::uint32_t>(p.y0) / kBandRows;
         b <= static_cast<std::uint32_t>(p.y1) / kBandRows; ++b)
      band_faces[b].push_back(i);
  }
  std::vector<double> depth(std::size_t{w} * h, std::numeric_limits<double>::infinity());
  tbb::parallel_for(tbb::blocked_range<std::uint32_t>(0, bands), [&](const auto& r) {
    for (std::uint32_t b = r.begin(); b != r.end(); ++b) {
      const std::int32_t band_y0 = static_cast<std::int32_t>(b * kBandRows);
      const std::int32_t band_y1 = static_cast<std::int32_t>(std::min(h, (b + 1) * kBandRows)) - 1;
      for (const std::uint32_t i : band_faces[b]) {
        ProjectedFace p = projected[i];
        double area = edge_function(p.x[0], p.y[0], p.x[1], p.y[1], p.x[2], p.y[2]);
        if (area == 0 || !std::isfinite(area)) continue;
        if (area < 0) {  // one orientation for the fill rule
          std::swap(p.x[1], p.x[2]), std::swap(p.y[1], p.y[2]), std::swap(p.inv_z[1], p.inv_z[2]);
          area = -area;
        }
        const double lo_x = std::min({p.x[0], p.x[1], p.x[2]}), hi_x = std::max({p.x[0], p.x[1], p.x[2]});
        const std::int32_t x0 = static_cast<std::int32_t>(std::max(0.0, std::ceil(lo_x - 0.5)));
        const std::int32_t x1 = static_cast<std::int32_t>(std::min(w - 1.0, std::floor(hi_x - 0.5)));
        const std::int32_t y0 = std::max(p.y0, band_y0), y1 = std::min(p.y1, band_y1);
        // Edge e is opposite vertex e: (1, 2), (2, 0), (0, 1).
        const int ea[3] = {1, 2, 0}, eb[3] = {2, 0, 1};
        bool own[3];
        for (int e = 0; e < 3; ++e) own[e] = owns_edge(p.x[ea[e]], p.y[ea[e]], p.x[eb[e]], p.y[eb[e]]);
        for (std::int32_t y = y0; y <= y1; ++y)
          for (std::int32_t x = x0; x <= x1; ++x) {
            const double px = x + 0.5, py = y + 0.5;
            double l[3];
            bool inside = true;
            for (int e = 0; e < 3 && inside; ++e) {
              l[e] = edge_function(p.x[ea[e]], p.y[ea[e]], p.x[eb[e]], p.y[eb[e]], px, py);
              inside = l[e] > 0 || (l[e] == 0 && own[e]);
            }
            if (!inside) continue;
            const double inv = (l[0] * p.inv_z[0] + l[1] * p.inv_z[1] + l[2] * p.inv_z[2]) / area;
            if (!(inv > 0)) continue;
            double& d = depth[std::size_t(y) * w + std::size_t(x)];
            d = std::min(d, 1.0 / inv);  // perspective-correct: 1/z is linear in the image
          }
      }
    }
  });
  return depth;
}

// The median edge length of the view's faces, from an even sample of at most kEdgeSampleFaces.
constexpr std::size_t kEdgeSampleFaces = 1 << 15;
double median_edge_length(std::span<const float> positions, std::span<const std::uint32_t> faces,
                          std::span<const FaceId> view_faces) {
  if (view_faces.empty()) return 0;
  const std::size_t stride = (view_faces.size() + kEdgeSampleFaces - 1) / kEdgeSampleFaces;
  const std::size_t samples = (view_faces.size() + stride - 1) / stride;
  std::vector<float> lengths(3 * samples);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, samples, 4096), [&](const auto& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i)
      for (int c = 0; c < 3; ++c) {
        const std::size_t f = view_faces[i * stride];
        const std::size_t a = faces[3 * f + c], b = faces[3 * f + (c + 1) % 3];
        const Vec3f d(positions[3 * a] - positions[3 * b], positions[3 * a + 1] - positions[3 * b + 1],
                      positions[3 * a + 2] - positions[3 * b + 2]);
        lengths[3 * i + c] = d.norm();
      }
  });
  auto mid = lengths.begin() + static_cast<std::ptrdiff_t>(lengths.size() / 2);
  std::nth_element(lengths.begin(), mid, lengths.end());
  return *mid;
}

// Averages the values among `inv` (weights `wt`, inverse depths > 0 where known) that lie on
// the far side of any occlusion edge among them: those within kOcclusionRatio of the farthest.
// 0 when none is known.
double far_side_average(const double* inv, const double* wt, int n) {
  double farthest = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i)
    if (wt[i] > 0 && inv[i] > 0) farthest = std::min(farthest, inv[i]);
  if (!std::isfinite(farthest)) return 0;
  const double bound = farthest * (1 + kOcclusionRatio);
  double sum = 0, weight = 0;
  for (int i = 0; i < n; ++i)
    if (wt[i] > 0 && inv[i] > 0 && inv[i] <= bound) sum += wt[i] * inv[i], weight += wt[i];
  return sum / weight;
}

struct Level {
  std::uint32_t w = 0, h = 0;
  std::vector<double> inv;  // inverse depth, 0: unknown
};

// Push-pull (Gortler et al. 1996, "The Lumigraph", in inverse depth): halve the known values
// down to 1 x 1, then fill each unknown cell from the level below, finest first. Both steps take
// the far side of an occlusion edge (far_side_average), so nothing is averaged across one.
// Fills `inv` (level 0) in place, when any of it is known.
void push_pull_fill(std::uint32_t w, std::uint32_t h, std::vector<double>& inv) {
  std::vector<Level> levels;
  levels.push_back({w, h, std::move(inv)});
  while (levels.back().w > 1 || levels.back().h > 1) {
    const Level& f = levels.back();
    Level c;
    c.w = (f.w + 1) / 2, c.h = (f.h + 1) / 2;
    c.inv.assign(std::size_t{c.w} * c.h, 0);
    tbb::parallel_for(tbb::blocked_range<std::uint32_t>(0, c.h, 16), [&](const auto& r) {
      for (std::uint32_t y = r.begin(); y != r.end(); ++y)
        for (std::uint32_t x = 0; x < c.w; ++x) {
          double v[4], wt[4];
          for (int i = 0; i < 4; ++i) {
            const std::uint32_t fx = 2 * x + (i & 1), fy = 2 * y + (i >> 1);
            const bool in = fx < f.w && fy < f.h;
            v[i] = in ? f.inv[std::size_t{fy} * f.w + fx] : 0;
            wt[i] = in ? 1 : 0;
          }
          c.inv[std::size_t{y} * c.w + x] = far_side_average(v, wt, 4);
        }
    });
    levels.push_back(std::move(c));
  }
  for (std::size_t l = levels.size() - 1; l-- > 0;) {
    Level& f = levels[l];
    const Level& c = levels[l + 1];
    tbb::parallel_for(tbb::blocked_range<std::uint32_t>(0, f.h, 16), [&](const auto& r) {
      for (std::uint32_t y = r.begin(); y != r.end(); ++y)
        for (std::uint32_t x = 0; x < f.w; ++x) {
          const std::size_t i = std::size_t{y} * f.w + x;
          if (f.inv[i] > 0) continue;
          // Bilinear between the four coarse cells around this cell's centre.
          const double cx = (x + 0.5) / 2 - 0.5, cy = (y + 0.5) / 2 - 0.5;
          const double fx0 = std::floor(cx), fy0 = std::floor(cy);
          const double tx = cx - fx0, ty = cy - fy0;
          double v[4], wt[4];
          for (int k = 0; k < 4; ++k) {
            const std::int64_t sx = std::clamp<std::int64_t>(static_cast<std::int64_t>(fx0) + (k & 1), 0, c.w - 1);
            const std::int64_t sy = std::clamp<std::int64_t>(static_cast<std::int64_t>(fy0) + (k >> 1), 0, c.h - 1);
            v[k] = c.inv[static_cast<std::size_t>(sy) * c.w + static_cast<std::size_t>(sx)];
            wt[k] = ((k & 1) ? tx : 1 - tx) * ((k >> 1) ? ty : 1 - ty) + 1e-9;
          }
          f.inv[i] = far_side_average(v, wt, 4);
        }
    });
  }
  inv = std::move(levels[0].inv);
}

// The chamfer distance (3-4 weights, in pixels) from each pixel to the nearest known one.
std::vector<double> distance_to_known(std::uint32_t w, std::uint32_t h, const std::vector<double>& inv) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> d(inv.size());
  for (std::size_t i = 0; i < inv.size(); ++i) d[i] = inv[i] > 0 ? 0 : inf;
  constexpr double kStraight = 1, kDiagonal = 4.0 / 3;
  auto relax = [&](std::size_t i, std::int64_t x, std::int64_t y, double step) {
    if (x < 0 || y < 0 || x >= w || y >= h) return;
    d[i] = std::min(d[i], d[static_cast<std::size_t>(y) * w + static_cast<std::size_t>(x)] + step);
  };
  for (std::int64_t y = 0; y < h; ++y)
    for (std::int64_t x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + static_cast<std::size_t>(x);
      relax(i, x - 1, y, kStraight), relax(i, x, y - 1, kStraight);
      relax(i, x - 1, y - 1, kDiagonal), relax(i, x + 1, y - 1, kDiagonal);
    }
  for (std::int64_t y = h - 1; y >= 0; --y)
    for (std::int64_t x = w - 1; x >= 0; --x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + static_cast<std::size_t>(x);
      relax(i, x + 1, y, kStraight), relax(i, x, y + 1, kStraight);
      relax(i, x + 1, y + 1, kDiagonal), relax(i, x - 1, y + 1, kDiagonal);
    }
  return d;
}

}  // namespace

Expected<Relief> build_relief(const ViewCamera& camera, std::span<const float> positions,
                              std::span<const std::uint32_t> faces, std::span<const FaceId> view_faces,
                              const DepthImage* depth_map, const ReliefOptions& options) {
  const Intrinsics& photo = camera.intrinsics();
  if (photo.width == 0 || photo.height == 0 || !(photo.fx > 0) || !(photo.fy > 0))
    return make_error("the relief needs a camera with an image size and a focal length");
  if (positions.size() % 3 != 0 || faces.size() % 3 != 0)
    return make_error("the relief's mesh arrays are not whole triples");
  const std::size_t vertex_count = positions.size() / 3, face_count = faces.size() / 3;
  for (const FaceId f : view_faces) {
    if (f >= face_count) return make_error("view face " + std::to_string(f) + " is not a face of the mesh");
    for (int c = 0; c < 3; ++c)
      if (faces[3 * std::size_t{f} + c] >= vertex_count)
        return make_error("face " + std::to_string(f) + " names a vertex the mesh does not have");
  }

  // The depth map in the camera's layout.
  DepthImage turned;
  const DepthImage* depth = nullptr;
  if (depth_map != nullptr && !depth_map->empty()) {
    if (depth_map->values.size() != std::size_t{depth_map->width} * depth_map->height)
      return make_error("the depth map's values do not fill its size");
    if (options.depth_map_turns % 4 != 0) {
      turned = rotate_depth_clockwise(*depth_map, options.depth_map_turns);
      depth = &turned;
    } else {
      depth = depth_map;
    }
    const double sx = static_cast<double>(depth->width) / photo.width;
    const double sy = static_cast<double>(depth->height) / photo.height;
    if (std::abs(sx / sy - 1) > 0.02)
      return make_error("the depth map's " + std::to_string(depth->width) + "x" + std::to_string(depth->height) +
                        " does not have the aspect of the " + std::to_string(photo.width) + "x" +
                        std::to_string(photo.height) + " photo (is it turned?)");
  }

  std::uint32_t gw = options.grid_width, gh = options.grid_height;
  if (gw == 0 || gh == 0) {
    if (depth != nullptr) {
      gw = depth->width, gh = depth->height;
    } else {
      const double s = std::min(1.0, static_cast<double>(kDefaultReliefSide) / std::max(photo.width, photo.height));
      gw = std::max<std::uint32_t>(2, static_cast<std::uint32_t>(std::lround(photo.width * s)));
      gh = std::max<std::uint32_t>(2, static_cast<std::uint32_t>(std::lround(photo.height * s)));
    }
  }
  if (std::uint64_t{gw} * gh > kMveiMaxPixels)
    return make_error("a relief grid of " + std::to_string(gw) + "x" + std::to_string(gh) + " pixels is too large");

  Relief relief;
  relief.width = gw, relief.height = gh;
  relief.camera = ViewCamera(scaled_pinhole(photo, gw, gh), camera.camera_R_world(), camera.camera_t_world());
  const std::size_t n = std::size_t{gw} * gh;

  // 1. The mesh, and the offset behind it.
  const std::vector<double> mesh_z = render_mesh_depth(relief.camera, positions, faces, view_faces);
  relief.offset = kOffsetEdgeFraction * median_edge_length(positions, faces, view_faces);
  relief.mesh_depth.assign(n, 0);
  relief.source.assign(n, ReliefSource::kNone);
  std::vector<double> inv(n, 0);  // inverse depth of the relief, 0: none yet
  for (std::size_t i = 0; i < n; ++i)
    if (std::isfinite(mesh_z[i])) {
      relief.mesh_depth[i] = static_cast<float>(mesh_z[i]);
      relief.source[i] = ReliefSource::kMesh;
      inv[i] = 1.0 / (mesh_z[i] + relief.offset);
    }
  // 2. The depth map (nearest pixel), as z: dmrecon stores the distance along the ray
  // (MVE libs/mve/depthmap.cc, pixel_3dpos: ray.normalized() * depth), so z = d / |(x', y', 1)|.
  if (depth != nullptr) {
    const Intrinsics dk = scaled_pinhole(photo, depth->width, depth->height);
    tbb::parallel_for(tbb::blocked_range<std::uint32_t>(0, gh, 16), [&](const auto& r) {
      for (std::uint32_t y = r.begin(); y != r.end(); ++y)
        for (std::uint32_t x = 0; x < gw; ++x) {
          const std::size_t i = std::size_t{y} * gw + x;
          if (relief.source[i] != ReliefSource::kNone) continue;
          const std::uint32_t dx =
              std::min<std::uint32_t>(depth->width - 1, static_cast<std::uint32_t>((x + 0.5) * depth->width / gw));
          const std::uint32_t dy =
              std::min<std::uint32_t>(depth->height - 1, static_cast<std::uint32_t>((y + 0.5) * depth->height / gh));
          const double d = depth->at(dx, dy);
          if (!(d > 0) || !std::isfinite(d)) continue;
          double z = d;
          if (depth->ray_distance) {
            const double rx = (dx + 0.5 - dk.cx) / dk.fx, ry = (dy + 0.5 - dk.cy) / dk.fy;
            z = d / std::sqrt(rx * rx + ry * ry + 1);
          }
          relief.source[i] = ReliefSource::kDepthMap;
          inv[i] = 1.0 / z;
        }
    });
  }
  // 3. The fill, and the backdrop from the known depths.
  if (options.source == ReliefOptions::Source::kFill) {
    std::vector<double> known;
    known.reserve(n);
    for (std::size_t i = 0; i < n; ++i)
      if (inv[i] > 0) known.push_back(1.0 / inv[i]);
    if (known.empty())
      return make_error("no depth to build a relief from: the mesh is not in view and there is no depth map");
    const auto at =
        known.begin() + static_cast<std::ptrdiff_t>(kBackdropPercentile * static_cast<double>(known.size() - 1));
    std::nth_element(known.begin(), at, known.end());
    const double backdrop = *at * kBackdropFactor;
    const std::vector<double> distance = distance_to_known(gw, gh, inv);
    push_pull_fill(gw, gh, inv);
    for (std::size_t i = 0; i < n; ++i) {
      if (relief.source[i] != ReliefSource::kNone) continue;
      if (distance[i] > kMaxFillDistance || !(inv[i] > 0)) {
        relief.source[i] = ReliefSource::kBackdrop;
        inv[i] = 1.0 / backdrop;
        relief.backdrop_depth = backdrop;
      } else {
        relief.source[i] = ReliefSource::kFill;
      }
    }
  }

  // Depths, with the silhouette rule: a pixel beside the mesh is no nearer than the mesh's relief.
  relief.depth.assign(n, 0);
  tbb::parallel_for(tbb::blocked_range<std::uint32_t>(0, gh, 16), [&](const auto& r) {
    for (std::uint32_t y = r.begin(); y != r.end(); ++y)
      for (std::uint32_t x = 0; x < gw; ++x) {
        const std::size_t i = std::size_t{y} * gw + x;
        if (relief.source[i] == ReliefSource::kNone) continue;
        double z = 1.0 / inv[i];
        if (relief.source[i] != ReliefSource::kMesh)
          for (std::uint32_t ny = y > 0 ? y - 1 : 0; ny <= std::min(gh - 1, y + 1); ++ny)
            for (std::uint32_t nx = x > 0 ? x - 1 : 0; nx <= std::min(gw - 1, x + 1); ++nx) {
              const std::size_t j = std::size_t{ny} * gw + nx;
              if (relief.source[j] == ReliefSource::kMesh) z = std::max(z, mesh_z[j] + relief.offset);
            }
        relief.depth[i] = static_cast<float>(z);
      }
  });
  return relief;
}

namespace {

bool has_depth(const Relief& r, std::uint32_t x, std::uint32_t y) {
  return r.source[r.index(x, y)] != ReliefSource::kNone;
}

// The cell (x, y)-(x+1, y+1)'s triangles, front toward the camera (in the image, y down:
// a, c, b turns clockwise on screen, counter-clockwise seen from the camera). Returns the count.
int cell_triangles(const Relief& r, const std::vector<Vec3d>& p, std::uint32_t x, std::uint32_t y,
                   std::uint32_t out[2][3]) {
  const std::uint32_t a = static_cast<std::uint32_t>(r.index(x, y)), b = a + 1;
  const std::uint32_t c = a + r.width, d = c + 1;
  const bool va = has_depth(r, x, y), vb = has_depth(r, x + 1, y), vc = has_depth(r, x, y + 1),
             vd = has_depth(r, x + 1, y + 1);
  const int valid = va + vb + vc + vd;
  auto set = [&](int k, std::uint32_t i0, std::uint32_t i1, std::uint32_t i2) {
    out[k][0] = i0, out[k][1] = i1, out[k][2] = i2;
  };
  if (valid == 4) {
    if ((p[a] - p[d]).squaredNorm() <= (p[b] - p[c]).squaredNorm()) {
      set(0, a, c, d), set(1, a, d, b);
    } else {
      set(0, a, c, b), set(1, b, c, d);
    }
    return 2;
  }
  if (valid < 3) return 0;
  if (!va) set(0, b, c, d);
  if (!vb) set(0, a, c, d);
  if (!vc) set(0, a, d, b);
  if (!vd) set(0, a, c, b);
  return 1;
}

std::vector<Vec3d> camera_points(const Relief& r) {
  std::vector<Vec3d> p(std::size_t{r.width} * r.height, Vec3d::Zero());
  tbb::parallel_for(tbb::blocked_range<std::uint32_t>(0, r.height, 16), [&](const auto& range) {
    for (std::uint32_t y = range.begin(); y != range.end(); ++y)
      for (std::uint32_t x = 0; x < r.width; ++x) p[r.index(x, y)] = r.camera_point(x, y);
  });
  return p;
}

}  // namespace

TriangleMesh relief_mesh(const Relief& relief) {
  TriangleMesh mesh;
  const std::uint32_t w = relief.width, h = relief.height;
  if (w < 2 || h < 2) return mesh;
  const std::vector<Vec3d> p = camera_points(relief);
  mesh.positions.resize(3 * p.size());
  const std::size_t cells_per_row = w - 1;
  mesh.faces.assign(6 * cells_per_row * (h - 1), kInvalidId);
  tbb::parallel_for(tbb::blocked_range<std::uint32_t>(0, h, 16), [&](const auto& range) {
    for (std::uint32_t y = range.begin(); y != range.end(); ++y) {
      for (std::uint32_t x = 0; x < w; ++x) {
        const std::size_t i = relief.index(x, y);
        const Vec3d world = relief.camera.world_from_camera(p[i]);
        for (int c = 0; c < 3; ++c) mesh.positions[3 * i + c] = static_cast<float>(world[c]);
      }
      if (y + 1 == h) continue;
      for (std::uint32_t x = 0; x + 1 < w; ++x) {
        std::uint32_t tri[2][3] = {};
        const int count = cell_triangles(relief, p, x, y, tri);
        std::uint32_t* out = &mesh.faces[6 * (y * cells_per_row + x)];
        for (int t = 0; t < count; ++t)
          for (int c = 0; c < 3; ++c) out[3 * t + c] = tri[t][c];
      }
    }
  });
  // Cells with fewer triangles (Source::kDepth) leave gaps: squeeze them out.
  mesh.faces.erase(std::remove(mesh.faces.begin(), mesh.faces.end(), kInvalidId), mesh.faces.end());
  return mesh;
}

double mesh_tangible_fraction(const Relief& relief) {
  if (relief.mesh_depth.empty()) return 0;
  const std::size_t covered = static_cast<std::size_t>(
      std::count_if(relief.mesh_depth.begin(), relief.mesh_depth.end(), [](float z) { return z > 0; }));
  return static_cast<double>(covered) / static_cast<double>(relief.mesh_depth.size());
}

double relief_tangible_fraction(const Relief& relief) {
  const std::uint32_t w = relief.width, h = relief.height;
  if (w == 0 || h == 0) return 0;
  // A pixel with depth is a corner of a relief triangle when one of its cells has 3 or 4
  // corners with depth (cell_triangles).
  auto cell_valid = [&](std::int64_t x, std::int64_t y) {
    if (x < 0 || y < 0 || x + 1 >= w || y + 1 >= h) return false;
    const auto ux = static_cast<std::uint32_t>(x), uy = static_cast<std::uint32_t>(y);
    return has_depth(relief, ux, uy) + has_depth(relief, ux + 1, uy) + has_depth(relief, ux, uy + 1) +
               has_depth(relief, ux + 1, uy + 1) >=
           3;
  };
  std::size_t tangible = 0;
  for (std::uint32_t y = 0; y < h; ++y)
    for (std::uint32_t x = 0; x < w; ++x) {
      const std::size_t i = relief.index(x, y);
      if (relief.mesh_depth[i] > 0) {
        ++tangible;
        continue;
      }
      if (!has_depth(relief, x, y)) continue;
      if (cell_valid(x - 1, y - 1) || cell_valid(x, y - 1) || cell_valid(x - 1, y) || cell_valid(x, y)) ++tangible;
    }
  return static_cast<double>(tangible) / (static_cast<double>(w) * h);
}

}  // namespace tangible
