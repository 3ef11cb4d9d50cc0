// The sample scene's geometry (issue 7, section 1). Every part is a subdivided cube mapped onto
// its shape (a twisted column with a carved niche, fins, an arm, a plinth, two platforms), so
// every vertex has integer lattice coordinates: its position, noise and colour are functions of
// them, seam copies come out bit-identical, and the denser patch lies on the true surface.
// Defects are then injected at sites chosen apart from each other, so their counts are exact.
#include "tangible/sample/make_sample.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <span>
#include <unordered_map>
#include <utility>

#include <Eigen/Geometry>

#include "tangible/mesh/exact_predicates.h"

namespace tangible {
namespace {

constexpr std::uint32_t kDenseLevels = 3;          // the close-up patch: 4^3 = 64 times the faces
constexpr std::int32_t kFine = 1 << kDenseLevels;  // lattice coordinate = coarse index * kFine
constexpr double kDenseShare = 0.12;               // of the requested faces
constexpr std::uint32_t kHoles = 12, kFlips = 20, kSlivers = 30;
constexpr double kNoiseRelative = 0.12;  // vertex noise, times the local edge length
constexpr double kBaseCoarsening = 1.5;  // plinth and platforms: longer edges

std::uint64_t mix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
// Uniform in [-1, 1) from a hash.
double signed_unit(std::uint64_t h) { return static_cast<double>(h >> 11) * 0x1.0p-52 - 1.0; }

enum class Shape : std::uint8_t { kBox, kColumn, kArm };
enum class Material : std::uint8_t { kStone, kBronze, kConcrete, kWood };

struct Part {
  Shape shape = Shape::kBox;
  Material material = Material::kStone;
  bool seams = false;  // each side has its own vertices: exact duplicates along the cube's edges
  bool sculpture = true;
  std::array<std::int32_t, 3> cells{1, 1, 1};  // coarse cells per axis
  double edge = 0;                             // target edge length
  // kBox: world = center + axes * p. kColumn: center = base centre, size = (r0, r0, height).
  // kArm: center = start, axes.col(0) = direction * length, size = (half width, half height).
  Vec3d center = Vec3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  Vec3d size = Vec3d::Ones();
  double twist = 0;
};

Eigen::Matrix3d rotation_zy(double about_z, double about_y) {
  return (Eigen::AngleAxisd(about_z, Vec3d::UnitZ()) * Eigen::AngleAxisd(about_y, Vec3d::UnitY())).toRotationMatrix();
}

// The shapes, in world units (metres, z up). Orientation-preserving maps of the cube, so the
// outward winding of the cube's sides stays outward.
std::vector<Part> sample_parts() {
  std::vector<Part> parts;
  Part column;
  column.shape = Shape::kColumn;
  column.center = {0, 0, 0.46};  // starts inside the plinth
  column.size = {0.17, 0.17, 1.45};
  column.twist = 1.1;
  parts.push_back(column);

  Part fin;  // thin blades through the column: thin parts with sharp edges
  fin.material = Material::kBronze;
  fin.center = {0.27, 0.02, 1.22};
  fin.axes = rotation_zy(0.5, 0.45) * Vec3d(0.17, 0.012, 0.27).asDiagonal();
  parts.push_back(fin);
  fin.center = {-0.22, -0.08, 0.88};
  fin.axes = rotation_zy(2.9, -0.35) * Vec3d(0.15, 0.010, 0.22).asDiagonal();
  parts.push_back(fin);

  Part arm;
  arm.shape = Shape::kArm;
  arm.material = Material::kBronze;
  arm.center = {-0.05, 0.05, 1.55};
  arm.axes.col(0) = Vec3d(-0.2, 1.0, 0.0).normalized() * 0.6;
  arm.size = {0.03, 0.035, 0.28};  // half width, half height, rise at the tip
  parts.push_back(arm);

  Part base;
  base.sculpture = false;
  base.seams = true;
  base.material = Material::kConcrete;
  base.center = {0, 0, 0.25};  // the plinth
  base.axes = Vec3d(0.42, 0.42, 0.25).asDiagonal();
  parts.push_back(base);
  base.material = Material::kWood;  // the near platform
  base.center = {0.15, -1.25, 0.05};
  base.axes = rotation_zy(0.12, 0) * Vec3d(0.55, 0.3, 0.05).asDiagonal();
  parts.push_back(base);
  base.material = Material::kConcrete;  // the far platform, higher
  base.center = {-0.2, 1.45, 0.18};
  base.axes = rotation_zy(-0.08, 0) * Vec3d(0.6, 0.3, 0.18).asDiagonal();
  parts.push_back(base);
  return parts;
}

// The world position of cube point p in [-1, 1]^3 (on the cube's surface).
Vec3d map_point(const Part& part, const Vec3d& p) {
  switch (part.shape) {
    case Shape::kBox: return part.center + part.axes * p;
    case Shape::kColumn: {
      const double h = 0.5 * (p.z() + 1);
      const double pi = std::numbers::pi;
      const double s = part.size.x() * (1 + 0.28 * std::sin(pi * h) - 0.12 * std::sin(3 * pi * h));
      double qx = p.x() * s, qy = p.y() * s;
      if (p.y() == -1) {  // the carved niche, on the front side only: a deep bowl
        const double u = p.x() / 0.62, w = (p.z() - 0.15) / 0.42;
        const double d = 1 - u * u - w * w;
        if (d > 0) qy += 0.8 * s * std::sqrt(d);
      }
      const double theta = part.twist * h;
      const double c = std::cos(theta), sn = std::sin(theta);
      return part.center + Vec3d(c * qx - sn * qy, sn * qx + c * qy, h * part.size.z());
    }
    case Shape::kArm: {
      const double t = 0.5 * (p.x() + 1);
      const Vec3d dir = part.axes.col(0).normalized();
      const Vec3d up = Vec3d::UnitZ();
      const Vec3d side = up.cross(dir);  // (dir, side, up) is right-handed
      const Vec3d spine = part.center + part.axes.col(0) * t + up * (part.size.z() * t * t);
      return spine + side * (p.y() * part.size.x()) + up * (p.z() * part.size.y() * (1 - 0.45 * t));
    }
  }
  return p;
}

struct LatticeVertex {
  std::uint8_t part = 0;
  std::uint8_t level = 0;  // 0: coarse; l: made by the l-th subdivision of the dense patch
  std::array<std::int32_t, 3> ijk{};
};

std::uint64_t lattice_key(const LatticeVertex& v) {
  return std::uint64_t{v.part} << 57 | std::uint64_t(static_cast<std::uint32_t>(v.ijk[0])) << 38 |
         std::uint64_t(static_cast<std::uint32_t>(v.ijk[1])) << 19 |
         std::uint64_t(static_cast<std::uint32_t>(v.ijk[2]));
}

Vec3d cube_point(const Part& part, const std::array<std::int32_t, 3>& ijk) {
  Vec3d p;
  for (int a = 0; a < 3; ++a)
    p[a] = -1.0 + 2.0 * static_cast<double>(ijk[static_cast<std::size_t>(a)]) /
                      static_cast<double>(part.cells[static_cast<std::size_t>(a)] * kFine);
  return p;
}

class MeshBuilder {
 public:
  std::vector<LatticeVertex> vertices;
  std::vector<std::uint32_t> faces;
  std::vector<std::uint8_t> face_part;
  std::vector<std::uint8_t> face_side;  // 0..5: axis * 2 + (positive side)
  std::uint32_t seam_duplicates = 0;

