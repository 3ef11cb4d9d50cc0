// The detectors on the real MVE reconstruction (monstree, 412k faces): the paper's shallow
// penetrations against brute force over all faces; the default response's fast strikes and
// slides judged by the oracle, and its timing.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <random>

#include <gtest/gtest.h>

#include "../support/test_support.h"
#include "collision_fixtures.h"
#include "tangible/collision/hybrid_detector.h"
#include "tangible/io/mesh_file.h"

namespace tangible {
namespace {

constexpr const char* kMesh = "monstree/surface-L3-clean.ply";

struct RealScene {
  HapticModel model;
  std::unique_ptr<PopThroughOracle> oracle;
};

const RealScene& real_scene() {
  static const RealScene scene = [] {
    RealScene s;
    Expected<TriangleMesh> raw = read_ply((test::shared_data() / kMesh).string());
    if (!raw) return s;
    s.model = preprocess(*raw, {});
    s.oracle = std::make_unique<PopThroughOracle>(s.model.mesh);
    return s;
  }();
  return scene;
}

Vec3d point_on(const HapticMesh& m, FaceId f, double b0, double b1) {
  return b0 * m.position(m.face_vertex(f, 0)).cast<double>() + b1 * m.position(m.face_vertex(f, 1)).cast<double>() +
         (1 - b0 - b1) * m.position(m.face_vertex(f, 2)).cast<double>();
}

// A user sliding along the surface: each HIP is the last proxy pushed `depth` in along the
// primitive's normal (smoothed over ticks) and moved `step` along a direction kept tangent;
// in free space it moves on and sinks by `step`. Counts pop-throughs by the oracle.
struct SlideStats {
  std::uint32_t ticks = 0, contact = 0, pop_throughs = 0;
  std::string first_failure;
  std::vector<double> ns;
};
SlideStats closed_loop_slide(ContactDetector& d, const PopThroughOracle* oracle, const Vec3f& start, Vec3f dir,
                             const Vec3f& first_normal, float depth, float step, int ticks) {
  SlideStats s;
  Vec3f hip = start + first_normal * (2 * step), last_proxy = hip, n = first_normal;
  d.reset(hip);
  bool contact = false;
  for (int k = 0; k < ticks; ++k) {
    dir = (dir - dir.dot(n) * n).normalized();
    hip = contact ? Vec3f(last_proxy - n * depth + dir * step) : Vec3f(hip + dir * step - n * step);
    const auto t0 = std::chrono::steady_clock::now();
    const ContactReport r = d.detect(hip);
    const auto t1 = std::chrono::steady_clock::now();
    s.ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count());
    ++s.ticks;
    s.contact += r.contact ? 1 : 0;
    if (oracle != nullptr) {
      const PopThroughCheck c = oracle->check(last_proxy, hip, r.contact, r.proxy);
      if (c.verdict != PopThrough::kNone && s.pop_throughs++ == 0)
        s.first_failure = "tick " + std::to_string(k) + ": " + to_string(c.verdict) + ", path " + to_string(r.path);
    }
    contact = r.contact;
    if (contact && r.primitive_normal.dot(n) > 0) n = (n + r.primitive_normal.normalized()).normalized();
    last_proxy = r.proxy;
  }
  return s;
}

// The device workspace (160 mm, a Geomagic Touch) spans the mesh's largest extent.
float mm_per_world_unit(const HapticMesh& m) { return 160.0f / (m.bbox_max() - m.bbox_min()).maxCoeff(); }

TEST(RealMesh, ShallowPenetrationsMatchBruteForce) {
  TANGIBLE_REQUIRE_SHARED(kMesh);
  const RealScene& s = real_scene();
  ASSERT_GT(s.model.mesh.face_count(), 400000u);
  const HapticMesh& m = s.model.mesh;
  HybridDetector detector(m, s.model.grid);
  const double edge = m.median_edge_length();
  std::mt19937 rng(17);
  std::uniform_int_distribution<FaceId> pick(0, m.face_count() - 1);
  std::uniform_real_distribution<double> u(0, 1);
  int same = 0, compared = 0;
  for (int k = 0; k < 40; ++k) {
    const FaceId f = pick(rng);
    double b0 = u(rng), b1 = u(rng);
    if (b0 + b1 > 1) {
      b0 = 1 - b0;
      b1 = 1 - b1;
    }
    b0 = 0.15 + 0.55 * b0;
    b1 = 0.15 + 0.55 * b1;
    const Vec3d n = m.face_normal(f).cast<double>();
    const Vec3d sp = point_on(m, f, b0, b1);
    // Enter along the normal from 0.5 edge lengths out to 0.02 in, as a device would.
    detector.reset((sp + 0.5 * edge * n).cast<float>());
    const Vec3f hip = (sp - 0.02 * edge * n).cast<float>();
    const ContactReport r = detector.detect(hip);
    const test::ReferenceFeature ref = test::brute_force_closest(m, hip.cast<double>());
    if (ref.second_distance < 1.5 * ref.distance) continue;  // another sheet as close: no single answer
    ++compared;
    ASSERT_TRUE(r.contact) << "sample " << k;
    if (r.primitive == ref.primitive && (r.proxy.cast<double>() - ref.point).norm() < 1e-4 * edge)
      ++same;
    else
      ADD_FAILURE() << "sample " << k << ": detector " << to_string(r.primitive.kind) << " " << r.primitive.id
                    << ", brute force " << to_string(ref.primitive.kind) << " " << ref.primitive.id;
  }
  std::printf("[ real     ] %d of %d shallow penetrations equal to brute force (%d skipped: two sheets)\n", same,
              compared, 40 - compared);
  EXPECT_GT(compared, 30);
}

// Strikes along the inward normal through the whole object and slides in the tangent plane,
// at 2.5 and 10 mm per tick with the workspace mapping above.
TEST(RealMesh, FastStrikesAndSlidesNeverPopThrough) {
  TANGIBLE_REQUIRE_SHARED(kMesh);
  const RealScene& s = real_scene();
  const HapticMesh& m = s.model.mesh;
  ContactDetector detector(m, s.model.grid);
  const float scale = mm_per_world_unit(m);
  const float edge = m.median_edge_length();
  std::mt19937 rng(23);
  std::uniform_int_distribution<FaceId> pick(0, m.face_count() - 1);
  std::uniform_real_distribution<double> u(0.1, 0.4);
  std::uniform_real_distribution<float> angle(0, 6.2831853f);
  test::RunStats total;
  for (const float mm_per_tick : {2.5f, 10.0f}) {
    const float step = mm_per_tick / scale;
    std::uint32_t pops = 0, ticks = 0, contact = 0, max_it = 0, max_cells = 0;
    for (int trial = 0; trial < 30; ++trial) {
      const FaceId f = pick(rng);
      const Vec3f sp = point_on(m, f, u(rng), u(rng)).cast<float>();
      const Vec3f n = m.face_normal(f);
      const Vec3f t0 = n.unitOrthogonal();
      const float a = angle(rng);
      const Vec3f t = std::cos(a) * t0 + std::sin(a) * n.cross(t0);
      std::vector<Vec3f> strike, slide;
      for (int k = 0; k < 40; ++k) strike.push_back(sp + n * (3 * step - step * static_cast<float>(k)));
      slide.push_back(sp + n * (2 * step));
      for (int k = 0; k < 60; ++k) slide.push_back(sp - n * (0.05f * edge) + t * (step * static_cast<float>(k)));
      for (const auto* hips : {&strike, &slide}) {
        const test::RunStats r = test::run_and_judge(detector, *s.oracle, *hips);
        EXPECT_EQ(r.pop_throughs, 0u) << mm_per_tick << " mm/tick, trial " << trial << ": " << r.first_failure;
        pops += r.pop_throughs;
        ticks += r.ticks;
        contact += r.contact_ticks;
        max_it = std::max(max_it, r.max_iterations);
        max_cells = std::max(max_cells, r.max_cells);
      }
    }
    std::uint32_t loop_ticks = 0, loop_contact = 0;
    for (int trial = 0; trial < 40; ++trial) {  // a user sliding 80 mm along the surface, pressing 0.5 mm in
      const FaceId f = pick(rng);
      const Vec3f n = m.face_normal(f);
      const SlideStats r =
          closed_loop_slide(detector, s.oracle.get(), point_on(m, f, u(rng), u(rng)).cast<float>(), n.unitOrthogonal(),
                            n, 0.5f / scale, step, static_cast<int>(80.0f / mm_per_tick));
      EXPECT_EQ(r.pop_throughs, 0u) << mm_per_tick << " mm/tick, sliding trial " << trial << ": " << r.first_failure;
      pops += r.pop_throughs;
      loop_ticks += r.ticks;
      loop_contact += r.contact;
    }
    std::printf(
        "[ real     ] %.1f mm/tick (%.4f units, %.1f median edges): %u ticks, %u in contact, "
        "%u pop-throughs, max %u iterations, max %u cells; sliding: %u ticks, %u in contact\n",
        mm_per_tick, step, step / edge, ticks, contact, pops, max_it, max_cells, loop_ticks, loop_contact);
    EXPECT_GT(contact, ticks / 4);
  }
}

// Per-tick cost of a user sliding along the surface at 0.25 m/s (0.25 mm per tick), pressing
// 0.5 mm in. A shared machine: printed, not asserted; the collide benchmark measures it.
TEST(RealMesh, TickCostWhileSliding) {
  TANGIBLE_REQUIRE_SHARED(kMesh);
  const RealScene& s = real_scene();
  const HapticMesh& m = s.model.mesh;
  ContactDetector detector(m, s.model.grid);
  const float scale = mm_per_world_unit(m);
  std::mt19937 rng(31);
  std::uniform_int_distribution<FaceId> pick(0, m.face_count() - 1);
  std::vector<double> ns;
  std::uint32_t contact = 0, ticks = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const FaceId f = pick(rng);
    const Vec3f n = m.face_normal(f);
    SlideStats r = closed_loop_slide(detector, nullptr, point_on(m, f, 1.0 / 3, 1.0 / 3).cast<float>(),
                                     n.unitOrthogonal(), n, 0.5f / scale, 0.25f / scale, 250);
    ns.insert(ns.end(), r.ns.begin() + 10, r.ns.end());  // the first ticks of a trial touch cold memory
    contact += r.contact;
    ticks += r.ticks;
  }
  std::sort(ns.begin(), ns.end());
  std::printf(
      "[ real     ] detect() sliding: p50 %.0f ns, p90 %.0f ns, p99 %.0f ns, max %.0f ns over %zu ticks (%u of %u in "
      "contact)\n",
      ns[ns.size() / 2], ns[ns.size() * 9 / 10], ns[ns.size() * 99 / 100], ns.back(), ns.size(), contact, ticks);
  EXPECT_GT(contact, ticks / 3);  // some slides run off the open mesh
}

}  // namespace
}  // namespace tangible
