#include "trajectories.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <span>

#include "tangible/mesh/conventions.h"

namespace tangible::bench {

namespace {

struct Frame {
  Vec3f down;  // rays travel along it, into the front of the surface
  Vec3f u, w;  // the plane the rays start from
  Vec3f center;
  float reach;  // bounding-box diagonal
};

Frame frame_of(const HapticMesh& mesh) {
  Vec3d mean = Vec3d::Zero();
  for (FaceId f = 0; f < mesh.face_count(); ++f) {
    const Vec3d a = mesh.position(mesh.face_vertex(f, 0)).cast<double>();
    const Vec3d b = mesh.position(mesh.face_vertex(f, 1)).cast<double>();
    const Vec3d c = mesh.position(mesh.face_vertex(f, 2)).cast<double>();
    mean += (b - a).cross(c - a);  // area-weighted normal
  }
  Frame fr;
  fr.down = mean.norm() > 1e-12 ? Vec3f(-mean.normalized().cast<float>()) : Vec3f(0, 0, -1);
  fr.u = fr.down.unitOrthogonal();
  fr.w = fr.down.cross(fr.u);
  fr.center = 0.5f * (mesh.bbox_min() + mesh.bbox_max());
  fr.reach = (mesh.bbox_max() - mesh.bbox_min()).norm();
  return fr;
}

// Surface point under plane coordinates (a, b), if the ray hits a front face.
bool surface_at(const EmbreeRayCaster& caster, const Frame& fr, float a, float b, Vec3f& out) {
  const Vec3f origin = fr.center + a * fr.u + b * fr.w - fr.reach * fr.down;
  float t = 0;
  Vec3f n;
  if (!caster.cast(origin, fr.down, 2 * fr.reach, t, n) || n.dot(fr.down) >= 0) return false;
  out = origin + t * fr.down;
  return true;
}

// Points of `path` resampled at `step` arc length, ping-ponging until `ticks` points.
std::vector<Vec3f> resample(const std::vector<Vec3f>& path, float step, std::uint32_t ticks) {
  std::vector<Vec3f> out;
  if (path.size() < 2) return out;
  std::size_t i = 0;
  int dir = 1;
  Vec3f at = path[0];
  while (out.size() < ticks) {
    out.push_back(at);
    float left = step;
    while (left > 0) {
      const std::size_t next = i + static_cast<std::size_t>(dir);
      const Vec3f target = path[next];
      const float d = (target - at).norm();
      if (d > left) {
        at += (target - at) * (left / d);
        left = 0;
      } else {
        at = target;
        left -= d;
        i = next;
        if (i == 0 || i + 1 == path.size()) dir = -dir;
      }
    }
  }
  return out;
}

std::vector<Vec3f> sliding(const HapticModel& model, const EmbreeRayCaster& caster, const Frame& fr,
                           const TrajectoryOptions& o, double mm_per_tick, std::mt19937_64& rng) {
  const float unit = static_cast<float>(1.0 / o.mm_per_world_unit);  // world units per mm
  const float sample = 0.05f * unit;
  std::uniform_real_distribution<float> offset(-0.15f * fr.reach, 0.15f * fr.reach);
  std::uniform_real_distribution<float> angle(0, 6.2831853f);
  std::vector<Vec3f> best;
  for (int attempt = 0; attempt < 40 && best.size() < 2000; ++attempt) {
    const float theta = angle(rng), a0 = offset(rng), b0 = offset(rng);
    const float ca = std::cos(theta), sa = std::sin(theta);
    std::vector<Vec3f> run;
    for (float s = -0.5f * fr.reach; s <= 0.5f * fr.reach; s += sample) {
      Vec3f p;
      if (surface_at(caster, fr, a0 + s * ca, b0 + s * sa, p)) {
        run.push_back(p + fr.down * static_cast<float>(o.depth_mm) * unit);
      } else {
        if (run.size() > best.size()) best = run;
        run.clear();
      }
    }
    if (run.size() > best.size()) best = run;
  }
  (void)model;
  if (best.size() < 2) return {};
  // Approach from 5 mm above the first point, then slide.
  std::vector<Vec3f> path;
  path.push_back(best.front() - fr.down * 5 * unit);
  path.insert(path.end(), best.begin(), best.end());
  return resample(path, static_cast<float>(mm_per_tick) * unit, o.ticks);
}

std::vector<Vec3f> strikes(const EmbreeRayCaster& caster, const Frame& fr, const TrajectoryOptions& o,
                           std::mt19937_64& rng) {
  const float unit = static_cast<float>(1.0 / o.mm_per_world_unit);
  const float step = static_cast<float>(o.fast_mm_per_tick) * unit;
  std::uniform_real_distribution<float> offset(-0.3f * fr.reach, 0.3f * fr.reach);
  std::vector<Vec3f> out;
  Vec3f at;
  bool started = false;
  auto move_to = [&](const Vec3f& target) {
    const float d = (target - at).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(d / step)));
    for (int k = 1; k <= n && out.size() < o.ticks; ++k) out.push_back(at + (target - at) * (float(k) / float(n)));
    at = target;
  };
  for (int attempt = 0; out.size() < o.ticks && attempt < 100000; ++attempt) {
    Vec3f s;
    if (!surface_at(caster, fr, offset(rng), offset(rng), s)) continue;
    const Vec3f above = s - fr.down * 10 * unit, below = s + fr.down * 2 * unit;
    if (!started) {
      at = above;
      started = true;
    }
    move_to(above);
    move_to(below);
    for (int k = 0; k < 10 && out.size() < o.ticks; ++k) out.push_back(below);
    move_to(above);
  }
  return out;
}

}  // namespace