  // The six sides of part `index`, outward winding. Shared parts weld the sides' borders.
  void add_part(const std::vector<Part>& parts, std::uint8_t index) {
    const Part& part = parts[index];
    std::unordered_map<std::uint64_t, std::uint32_t> border;  // shared parts: cube-edge vertices
    const std::uint32_t first_vertex = static_cast<std::uint32_t>(vertices.size());
    for (int axis = 0; axis < 3; ++axis) {
      const int b = (axis + 1) % 3, c = (axis + 2) % 3;  // b x c = axis
      const std::int32_t nb = part.cells[static_cast<std::size_t>(b)], nc = part.cells[static_cast<std::size_t>(c)];
      for (int positive = 0; positive < 2; ++positive) {
        const std::int32_t fixed = positive ? part.cells[static_cast<std::size_t>(axis)] * kFine : 0;
        std::vector<std::uint32_t> grid(static_cast<std::size_t>((nb + 1) * (nc + 1)));
        for (std::int32_t j = 0; j <= nc; ++j)
          for (std::int32_t i = 0; i <= nb; ++i) {
            LatticeVertex v;
            v.part = index;
            v.ijk[static_cast<std::size_t>(axis)] = fixed;
            v.ijk[static_cast<std::size_t>(b)] = i * kFine;
            v.ijk[static_cast<std::size_t>(c)] = j * kFine;
            const bool on_border = i == 0 || j == 0 || i == nb || j == nc;
            std::uint32_t id = static_cast<std::uint32_t>(vertices.size());
            if (on_border && !part.seams) {
              const auto [it, fresh] = border.try_emplace(lattice_key(v), id);
              id = it->second;
              if (fresh) vertices.push_back(v);
            } else {
              vertices.push_back(v);
            }
            grid[static_cast<std::size_t>(j * (nb + 1) + i)] = id;
          }
        const std::uint8_t side = static_cast<std::uint8_t>(2 * axis + positive);
        for (std::int32_t j = 0; j < nc; ++j)
          for (std::int32_t i = 0; i < nb; ++i) {
            const auto at = [&](std::int32_t di, std::int32_t dj) {
              return grid[static_cast<std::size_t>((j + dj) * (nb + 1) + i + di)];
            };
            // Counter-clockwise seen from outside: (b, c) order on the positive side.
            std::array<std::uint32_t, 6> quad{at(0, 0), at(1, 0), at(1, 1), at(0, 0), at(1, 1), at(0, 1)};
            if (!positive) {
              std::swap(quad[1], quad[2]);
              std::swap(quad[4], quad[5]);
            }
            for (std::uint32_t k = 0; k < 6; k += 3) add_face(quad[k], quad[k + 1], quad[k + 2], index, side);
          }
      }
    }
    if (part.seams) {
      // Copies beyond the first of each lattice point on the cube's surface.
      const std::int64_t nx = part.cells[0], ny = part.cells[1], nz = part.cells[2];
      const std::int64_t distinct = (nx + 1) * (ny + 1) * (nz + 1) - (nx - 1) * (ny - 1) * (nz - 1);
      seam_duplicates +=
          static_cast<std::uint32_t>(static_cast<std::int64_t>(vertices.size() - first_vertex) - distinct);
    }
  }

