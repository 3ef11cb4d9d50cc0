#include "trajectories.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace tangible::bench {

namespace {

struct Frame {
  Vec3f down;       // rays travel along it, into the front of the surface
  Vec3f u, w;       // the plane the rays start from
  Vec3f center;
  float reach;      // bounding-box diagonal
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

std::vector<Vec3f> strikes(const EmbreeRayCaster& caster, const Frame& fr, const TrajectoryOptions& o, std::mt19937_64& rng) {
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
  out.push_back({"slide-slow", options.slow_mm_per_tick, sliding(model, caster, fr, options, options.slow_mm_per_tick, rng)});
  out.push_back({"slide-fast", options.fast_mm_per_tick, sliding(model, caster, fr, options, options.fast_mm_per_tick, rng)});
  out.push_back({"strikes", options.fast_mm_per_tick, strikes(caster, fr, options, rng)});
  return out;
}

}  // namespace tangible::bench