double touch_scale_mm_per_unit(const HapticMesh& mesh) {
  const Vec3f e = mesh.bbox_max() - mesh.bbox_min();
  return std::min({160.0 / std::max(e.x(), 1e-12f), 120.0 / std::max(e.y(), 1e-12f), 70.0 / std::max(e.z(), 1e-12f)});
}

std::vector<Trajectory> make_trajectories(const HapticModel& model, const EmbreeRayCaster& caster,
                                          const TrajectoryOptions& options) {
  const Frame fr = frame_of(model.mesh);
  std::mt19937_64 rng(options.seed);
  std::vector<Trajectory> out;
  out.push_back(
      {"slide-slow", options.slow_mm_per_tick, sliding(model, caster, fr, options, options.slow_mm_per_tick, rng)});
  out.push_back(
      {"slide-fast", options.fast_mm_per_tick, sliding(model, caster, fr, options, options.fast_mm_per_tick, rng)});
  out.push_back({"strikes", options.fast_mm_per_tick, strikes(caster, fr, options, rng)});
  return out;
}

namespace {

// ---- The stress trajectories (issue 8) ----

using Rng = std::mt19937_64;

float uniform(Rng& rng, double lo, double hi) {
  return static_cast<float>(std::uniform_real_distribution<double>(lo, hi)(rng));
}

// Appends HIP points, never stepping more than max_step (world units) between two.
class PathBuilder {
 public:
  PathBuilder(std::vector<Vec3f>& out, std::size_t limit, float max_step)
      : out_(out), limit_(limit), max_step_(max_step) {}
  bool full() const { return out_.size() >= limit_; }
  Vec3f at() const { return out_.back(); }
  // Straight to `target`, steps of `step` (at most max_step).
  void move_to(const Vec3f& target, float step) {
    if (out_.empty()) {
      out_.push_back(target);
      return;
    }
    const Vec3f from = out_.back();
    const float d = (target - from).norm();
    const float s = std::min(step, max_step_);
    const int n = std::max(1, static_cast<int>(std::ceil(d / s)));
    for (int k = 1; k <= n && !full(); ++k)
      out_.push_back(from + (target - from) * (static_cast<float>(k) / static_cast<float>(n)));
  }
  // The next point of a path whose own steps are short; split where it is not.
  void push(const Vec3f& p) { move_to(p, max_step_); }
  void hold(int ticks, float jitter, Rng& rng) {
    const Vec3f c = at();
    for (int k = 0; k < ticks && !full(); ++k)
      out_.push_back(c + jitter * Vec3f(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1)));
  }

 private:
  std::vector<Vec3f>& out_;
  std::size_t limit_;
  float max_step_;
};

Vec3f corner_of(const HapticMesh& m, FaceId f, std::uint32_t i) { return m.position(m.face_vertex(f, i)); }

// In the plane of face f, the unit direction across edge i (corners i, i+1) pointing out of f.
Vec3f outward(const HapticMesh& m, FaceId f, std::uint32_t i) {
  const Vec3f a = corner_of(m, f, conventions::face_edge_start(i)), b = corner_of(m, f, conventions::face_edge_end(i));
  return (b - a).cross(m.face_normal(f)).normalized();
}