  void add_face(std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint8_t part, std::uint8_t side) {
    faces.insert(faces.end(), {a, b, c});
    face_part.push_back(part);
    face_side.push_back(side);
  }
};

// The dense patch (close-up photos): coarse faces of the column's front side around the niche,
// subdivided 1-to-4 kDenseLevels times with new vertices on the true surface; each coarse face
// with one edge on the patch is fanned to that edge's new vertices, so the mesh stays conforming.
struct DensePatch {
  std::uint32_t faces = 0;         // patch faces after subdivision
  std::vector<bool> touched_face;  // coarse faces replaced (patch and fans)
};

DensePatch add_dense_patch(MeshBuilder& mb, const Part& column, std::uint64_t target_coarse_faces) {
  DensePatch patch;
  const std::uint32_t F = static_cast<std::uint32_t>(mb.face_part.size());
  patch.touched_face.assign(F, false);
  constexpr std::uint8_t kFront = 2;  // axis y, negative side: where the niche is
  const std::int32_t nx = column.cells[0], nz = column.cells[2];
  std::vector<std::uint32_t> front;
  for (std::uint32_t f = 0; f < F; ++f)
    if (mb.face_part[f] == 0 && mb.face_side[f] == kFront) front.push_back(f);
  // An ellipse in the side's (x, z) parameters holding about target_coarse_faces faces,
  // kept two cells away from the side's border so that every face it touches is on this side.
  const double fraction = static_cast<double>(target_coarse_faces) / static_cast<double>(front.size());
  const double ru = std::min(0.8, std::sqrt(4 * fraction / (0.7 * std::numbers::pi))), rz = 0.7 * ru;
  const auto inside_margin = [&](const LatticeVertex& v) {
    return v.ijk[0] >= 2 * kFine && v.ijk[0] <= (nx - 2) * kFine && v.ijk[2] >= 2 * kFine &&
           v.ijk[2] <= (nz - 2) * kFine;
  };
  std::vector<bool> in_patch(F, false);
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> edge_faces;
  const auto edge_key = [](std::uint32_t a, std::uint32_t b) {
    return std::uint64_t{std::min(a, b)} << 32 | std::max(a, b);
  };
  for (std::uint32_t f : front) {
    Vec3d centroid = Vec3d::Zero();
    bool margin = true;
    for (int k = 0; k < 3; ++k) {
      const LatticeVertex& v = mb.vertices[mb.faces[3 * f + static_cast<std::uint32_t>(k)]];
      centroid += cube_point(column, v.ijk) / 3.0;
      margin = margin && inside_margin(v);
    }
    const double u = centroid.x() / ru, w = (centroid.z() - 0.15) / rz;
    in_patch[f] = margin && u * u + w * w <= 1;
    for (int k = 0; k < 3; ++k)
      edge_faces[edge_key(mb.faces[3 * f + static_cast<std::uint32_t>(k)],
                          mb.faces[3 * f + static_cast<std::uint32_t>((k + 1) % 3)])]
          .push_back(f);
  }
  const auto patch_edges = [&](std::uint32_t f, std::array<bool, 3>& on) {
    int n = 0;
    for (int k = 0; k < 3; ++k) {
      on[static_cast<std::size_t>(k)] = false;
      for (std::uint32_t g : edge_faces[edge_key(mb.faces[3 * f + static_cast<std::uint32_t>(k)],
                                                 mb.faces[3 * f + static_cast<std::uint32_t>((k + 1) % 3)])])
        if (g != f && in_patch[g]) on[static_cast<std::size_t>(k)] = true;
      n += on[static_cast<std::size_t>(k)] ? 1 : 0;
    }
    return n;
  };
  // Faces with two or three edges on the patch join it, until none is left (a fan needs one).
  for (bool grew = true; grew;) {
    grew = false;
    for (std::uint32_t f : front) {
      std::array<bool, 3> on{};
      if (!in_patch[f] && patch_edges(f, on) >= 2) in_patch[f] = grew = true;
    }
  }

  std::unordered_map<std::uint64_t, std::uint32_t> midpoints;
  const auto midpoint = [&](std::uint32_t a, std::uint32_t b, std::uint8_t level) {
    LatticeVertex m;
    m.part = 0;
    m.level = level;
    for (std::size_t k = 0; k < 3; ++k) m.ijk[k] = (mb.vertices[a].ijk[k] + mb.vertices[b].ijk[k]) / 2;
    const auto [it, fresh] = midpoints.try_emplace(lattice_key(m), static_cast<std::uint32_t>(mb.vertices.size()));
    if (fresh) mb.vertices.push_back(m);
    return it->second;
  };
  std::vector<std::uint32_t> current;
  for (std::uint32_t f : front)
    if (in_patch[f]) {
      current.insert(current.end(), {mb.faces[3 * f], mb.faces[3 * f + 1], mb.faces[3 * f + 2]});
      patch.touched_face[f] = true;
    }
  for (std::uint8_t level = 1; level <= kDenseLevels; ++level) {
    std::vector<std::uint32_t> next;
    next.reserve(4 * current.size());
    for (std::size_t t = 0; t < current.size(); t += 3) {
      const std::uint32_t a = current[t], b = current[t + 1], c = current[t + 2];
      const std::uint32_t ab = midpoint(a, b, level), bc = midpoint(b, c, level), ca = midpoint(c, a, level);
      next.insert(next.end(), {a, ab, ca, ab, b, bc, ca, bc, c, ab, bc, ca});
    }
    current = std::move(next);
  }
  patch.faces = static_cast<std::uint32_t>(current.size() / 3);
  for (std::size_t t = 0; t < current.size(); t += 3)
    mb.add_face(current[t], current[t + 1], current[t + 2], 0, kFront);

  // The chain of dense vertices along a coarse edge a -> b (a and b included).
  const auto chain = [&](std::uint32_t a, std::uint32_t b) {
    std::vector<std::uint32_t> out{a};
    const std::int32_t steps = 1 << kDenseLevels;
    for (std::int32_t s = 1; s < steps; ++s) {
      LatticeVertex q;
      for (std::size_t k = 0; k < 3; ++k)
        q.ijk[k] = mb.vertices[a].ijk[k] + (mb.vertices[b].ijk[k] - mb.vertices[a].ijk[k]) * s / steps;
      out.push_back(midpoints.at(lattice_key(q)));
    }
    out.push_back(b);
    return out;
  };
  for (std::uint32_t f : front) {
    std::array<bool, 3> on{};
    if (in_patch[f] || patch_edges(f, on) != 1) continue;
    patch.touched_face[f] = true;
    const std::uint32_t k = on[0] ? 0u : on[1] ? 1u : 2u;
    const std::uint32_t a = mb.faces[3 * f + k], b = mb.faces[3 * f + (k + 1) % 3], c = mb.faces[3 * f + (k + 2) % 3];
    const std::vector<std::uint32_t> q = chain(a, b);
    for (std::size_t s = 0; s + 1 < q.size(); ++s) mb.add_face(q[s], q[s + 1], c, 0, kFront);
  }
  return patch;
}

// Smooth value noise in [0, 1] (trilinear over hashed lattice values), for the albedo.
double value_noise(const Vec3d& p, std::uint64_t seed) {
  const Vec3d fl(std::floor(p.x()), std::floor(p.y()), std::floor(p.z()));
  const Vec3d t = p - fl;
  const auto corner = [&](int dx, int dy, int dz) {
    std::uint64_t h = seed;
    h = mix64(h ^ static_cast<std::uint64_t>(static_cast<std::int64_t>(fl.x()) + dx));
    h = mix64(h ^ static_cast<std::uint64_t>(static_cast<std::int64_t>(fl.y()) + dy));
    h = mix64(h ^ static_cast<std::uint64_t>(static_cast<std::int64_t>(fl.z()) + dz));
    return 0.5 * (signed_unit(h) + 1);
  };
  const auto smooth = [](double x) { return x * x * (3 - 2 * x); };
  const double sx = smooth(t.x()), sy = smooth(t.y()), sz = smooth(t.z());
  double v = 0;
  for (int dz = 0; dz < 2; ++dz)
    for (int dy = 0; dy < 2; ++dy)
      for (int dx = 0; dx < 2; ++dx)
        v += corner(dx, dy, dz) * (dx ? sx : 1 - sx) * (dy ? sy : 1 - sy) * (dz ? sz : 1 - sz);
  return v;
}

std::array<std::uint8_t, 3> albedo(Material material, const Vec3d& p, std::uint64_t seed, std::uint64_t vertex_hash) {
  Vec3d rgb = Vec3d::Zero();
  const double grain = signed_unit(vertex_hash);
  switch (material) {
    case Material::kStone: {  // warm sandstone with darker veins
      const double n = value_noise(p * 9.0, seed) * 0.6 + value_noise(p * 31.0, seed + 1) * 0.4;
      const double vein = std::pow(std::abs(std::sin(18.0 * p.z() + 7.0 * n)), 8.0);
      rgb = Vec3d(0.66, 0.60, 0.50) * (0.82 + 0.3 * n - 0.25 * vein) + Vec3d::Constant(0.02 * grain);
      break;
    }
    case Material::kBronze: {  // dark bronze with green patina in patches
      const double n = value_noise(p * 12.0, seed + 2);
      const double patina = std::clamp((n - 0.55) * 3.0, 0.0, 1.0);
      rgb = Vec3d(0.48, 0.32, 0.17) * (1 - patina) + Vec3d(0.32, 0.52, 0.43) * patina + Vec3d::Constant(0.03 * grain);
      break;
    }
    case Material::kConcrete: {
      const double n = value_noise(p * 6.0, seed + 3);
      rgb = Vec3d::Constant(0.50 + 0.12 * n + 0.05 * grain);
      break;
    }
    case Material::kWood: {  // planks along x with growth rings
      const double n = value_noise(Vec3d(p.x() * 2.0, p.y() * 14.0, p.z() * 14.0), seed + 4);
      const double ring = 0.5 + 0.5 * std::sin(60.0 * (p.y() + 0.08 * n));
      rgb = Vec3d(0.55, 0.37, 0.21) * (0.75 + 0.25 * ring) + Vec3d::Constant(0.02 * grain);
      break;
    }
  }
  std::array<std::uint8_t, 3> out{};
  for (std::size_t k = 0; k < 3; ++k)
    out[k] = static_cast<std::uint8_t>(std::lround(std::clamp(rgb[static_cast<Eigen::Index>(k)], 0.0, 1.0) * 255.0));
  return out;
}

// The faces of each vertex (CSR).
struct VertexFaces {
  std::vector<std::uint32_t> offsets, faces;
  VertexFaces(std::uint32_t vertex_count, const std::vector<std::uint32_t>& corners) {
    offsets.assign(std::size_t{vertex_count} + 1, 0);
    for (std::uint32_t v : corners) ++offsets[v + 1];
    for (std::uint32_t v = 0; v < vertex_count; ++v) offsets[v + 1] += offsets[v];
    faces.resize(corners.size());
    std::vector<std::uint32_t> cursor(offsets.begin(), offsets.end() - 1);
    for (std::size_t i = 0; i < corners.size(); ++i) faces[cursor[corners[i]]++] = static_cast<std::uint32_t>(i / 3);
  }
  std::span<const std::uint32_t> of(std::uint32_t v) const {
    return {faces.data() + offsets[v], faces.data() + offsets[v + 1]};
  }
};

float fold_zero(float x) { return x == 0.0f ? 0.0f : x; }
std::array<std::uint32_t, 3> position_bits(const std::vector<float>& pos, std::uint32_t v) {
  return {std::bit_cast<std::uint32_t>(fold_zero(pos[3 * std::size_t{v}])),
          std::bit_cast<std::uint32_t>(fold_zero(pos[3 * std::size_t{v} + 1])),
          std::bit_cast<std::uint32_t>(fold_zero(pos[3 * std::size_t{v} + 2]))};
}

// Moves every vertex of a lattice point by one float step in x (its seam copies with it), so
// that the duplicate and zero-area counts stay those made on purpose. Almost never needed.
void nudge(std::vector<float>& pos, const std::vector<std::uint64_t>& keys, std::uint64_t key) {
  for (std::size_t v = 0; v < keys.size(); ++v)
    if (keys[v] == key) pos[3 * v] = std::nextafter(pos[3 * v], 1e30f);
}

// Different lattice points at bit-identical positions or faces exactly collinear by accident:
// nudged until none is left. Returns the vertices sorted by position.
std::vector<std::uint32_t> make_accidents_impossible(std::vector<float>& pos, const std::vector<std::uint64_t>& keys,
                                                     const std::vector<std::uint32_t>& faces) {
  const std::uint32_t V = static_cast<std::uint32_t>(keys.size());
  std::vector<std::uint32_t> order(V);
  for (int round = 0; round < 16; ++round) {
    bool changed = false;
    for (std::uint32_t v = 0; v < V; ++v) order[v] = v;
    std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
      const auto pa = position_bits(pos, a), pb = position_bits(pos, b);
      return pa != pb ? pa < pb : a < b;
    });
    for (std::uint32_t i = 1; i < V; ++i)
      if (position_bits(pos, order[i]) == position_bits(pos, order[i - 1]) && keys[order[i]] != keys[order[i - 1]]) {
        nudge(pos, keys, keys[order[i]]);
        changed = true;
      }
    for (std::size_t f = 0; f < faces.size(); f += 3)
      if (points_collinear_exact(&pos[3 * std::size_t{faces[f]}], &pos[3 * std::size_t{faces[f + 1]}],
                                 &pos[3 * std::size_t{faces[f + 2]}])) {
        nudge(pos, keys, keys[faces[f]]);
        changed = true;
      }
    if (!changed) break;
  }
  return order;
}

// An exactly collinear sliver on edge (a, b): the apex is the midpoint when the float sums are
// exact, so (apex - a) = (b - a) / 2 in exact arithmetic.
bool exact_midpoint(const float* a, const float* b, std::array<float, 3>& m) {
  for (std::size_t k = 0; k < 3; ++k) {
    const float s = a[k] + b[k];
    if (static_cast<double>(s) != static_cast<double>(a[k]) + static_cast<double>(b[k])) return false;
    m[k] = s * 0.5f;
    if (static_cast<double>(m[k]) * 2.0 != static_cast<double>(s)) return false;
  }
  return true;
}

// Cameras orbiting the object's centre at `rows` elevations, upright, all with one focal length:
// the longest that keeps every vertex in every photo, with a margin.
std::vector<View> orbit_views(const SampleOptions& options, const Vec3d& center, double radius,
                              const std::vector<float>& positions) {
  const double W = options.width, H = options.height;
  const double distance = 2.2 * radius;  // outside the bounding sphere: every vertex in front
  std::vector<View> views;
  const double deg = std::numbers::pi / 180.0;
  for (std::uint32_t r = 0; r < options.rows; ++r) {
    const double elevation = options.rows == 1
                                 ? 12.0 * deg
                                 : (35.0 - 43.0 * static_cast<double>(r) / static_cast<double>(options.rows - 1)) * deg;
    for (std::uint32_t k = 0; k < options.views_per_row; ++k) {
      const double azimuth =
          2 * std::numbers::pi * static_cast<double>(k) / static_cast<double>(options.views_per_row) -
          0.5 * std::numbers::pi;  // view 0 of each row faces the niche (from -y)
      const Vec3d eye = center + distance * Vec3d(std::cos(elevation) * std::cos(azimuth),
                                                  std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
      const Vec3d z = (center - eye).normalized();
      const Vec3d y = (-Vec3d::UnitZ() + z.z() * z).normalized();  // image down = world down
      const Vec3d x = y.cross(z);
      View view;
      view.id = r * options.views_per_row + k;
      char name[32];
      std::snprintf(name, sizeof name, "sample_%04u", view.id);
      view.name = name;
      view.registered = true;
      view.camera_R_world.row(0) = x.transpose();
      view.camera_R_world.row(1) = y.transpose();
      view.camera_R_world.row(2) = z.transpose();
      view.camera_t_world = -(view.camera_R_world * eye);
      views.push_back(std::move(view));
    }
  }
  // The widest the object appears, as tangents of the angle off the optical axis.
  double max_x = 1e-9, max_y = 1e-9;
  for (const View& view : views) {
    const Eigen::Matrix3d R = view.camera_R_world;
    const Vec3d t = view.camera_t_world;
    for (std::size_t v = 0; v < positions.size(); v += 3) {
      const Vec3d c = R * Vec3d(positions[v], positions[v + 1], positions[v + 2]) + t;
      max_x = std::max(max_x, std::abs(c.x() / c.z()));
      max_y = std::max(max_y, std::abs(c.y() / c.z()));
    }
  }
  const double f_px = 0.92 * std::min(0.5 * W / max_x, 0.5 * H / max_y);
  const double focal = f_px / std::max(W, H);  // MVE's normalised focal length
  for (View& view : views) {
    view.camera.width = options.width;
    view.camera.height = options.height;
    view.camera.fx = view.camera.fy = focal * std::max(W, H);  // as MVE calibrates it
    view.camera.cx = 0.5 * W;
    view.camera.cy = 0.5 * H;
    view.camera.model = CameraModel::kPinhole;
    view.features_camera = view.camera;
  }
  return views;
}

}  // namespace