// The local index of edge e in face f, or 3.
std::uint32_t local_edge(const HapticMesh& m, FaceId f, EdgeId e) {
  for (std::uint32_t i = 0; i < 3; ++i)
    if (m.face_edge(f, i) == e) return i;
  return 3;
}

// A straight walk over the faces: the direction is kept in the face's plane and unfolded
// across each interior edge (a geodesic on the mesh); boundary and non-manifold edges
// reflect it, so the walk stays on the surface.
class SurfaceWalker {
 public:
  explicit SurfaceWalker(const HapticMesh& mesh) : m_(mesh) {}

  void start(FaceId f, const Vec3f& p, const Vec3f& direction) {
    f_ = f;
    p_ = p;
    set_direction(direction);
  }
  void set_direction(const Vec3f& direction) {
    const Vec3f n = m_.face_normal(f_);
    Vec3f d = direction - direction.dot(n) * n;
    if (d.norm() < 1e-12f) d = n.unitOrthogonal();
    d_ = d.normalized();
  }
  // Turns the direction by `angle` about the face normal.
  void turn(float angle) {
    const Vec3f n = m_.face_normal(f_);
    set_direction(std::cos(angle) * d_ + std::sin(angle) * n.cross(d_));
  }

  // Moves `s` world units along the surface; false when the walk stopped (too many faces).
  bool advance(float s) {
    for (int guard = 0; guard < 4096; ++guard) {
      float t_exit = std::numeric_limits<float>::infinity();
      std::uint32_t exit = 3;
      for (std::uint32_t i = 0; i < 3; ++i) {
        const Vec3f out = outward(m_, f_, i);
        const float rate = d_.dot(out);
        if (rate <= 1e-7f) continue;
        const float h = std::max(0.0f, (corner_of(m_, f_, i) - p_).dot(out));
        if (h / rate < t_exit) {
          t_exit = h / rate;
          exit = i;
        }
      }
      if (exit == 3) return false;  // degenerate face
      if (t_exit >= s) {
        p_ += s * d_;
        return true;
      }
      p_ += t_exit * d_;
      s -= t_exit;
      const EdgeId e = m_.face_edge(f_, exit);
      const Vec3f out = outward(m_, f_, exit);
      const std::span<const FaceId> faces = m_.faces_of_edge(e);
      if (faces.size() != 2) {
        d_ -= 2 * d_.dot(out) * out;  // reflect at the rim
        continue;
      }
      const FaceId g = faces[0] == f_ ? faces[1] : faces[0];
      const std::uint32_t j = local_edge(m_, g, e);
      if (j == 3) return false;
      const Vec3f a = corner_of(m_, f_, conventions::face_edge_start(exit)),
                  b = corner_of(m_, f_, conventions::face_edge_end(exit));
      const Vec3f along = (b - a).normalized();
      const float da = d_.dot(along), db = d_.dot(out);
      f_ = g;
      set_direction(da * along - db * outward(m_, g, j));
      const Vec3f n = m_.face_normal(g);
      p_ -= (p_ - corner_of(m_, g, 0)).dot(n) * n;  // back onto the new face's plane
    }
    return false;
  }

  FaceId face() const { return f_; }
  const Vec3f& point() const { return p_; }
  // The vertex normals interpolated at the point (the face normal where they disagree with it).
  Vec3f normal() const {
    const Vec3f a = corner_of(m_, f_, 0), b = corner_of(m_, f_, 1), c = corner_of(m_, f_, 2);
    const Vec3f n = m_.face_normal(f_);
    const float area = (b - a).cross(c - a).dot(n);
    if (!(area > 0)) return n;
    const float wa = (b - p_).cross(c - p_).dot(n) / area, wb = (c - p_).cross(a - p_).dot(n) / area;
    const Vec3f s = wa * m_.vertex_normal(m_.face_vertex(f_, 0)) + wb * m_.vertex_normal(m_.face_vertex(f_, 1)) +
                    (1 - wa - wb) * m_.vertex_normal(m_.face_vertex(f_, 2));
    return s.norm() > 1e-6f && s.normalized().dot(n) > 0.2f ? Vec3f(s.normalized()) : n;
  }

 private:
  const HapticMesh& m_;
  FaceId f_ = 0;
  Vec3f p_ = Vec3f::Zero();
  Vec3f d_ = Vec3f::UnitX();
};