SampleScene make_sample_scene(const SampleOptions& options) {
  SampleScene scene;
  SampleTruth& truth = scene.truth;
  truth.seed = options.seed;
  std::vector<Part> parts = sample_parts();

  // Edge length for the requested face count: 2 faces per square of edge^2 on the sculpture,
  // kBaseCoarsening^2 fewer on the plinth and platforms; the dense patch counts 4^L times.
  const double requested = static_cast<double>(std::max<std::uint64_t>(options.triangles, 2000));
  const double dense_coarse = kDenseShare * requested / static_cast<double>(1u << (2 * kDenseLevels));
  const double coarse_faces = requested - dense_coarse * (static_cast<double>(1u << (2 * kDenseLevels)) - 1);
  double weighted_area = 0;
  for (const Part& part : parts) {
    double area = 0;
    if (part.shape == Shape::kBox) {
      const Vec3d h(part.axes.col(0).norm(), part.axes.col(1).norm(), part.axes.col(2).norm());
      area = 8 * (h.x() * h.y() + h.y() * h.z() + h.z() * h.x());
    } else if (part.shape == Shape::kColumn) {
      area = 4 * 2 * 1.1 * part.size.x() * part.size.z();
    } else {
      area = 2 * (2 * part.size.x() + 2 * part.size.y()) * part.axes.col(0).norm();
    }
    weighted_area += part.sculpture ? area : area / (kBaseCoarsening * kBaseCoarsening);
  }
  const double edge = std::sqrt(2 * weighted_area / coarse_faces);
  const auto cells = [](double length, double e, std::int32_t at_least) {
    return std::max<std::int32_t>(at_least, static_cast<std::int32_t>(std::lround(length / e)));
  };
  for (Part& part : parts) {
    part.edge = part.sculpture ? edge : edge * kBaseCoarsening;
    if (part.shape == Shape::kBox) {
      for (int a = 0; a < 3; ++a)
        part.cells[static_cast<std::size_t>(a)] = cells(2 * part.axes.col(a).norm(), part.edge, 1);
    } else if (part.shape == Shape::kColumn) {
      part.cells = {cells(2.2 * part.size.x(), part.edge, 8), cells(2.2 * part.size.x(), part.edge, 8),
                    cells(part.size.z(), part.edge, 8)};
    } else {
      part.cells = {cells(part.axes.col(0).norm(), part.edge, 4), cells(2 * part.size.x(), part.edge, 1),
                    cells(2 * part.size.y(), part.edge, 1)};
    }
  }

  MeshBuilder mb;
  for (std::size_t p = 0; p < parts.size(); ++p) mb.add_part(parts, static_cast<std::uint8_t>(p));
  const std::uint32_t coarse_face_count = static_cast<std::uint32_t>(mb.face_part.size());
  DensePatch dense = add_dense_patch(mb, parts[0], static_cast<std::uint64_t>(std::llround(dense_coarse)));
  truth.dense_faces = dense.faces;
  truth.dense_levels = kDenseLevels;
  truth.duplicate_vertices = mb.seam_duplicates;

  // Faces in their final order: the untouched coarse ones, then the patch and its fans.
  std::vector<std::uint32_t> faces;
  std::vector<std::uint8_t> face_part;
  std::vector<bool> face_dense;
  faces.reserve(mb.faces.size());
  for (std::uint32_t f = 0; f < mb.face_part.size(); ++f) {
    if (f < coarse_face_count && dense.touched_face[f]) continue;
    faces.insert(faces.end(), {mb.faces[3 * f], mb.faces[3 * f + 1], mb.faces[3 * f + 2]});
    face_part.push_back(mb.face_part[f]);
    face_dense.push_back(f >= coarse_face_count);
  }

  // Positions: the shape at the lattice point, plus noise that is a function of the lattice
  // point (seam copies move together), smaller on the finer levels of the dense patch.
  const std::uint32_t V = static_cast<std::uint32_t>(mb.vertices.size());
  std::vector<float> positions(3 * std::size_t{V});
  std::vector<std::uint64_t> keys(V);
  std::vector<std::uint8_t> rgb(3 * std::size_t{V});
  const std::uint64_t seed_hash = mix64(options.seed ^ 0x5A3E11E5ull);
  for (std::uint32_t v = 0; v < V; ++v) {
    const LatticeVertex& lv = mb.vertices[v];
    const Part& part = parts[lv.part];
    keys[v] = lattice_key(lv);
    const Vec3d clean = map_point(part, cube_point(part, lv.ijk));
    const std::uint64_t h = mix64(seed_hash ^ keys[v]);
    const double amp = kNoiseRelative * part.edge * (part.sculpture ? 1.0 : 0.5) / static_cast<double>(1u << lv.level);
    const Vec3d noisy = clean + amp * Vec3d(signed_unit(h), signed_unit(mix64(h + 1)), signed_unit(mix64(h + 2)));
    for (int k = 0; k < 3; ++k)
      positions[3 * std::size_t{v} + static_cast<std::size_t>(k)] = static_cast<float>(noisy[k]);
    const std::array<std::uint8_t, 3> c = albedo(part.material, clean, seed_hash, mix64(h + 3));
    std::copy(c.begin(), c.end(), rgb.begin() + 3 * std::ptrdiff_t{v});
  }
  const std::vector<std::uint32_t> by_position = make_accidents_impossible(positions, keys, faces);

  // Defect sites, each with its 1-ring kept away from every other site and the dense patch.
  const VertexFaces vf(V, faces);
  std::vector<bool> blocked(V, false);
  const auto block_around = [&](std::uint32_t v) {
    for (std::uint32_t f : vf.of(v))
      for (int k = 0; k < 3; ++k) blocked[faces[3 * std::size_t{f} + static_cast<std::size_t>(k)]] = true;
  };
  const auto free_face = [&](std::uint32_t f) {
    return !blocked[faces[3 * std::size_t{f}]] && !blocked[faces[3 * std::size_t{f} + 1]] &&
           !blocked[faces[3 * std::size_t{f} + 2]];
  };
  const std::uint32_t F = static_cast<std::uint32_t>(face_part.size());
  for (std::uint32_t f = 0; f < F; ++f)
    if (face_dense[f])
      for (int k = 0; k < 3; ++k) block_around(faces[3 * std::size_t{f} + static_cast<std::size_t>(k)]);
  std::vector<std::uint32_t> candidates;  // faces of the welded parts (holes, flips, slivers)
  for (std::uint32_t f = 0; f < F; ++f)
    if (!parts[face_part[f]].seams && !face_dense[f]) candidates.push_back(f);
  std::uint64_t rng = mix64(options.seed ^ 0xD1CEull);
  const auto pick = [&] {
    rng = mix64(rng);
    return candidates[rng % candidates.size()];
  };

  std::vector<bool> removed(F, false), flipped(F, false);
  for (std::uint32_t tries = 0; truth.holes < kHoles && tries < 1000 * kHoles; ++tries) {
    const std::uint32_t f = pick();
    const std::uint32_t v = faces[3 * std::size_t{f} + (rng >> 40) % 3];
    bool ok = true;
    for (std::uint32_t g : vf.of(v)) ok = ok && free_face(g);
    if (!ok) continue;
    for (std::uint32_t g : vf.of(v)) {
      removed[g] = true;
      for (int k = 0; k < 3; ++k) block_around(faces[3 * std::size_t{g} + static_cast<std::size_t>(k)]);
    }
    ++truth.holes;
    truth.hole_faces_removed += static_cast<std::uint32_t>(vf.of(v).size());
  }
  for (std::uint32_t tries = 0; truth.flipped_faces < kFlips && tries < 1000 * kFlips; ++tries) {
    const std::uint32_t f = pick();
    if (!free_face(f)) continue;
    flipped[f] = true;
    for (int k = 0; k < 3; ++k) block_around(faces[3 * std::size_t{f} + static_cast<std::size_t>(k)]);
    ++truth.flipped_faces;
  }
  std::vector<std::array<float, 3>> apexes;
  std::vector<std::array<std::uint32_t, 2>> sliver_edges;
  for (std::uint32_t tries = 0; apexes.size() < kSlivers && tries < 1000 * kSlivers; ++tries) {
    const std::uint32_t f = pick();
    const std::uint32_t k = static_cast<std::uint32_t>((rng >> 40) % 3);
    const std::uint32_t a = faces[3 * std::size_t{f} + k], b = faces[3 * std::size_t{f} + (k + 1) % 3];
    bool ok = true;
    for (std::uint32_t g : vf.of(a)) ok = ok && free_face(g);
    for (std::uint32_t g : vf.of(b)) ok = ok && free_face(g);
    std::array<float, 3> m{};
    if (!ok || !exact_midpoint(&positions[3 * std::size_t{a}], &positions[3 * std::size_t{b}], m)) continue;
    // The apex must not land on a vertex (it would be welded) nor on another apex.
    const std::array<std::uint32_t, 3> mb_bits{std::bit_cast<std::uint32_t>(fold_zero(m[0])),
                                               std::bit_cast<std::uint32_t>(fold_zero(m[1])),
                                               std::bit_cast<std::uint32_t>(fold_zero(m[2]))};
    const auto hit = std::lower_bound(
        by_position.begin(), by_position.end(), mb_bits,
        [&](std::uint32_t v, const std::array<std::uint32_t, 3>& bits) { return position_bits(positions, v) < bits; });
    if (hit != by_position.end() && position_bits(positions, *hit) == mb_bits) continue;
    if (std::find(apexes.begin(), apexes.end(), m) != apexes.end()) continue;
    for (std::uint32_t g : vf.of(a))
      for (int c = 0; c < 3; ++c) block_around(faces[3 * std::size_t{g} + static_cast<std::size_t>(c)]);
    for (std::uint32_t g : vf.of(b))
      for (int c = 0; c < 3; ++c) block_around(faces[3 * std::size_t{g} + static_cast<std::size_t>(c)]);
    apexes.push_back(m);
    sliver_edges.push_back({a, b});
  }
  truth.zero_area_faces = static_cast<std::uint32_t>(apexes.size());

  // The mesh as written.
  TriangleMesh& mesh = scene.mesh;
  mesh.positions = std::move(positions);
  mesh.faces.reserve(faces.size() + 3 * apexes.size());
  for (std::uint32_t f = 0; f < F; ++f) {
    if (removed[f]) continue;
    const std::uint32_t a = faces[3 * std::size_t{f}], b = faces[3 * std::size_t{f} + 1],
                        c = faces[3 * std::size_t{f} + 2];
    if (flipped[f])
      mesh.faces.insert(mesh.faces.end(), {a, c, b});
    else
      mesh.faces.insert(mesh.faces.end(), {a, b, c});
  }
  for (std::size_t s = 0; s < apexes.size(); ++s) {
    const std::uint32_t m = mesh.vertex_count();
    mesh.positions.insert(mesh.positions.end(), apexes[s].begin(), apexes[s].end());
    for (std::size_t k = 0; k < 3; ++k)
      rgb.push_back(static_cast<std::uint8_t>(
          (rgb[3 * std::size_t{sliver_edges[s][0]} + k] + rgb[3 * std::size_t{sliver_edges[s][1]} + k]) / 2));
    mesh.faces.insert(mesh.faces.end(), {sliver_edges[s][0], m, sliver_edges[s][1]});
  }
  scene.vertex_rgb = std::move(rgb);

  truth.vertices = mesh.vertex_count();
  truth.faces = mesh.face_count();
  truth.components = static_cast<std::uint32_t>(parts.size());
  truth.unreferenced_vertices = truth.holes + truth.zero_area_faces;
  truth.clean_vertices = truth.vertices - truth.duplicate_vertices - truth.unreferenced_vertices;
  truth.clean_faces = truth.faces - truth.zero_area_faces;
  truth.boundary_edges = truth.hole_faces_removed;  // a removed 1-ring of n faces leaves n edges
  truth.inconsistent_edges = 3 * truth.flipped_faces;

  // What the cameras look at: the centre of the mesh's bounding box.
  Vec3d lo = Vec3d::Constant(1e300), hi = Vec3d::Constant(-1e300);
  for (std::uint32_t v = 0; v < mesh.vertex_count(); ++v) {
    const Vec3d p = mesh.position(v).cast<double>();
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  scene.object_center = 0.5 * (lo + hi);
  for (std::uint32_t v = 0; v < mesh.vertex_count(); ++v)
    scene.object_radius = std::max(scene.object_radius, (mesh.position(v).cast<double>() - scene.object_center).norm());
  scene.views = orbit_views(options, scene.object_center, scene.object_radius, mesh.positions);
  return scene;
}

}  // namespace tangible