class StressMaker {
 public:
  StressMaker(const HapticMesh& mesh, const StressTrajectoryOptions& o)
      : m_(mesh), o_(o), unit_(static_cast<float>(1.0 / o.mm_per_world_unit)), rng_(o.seed) {
    cumulative_area_.resize(m_.face_count());
    double sum = 0;
    std::vector<std::pair<float, FaceId>> by_area(m_.face_count());
    for (FaceId f = 0; f < m_.face_count(); ++f) {
      const float a = face_area(f);
      sum += a;
      cumulative_area_[f] = sum;
      by_area[f] = {a, f};
    }
    // The densest region: the smallest 0.5 % of the faces (at least 50) with a positive area.
    std::sort(by_area.begin(), by_area.end());
    for (const auto& [a, f] : by_area)
      if (a > 0 && (dense_.size() < 50 || dense_.size() < m_.face_count() / 200)) dense_.push_back(f);
    boundary_of_vertex_.resize(m_.vertex_count());
    std::vector<std::pair<float, EdgeId>> ridges;
    for (EdgeId e = 0; e < m_.edge_count(); ++e) {
      const std::uint8_t flags = m_.edge_flags(e);
      if ((flags & kEdgeBoundary) && m_.faces_of_edge(e).size() == 1) {
        boundary_.push_back(e);
        boundary_of_vertex_[m_.edge_vertex(e, 0)].push_back(e);
        boundary_of_vertex_[m_.edge_vertex(e, 1)].push_back(e);
      }
      if ((flags & kEdgeConvex) && m_.faces_of_edge(e).size() == 2) {
        const std::span<const FaceId> f = m_.faces_of_edge(e);
        const float dot = std::clamp(m_.face_normal(f[0]).dot(m_.face_normal(f[1])), -1.0f, 1.0f);
        ridges.push_back({std::acos(dot), e});
      }
    }
    // Sharp ridges: dihedral turn above 60 degrees, or the 200 sharpest when fewer are.
    std::sort(ridges.begin(), ridges.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
    for (const auto& [angle, e] : ridges)
      if (angle > std::numbers::pi_v<float> / 3 || ridges_.size() < 200) ridges_.push_back(e);
  }

  std::vector<Trajectory> make() {
    std::vector<Trajectory> out;
    out.push_back(run("sweep", [&](PathBuilder& b) { sweep(b); }));
    out.push_back(run("strikes", [&](PathBuilder& b) { strike(b, random_face()); }));
    out.push_back(run("slide", [&](PathBuilder& b) { slide(b, random_face(), 5, 80); }));
    out.push_back(run("touches", [&](PathBuilder& b) { touch(b); }));
    if (!boundary_.empty()) {
      out.push_back(run("boundary", [&](PathBuilder& b) { along_boundary(b); }));
      out.push_back(run("holes", [&](PathBuilder& b) { over_rim(b); }));
    }
    if (!ridges_.empty()) out.push_back(run("ridges", [&](PathBuilder& b) { ridge(b); }));
    out.push_back(run("dense", [&](PathBuilder& b) {
      const FaceId f = dense_[std::uniform_int_distribution<std::size_t>(0, dense_.size() - 1)(rng_)];
      if (rng_() % 2)
        strike(b, f);
      else
        slide(b, f, 2, 20);
    }));
    return out;
  }

 private:
  template <typename Segment>
  Trajectory run(const char* name, Segment&& segment) {
    Trajectory t;
    t.name = name;
    t.speed_mm_per_tick = o_.max_mm_per_tick;
    t.hip.reserve(o_.ticks);
    PathBuilder b(t.hip, o_.ticks, mm(o_.max_mm_per_tick));
    // Start well outside the mesh, above its box.
    b.move_to(0.5f * (m_.bbox_min() + m_.bbox_max()) + Vec3f(0, 0, (m_.bbox_max() - m_.bbox_min()).norm()), mm(1));
    while (!b.full()) segment(b);
    return t;
  }

  float mm(double millimetres) const { return static_cast<float>(millimetres) * unit_; }
  // Mostly slow (a hand sliding), sometimes up to the maximum.
  float slide_step() {
    return uniform(rng_, 0, 1) < 0.7f ? mm(uniform(rng_, 0.02, o_.slow_mm_per_tick))
                                      : mm(uniform(rng_, o_.slow_mm_per_tick, o_.max_mm_per_tick));
  }
  float face_area(FaceId f) const {
    const Vec3f a = corner_of(m_, f, 0), b = corner_of(m_, f, 1), c = corner_of(m_, f, 2);
    return 0.5f * (b - a).cross(c - a).norm();
  }
  FaceId random_face() {
    const double x = std::uniform_real_distribution<double>(0, cumulative_area_.back())(rng_);
    const auto it = std::upper_bound(cumulative_area_.begin(), cumulative_area_.end(), x);
    return static_cast<FaceId>(
        std::min<std::size_t>(static_cast<std::size_t>(it - cumulative_area_.begin()), m_.face_count() - 1));
  }
  Vec3f random_point(FaceId f) {
    const float r1 = std::sqrt(uniform(rng_, 0, 1)), r2 = uniform(rng_, 0, 1);
    return (1 - r1) * corner_of(m_, f, 0) + r1 * (1 - r2) * corner_of(m_, f, 1) + r1 * r2 * corner_of(m_, f, 2);
  }
  // In the plane of face f, the unit direction from edge e into the face.
  Vec3f inward(FaceId f, EdgeId e) const { return -outward(m_, f, local_edge(m_, f, e)); }

  bool enters(const Vec3f& from, const Vec3f& to) const { return o_.enters_surface && o_.enters_surface(from, to); }
  // To `target` at full speed without entering the surface: straight, or through a point
  // outside the mesh's box. False (nothing added) when no such path was found.
  bool reach(PathBuilder& b, const Vec3f& target) {
    const Vec3f from = b.at();
    if (!enters(from, target)) {
      b.move_to(target, mm(o_.max_mm_per_tick));
      return true;
    }
    const Vec3f center = 0.5f * (m_.bbox_min() + m_.bbox_max());
    const float radius = 0.75f * (m_.bbox_max() - m_.bbox_min()).norm();
    for (int k = 0; k < 16; ++k) {
      const Vec3f dir = Vec3f(uniform(rng_, -1, 1), uniform(rng_, -1, 1), uniform(rng_, -1, 1)).normalized();
      const Vec3f via = center + radius * dir;
      if (!enters(from, via) && !enters(via, target)) {
        b.move_to(via, mm(o_.max_mm_per_tick));
        b.move_to(target, mm(o_.max_mm_per_tick));
        return true;
      }
    }
    return false;
  }
  // A segment's start: `height` mm out from `surface` along `normal`, reached from outside,
  // with nothing between it and the surface. False: choose another segment.
  bool approach(PathBuilder& b, const Vec3f& surface, const Vec3f& normal, double height) {
    const Vec3f above = surface + normal * mm(height);
    if (++failed_ > 1000) {  // a mesh with no clear place left: go straight
      b.move_to(above, mm(o_.max_mm_per_tick));
      return true;
    }
    if (enters(above, surface + normal * mm(0.01)) || !reach(b, above)) return false;
    failed_ = 0;
    return true;
  }

  void sweep(PathBuilder& b) {
    const Vec3f pad = Vec3f::Constant(0.1f * (m_.bbox_max() - m_.bbox_min()).norm());
    const Vec3f lo = m_.bbox_min() - pad, hi = m_.bbox_max() + pad;
    const Vec3f target(uniform(rng_, lo.x(), hi.x()), uniform(rng_, lo.y(), hi.y()), uniform(rng_, lo.z(), hi.z()));
    b.move_to(target, mm(uniform(rng_, 2, o_.max_mm_per_tick)));
  }

  void strike(PathBuilder& b, FaceId f) {
    const Vec3f p = random_point(f), n = m_.face_normal(f);
    const Vec3f above = p + n * mm(uniform(rng_, 5, 20)), below = p - n * mm(uniform(rng_, 0.5, 5));
    if (!approach(b, p, n, (above - p).norm() / mm(1))) return;
    b.move_to(below, mm(uniform(rng_, 2, o_.max_mm_per_tick)));
    b.hold(static_cast<int>(uniform(rng_, 5, 30)), mm(0.05), rng_);
    b.move_to(above, mm(uniform(rng_, 1, o_.max_mm_per_tick)));
  }

  // An ordinary touch, in median edges e at 0.05-8 e a tick (log-uniform): in along a face
  // normal from 6 e out, pressed 1.5 e deep and held 30 ticks, slid 40 e along the face's plane
  // (the real surface rises and falls under it), slid back, and out along the approach line.
  void touch(PathBuilder& b) {
    const FaceId f = random_face();
    const Vec3f p = random_point(f), n = m_.face_normal(f);
    const float e = m_.median_edge_length();
    const float step = std::min(mm(o_.max_mm_per_tick), e * std::exp(uniform(rng_, std::log(0.05), std::log(8.0))));
    if (!approach(b, p, n, 6 * e / mm(1))) return;
    const Vec3f deep = p - 1.5f * e * n;
    const Vec3f u = n.unitOrthogonal();
    const float angle = uniform(rng_, 0, 2 * std::numbers::pi);
    const Vec3f tangent = std::cos(angle) * u + std::sin(angle) * n.cross(u);
    b.move_to(deep, step);
    b.hold(30, 0, rng_);
    b.move_to(deep + 40 * e * tangent, step);
    b.move_to(deep, step);
    b.move_to(p + 6 * e * n, step);
  }

  // Pushed under the surface at f and dragged `lo_mm`..`hi_mm` along it, turning now and then.
  void slide(PathBuilder& b, FaceId f, double lo_mm, double hi_mm) {
    SurfaceWalker walk(m_);
    const Vec3f p = random_point(f);
    const Vec3f n0 = m_.face_normal(f);
    walk.start(f, p, n0.unitOrthogonal());
    walk.turn(uniform(rng_, 0, 2 * std::numbers::pi));
    float depth = uniform(rng_, 0.2, 3);
    if (!approach(b, p, walk.normal(), 5)) return;
    b.move_to(p - walk.normal() * mm(depth), mm(uniform(rng_, 0.2, 2)));
    const float step = slide_step();
    const float length = mm(uniform(rng_, lo_mm, hi_mm));
    for (float walked = 0; walked < length && !b.full(); walked += step) {
      if (!walk.advance(step)) break;
      if (uniform(rng_, 0, 1) < 0.01f) walk.turn(uniform(rng_, -0.8, 0.8));
      depth = std::clamp(depth + uniform(rng_, -0.02, 0.02), 0.2f, 3.0f);
      b.push(walk.point() - walk.normal() * mm(depth));
    }
    b.move_to(walk.point() + walk.normal() * mm(5), mm(2));
  }

  // Along a chain of boundary edges, under the face, swaying over the rim and back.
  void along_boundary(PathBuilder& b) {
    EdgeId e = boundary_[std::uniform_int_distribution<std::size_t>(0, boundary_.size() - 1)(rng_)];
    VertexId v = m_.edge_vertex(e, 0);
    const float depth = mm(uniform(rng_, 0.2, 3)), sway = mm(uniform(rng_, 0.3, 3)),
                wavelength = mm(uniform(rng_, 3, 15)), step = slide_step(), length = mm(uniform(rng_, 10, 80));
    float s = 0, walked = 0;
    bool first = true;
    for (int edges = 0; edges < 100000 && walked < length && !b.full(); ++edges) {
      const VertexId w = m_.edge_vertex(e, 0) == v ? m_.edge_vertex(e, 1) : m_.edge_vertex(e, 0);
      const FaceId f = m_.faces_of_edge(e)[0];
      const Vec3f n = m_.face_normal(f), in = inward(f, e);
      const Vec3f a = m_.position(v), c = m_.position(w);
      const float len = (c - a).norm();
      auto hip = [&](float t) {
        const float lateral = sway * std::sin(2 * std::numbers::pi_v<float> * (walked + t) / wavelength);
        return Vec3f(a + (c - a) * (t / std::max(len, 1e-20f)) - n * depth + in * lateral);
      };
      if (first) {
        if (!approach(b, hip(0) + n * depth, n, 5)) return;
        b.move_to(hip(0), mm(1));
        first = false;
      }
      for (; s < len && !b.full(); s += step) b.push(hip(s));
      walked += len;
      s -= len;
      // The next boundary edge at w (the first that is not this one), or back along this one.
      EdgeId next = e;
      for (EdgeId x : boundary_of_vertex_[w])
        if (x != e) {
          next = x;
          break;
        }
      e = next;
      v = w;
    }
    b.move_to(b.at() + mm(6) * m_.face_normal(m_.faces_of_edge(e)[0]), mm(2));
  }

  // Across a boundary edge: from over its face to over the hole (or past the border), a few times.
  void over_rim(PathBuilder& b) {
    const EdgeId e = boundary_[std::uniform_int_distribution<std::size_t>(0, boundary_.size() - 1)(rng_)];
    const FaceId f = m_.faces_of_edge(e)[0];
    const Vec3f n = m_.face_normal(f), in = inward(f, e);
    const Vec3f c = 0.5f * (m_.position(m_.edge_vertex(e, 0)) + m_.position(m_.edge_vertex(e, 1)));
    const float depth = mm(uniform(rng_, 0.2, 3));
    const Vec3f inside = c + in * mm(uniform(rng_, 1, 8)) - n * depth,
                outside = c - in * mm(uniform(rng_, 1, 10)) - n * depth;
    if (!approach(b, inside + n * depth, n, 5)) return;
    b.move_to(inside, mm(uniform(rng_, 0.2, 2)));
    for (int k = static_cast<int>(uniform(rng_, 2, 5)); k > 0 && !b.full(); --k) {
      b.move_to(outside, slide_step());
      b.move_to(inside, slide_step());
    }
    b.move_to(inside + n * (depth + mm(5)), mm(2));
  }

  // Across, along or into one of the sharpest convex edges.
  void ridge(PathBuilder& b) {
    const EdgeId e = ridges_[std::uniform_int_distribution<std::size_t>(0, ridges_.size() - 1)(rng_)];
    const std::span<const FaceId> f = m_.faces_of_edge(e);
    const Vec3f n1 = m_.face_normal(f[0]), n2 = m_.face_normal(f[1]);
    const Vec3f ne = (n1 + n2).norm() > 1e-6f ? Vec3f((n1 + n2).normalized()) : n1;
    const Vec3f a = m_.position(m_.edge_vertex(e, 0)), c = m_.position(m_.edge_vertex(e, 1));
    const Vec3f mid = 0.5f * (a + c), along = (c - a).normalized();
    const float depth = mm(uniform(rng_, 0.2, 3));
    const int kind = static_cast<int>(rng_() % 3);
    if (kind == 2) {  // strike onto the ridge, up to 5 mm deep: through a thin part if it is one
      const Vec3f above = mid + ne * mm(uniform(rng_, 5, 20));
      if (!approach(b, mid, ne, (above - mid).norm() / mm(1))) return;
      b.move_to(mid - ne * mm(uniform(rng_, 0.5, 5)), mm(uniform(rng_, 2, o_.max_mm_per_tick)));
      b.hold(static_cast<int>(uniform(rng_, 5, 30)), mm(0.05), rng_);
      b.move_to(above, mm(uniform(rng_, 1, o_.max_mm_per_tick)));
      return;
    }
    std::vector<Vec3f> path;
    if (kind == 0) {  // across: over face 1, the ridge, over face 2
      const float reach = mm(uniform(rng_, 1, 10));
      path = {mid + inward(f[0], e) * reach - n1 * depth, mid - n1 * depth, mid - ne * depth, mid - n2 * depth,
              mid + inward(f[1], e) * reach - n2 * depth};
    } else {  // along, under the ridge line
      const float reach = mm(uniform(rng_, 1, 5));
      path = {mid - along * reach - ne * depth, mid + along * reach - ne * depth};
    }
    if (!approach(b, path.front() + ne * depth, ne, 5)) return;
    b.move_to(path.front(), mm(uniform(rng_, 0.2, 2)));
    for (int k = static_cast<int>(uniform(rng_, 1, 4)); k > 0 && !b.full(); --k) {
      const float step = slide_step();
      for (std::size_t i = 1; i < path.size(); ++i) b.move_to(path[i], step);
      for (std::size_t i = path.size() - 1; i-- > 0;) b.move_to(path[i], step);
    }
    b.move_to(path.front() + ne * (depth + mm(5)), mm(2));
  }

  const HapticMesh& m_;
  StressTrajectoryOptions o_;
  float unit_;  // world units per device mm
  Rng rng_;
  std::vector<double> cumulative_area_;
  std::vector<FaceId> dense_;
  std::vector<EdgeId> boundary_;
  std::vector<std::vector<EdgeId>> boundary_of_vertex_;
  std::vector<EdgeId> ridges_;
  int failed_ = 0;  // segments in a row that found no clear approach
};

}  // namespace

std::vector<Trajectory> make_stress_trajectories(const HapticMesh& mesh, const StressTrajectoryOptions& options) {
  if (mesh.face_count() == 0) return {};
  return StressMaker(mesh, options).make();
}

}  // namespace tangible::bench
