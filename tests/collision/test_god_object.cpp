// The god-object proxy: where it stops, how it slides, friction and shading, and every tick
// judged by the oracle's path rule (its own BVH, exact predicates).
#include "tangible/collision/god_object.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "collision_fixtures.h"
#include "tangible/mesh/generate.h"

namespace tangible {
namespace {

struct Scene {
  explicit Scene(const TriangleMesh& raw) : model(test::make_model(raw)), oracle(model.mesh) {}
  HapticModel model;
  PopThroughOracle oracle;
};

struct Judged {
  std::uint32_t ticks = 0, contact = 0, passes = 0;
  double max_proxy_step = 0;
  std::string first_failure;
};

// Every tick judged by the path rule; the first HIP resets.
Judged run(const Scene& s, GodObject& g, const std::vector<Vec3f>& hips) {
  Judged out;
  g.reset(hips.front());
  Vec3f last = g.proxy();
  for (std::size_t k = 1; k < hips.size(); ++k) {
    const ContactReport r = g.detect(hips[k]);
    ++out.ticks;
    if (r.contact) ++out.contact;
    const PopThroughCheck c = s.oracle.check_path(last, hips[k], r.contact, r.proxy);
    if (c.verdict != PopThrough::kNone && out.passes++ == 0)
      out.first_failure = "tick " + std::to_string(k) + " face " + std::to_string(c.face);
    out.max_proxy_step = std::max(out.max_proxy_step, static_cast<double>((r.proxy - last).norm()));
    last = r.proxy;
  }
  return out;
}

std::vector<Vec3f> line(const Vec3f& from, const Vec3f& to, int steps) {
  std::vector<Vec3f> out;
  for (int i = 0; i <= steps; ++i)
    out.push_back(from + (to - from) * (static_cast<float>(i) / static_cast<float>(steps)));
  return out;
}

TEST(GodObject, APressStopsInFrontOfTheSheetAndPushesOut) {
  Scene s(test::make_sheet(8, -1, -1, 2, 0));
  GodObject g(s.model.mesh, s.model.grid);
  g.reset({0.1f, 0.2f, 0.5f});
  ContactReport r = g.detect({0.1f, 0.2f, 0.1f});
  EXPECT_FALSE(r.contact);
  EXPECT_EQ(r.proxy, Vec3f(0.1f, 0.2f, 0.1f));
  for (const float z : {-0.05f, -0.2f, -0.3f}) {
    r = g.detect({0.1f, 0.2f, z});
    ASSERT_TRUE(r.contact) << z;
    EXPECT_TRUE(r.proxy_resolved);
    EXPECT_GT(r.proxy.z(), 0.0f);  // in front, by the offset
    EXPECT_NEAR(r.proxy.z(), g.offset(), 1e-6);
    EXPECT_NEAR(r.proxy.x(), 0.1f, 1e-6);
    EXPECT_NEAR(r.proxy.y(), 0.2f, 1e-6);
    EXPECT_NEAR(r.depth, -z + g.offset(), 1e-6);
    EXPECT_NEAR(r.normal.z(), 1.0f, 1e-6);
    EXPECT_EQ(r.primitive.kind, PrimitiveKind::kFace);
  }
  r = g.detect({0.1f, 0.2f, 0.05f});  // the path back out is free: contact ends
  EXPECT_FALSE(r.contact);
  EXPECT_EQ(r.path, DetectPath::kReleased);
  EXPECT_EQ(r.proxy, Vec3f(0.1f, 0.2f, 0.05f));
}

TEST(GodObject, ASlideUnderTheSheetCarriesTheProxyAlongIt) {
  Scene s(test::make_sheet(16, -1, -1, 2, 0));
  GodObject g(s.model.mesh, s.model.grid);
  std::vector<Vec3f> hips{{-0.8f, 0, 0.2f}};
  for (int k = 0; k <= 400; ++k) hips.push_back({-0.8f + 0.004f * static_cast<float>(k), 0.1f, -0.15f});
  const Judged j = run(s, g, hips);
  EXPECT_EQ(j.passes, 0u) << j.first_failure;
  EXPECT_EQ(j.contact, j.ticks);
  EXPECT_NEAR(g.proxy().x(), 0.8f, 1e-5);
  EXPECT_NEAR(g.proxy().z(), g.offset(), 1e-6);
  EXPECT_LT(j.max_proxy_step, 0.25);  // the first tick moves from z 0.2 onto the sheet
}

TEST(GodObject, AStrikeThroughAThinSlabInOneTickStopsOnItsFront) {
  Scene s(test::make_slab(8, 1, 0.002f));
  GodObject g(s.model.mesh, s.model.grid);
  g.reset({0.5f, 0.5f, 1});
  const ContactReport r = g.detect({0.5f, 0.5f, -1});
  ASSERT_TRUE(r.contact);
  EXPECT_GT(r.proxy.z(), 0.001f);
  EXPECT_NEAR(r.normal.z(), 1.0f, 1e-5);
  EXPECT_EQ(s.oracle.check_path({0.5f, 0.5f, 1}, {0.5f, 0.5f, -1}, true, r.proxy).verdict, PopThrough::kNone);
  // Held deep behind it, then slid: still on the front.
  std::vector<Vec3f> hips{{0.5f, 0.5f, 1}};
  for (int k = 0; k <= 200; ++k) hips.push_back({0.1f + 0.004f * static_cast<float>(k), 0.5f, -0.3f});
  const Judged j = run(s, g, hips);
  EXPECT_EQ(j.passes, 0u) << j.first_failure;
  EXPECT_GT(g.proxy().z(), 0.001f);
}

TEST(GodObject, CrossingAnOpenSheetFromItsBackIsNoContact) {
  Scene s(test::make_sheet(8, -1, -1, 2, 0));
  GodObject g(s.model.mesh, s.model.grid);
  g.reset({0, 0, -0.5f});
  const ContactReport r = g.detect({0, 0, 0.5f});
  EXPECT_FALSE(r.contact);
  EXPECT_EQ(r.proxy, Vec3f(0, 0, 0.5f));
}

TEST(GodObject, InAnInsideCornerTheProxyStaysInFrontOfAllThreeWalls) {
  Scene s(test::make_inside_corner());
  GodObject g(s.model.mesh, s.model.grid);
  g.reset({0.5f, 0.5f, 0.5f});
  ContactReport r{};
  for (const Vec3f& hip : line({0.5f, 0.5f, 0.5f}, {-0.3f, -0.2f, -0.4f}, 20)) r = g.detect(hip);
  ASSERT_TRUE(r.contact);
  EXPECT_GT(r.proxy.x(), 0.0f);
  EXPECT_GT(r.proxy.y(), 0.0f);
  EXPECT_GT(r.proxy.z(), 0.0f);
  EXPECT_LT(r.proxy.norm(), 0.01f);  // three constraints: the corner itself
}

TEST(GodObject, RidgesAndCreasesAreCrossedWithoutPassingThrough) {
  for (const float turn : {60.0f, 30.0f, -30.0f, -60.0f}) {
    Scene s(test::make_hinge(12, 6, 1, 0.6f, turn));
    for (const float depth : {0.01f, 0.05f}) {
      GodObject g(s.model.mesh, s.model.grid);
      // Across the hinge line y = 0 from the flat strip, pressed in, at 0.005 a tick.
      std::vector<Vec3f> hips{{0.5f, -0.4f, 0.2f}};
      for (int k = 0; k <= 160; ++k) hips.push_back({0.5f, -0.4f + 0.005f * static_cast<float>(k), -depth});
      const Judged j = run(s, g, hips);
      EXPECT_EQ(j.passes, 0u) << "turn " << turn << " depth " << depth << ": " << j.first_failure;
      EXPECT_GT(j.contact, j.ticks / 2) << turn;
      // Over a ridge the proxy follows the HIP (y 0.4) down the far side; in a crease it climbs
      // the wall to the HIP's projection onto it.
      const float up = -turn * 3.14159265f / 180.0f;
      const float expected_y = turn > 0 ? 0.3f : (0.4f * std::cos(up) - depth * std::sin(up)) * std::cos(up);
      if (turn > 0)
        EXPECT_GT(g.proxy().y(), expected_y) << "turn " << turn << " depth " << depth;
      else
        EXPECT_NEAR(g.proxy().y(), expected_y, 0.005f) << "turn " << turn << " depth " << depth;
    }
  }
}

// Deep under a convex ridge, the god-object's target jumps down the far side once the proxy
// passes the ridge line: the HIP projected onto the far face's plane. The proxy does not: each
// tick in contact it moves at most 1.5 x the HIP's step + 0.05 median edge, and it reaches the
// far side over the next ticks.
TEST(GodObject, DeepUnderARidgeTheProxySlidesOverItAndDoesNotJump) {
  Scene s(test::make_hinge(12, 6, 1, 0.6f, 60.0f));
  const double edge = static_cast<double>(s.model.mesh.median_edge_length());
  GodObject g(s.model.mesh, s.model.grid);
  const float depth = 0.3f;  // the slide ends at y 0.1, still behind the far side
  std::vector<Vec3f> hips{{0.5f, -0.4f, 0.2f}};
  for (int k = 0; k <= 100; ++k) hips.push_back({0.5f, -0.4f + 0.005f * static_cast<float>(k), -depth});
  const Vec3f held = hips.back();
  for (int k = 0; k < 400; ++k) hips.push_back(held);
  g.reset(hips.front());
  Vec3f last_proxy = g.proxy(), last_hip = hips.front();
  bool last_contact = false;
  double largest_share = 0;  // the largest proxy step as a share of its bound
  std::uint32_t passes = 0;
  for (std::size_t k = 1; k < hips.size(); ++k) {
    const ContactReport r = g.detect(hips[k]);
    if (s.oracle.check_path(last_proxy, hips[k], r.contact, r.proxy).verdict != PopThrough::kNone) ++passes;
    if (r.contact && last_contact) {
      const double bound = 1.5 * static_cast<double>((hips[k] - last_hip).norm()) + 0.05 * edge;
      const double step = static_cast<double>((r.proxy - last_proxy).norm());
      EXPECT_LE(step, bound + 1e-6) << "tick " << k;
      largest_share = std::max(largest_share, step / bound);
    }
    last_proxy = r.proxy;
    last_hip = hips[k];
    last_contact = r.contact;
  }
  EXPECT_EQ(passes, 0u);
  EXPECT_GT(largest_share, 0.9);  // the ridge made the proxy move as far as it may
  // Held still, it has come to the HIP's projection onto the far side's plane (normal
  // (0, sin 60, cos 60) through the ridge line), in front of it by the offset.
  const Vec3f n(0, std::sin(60.0f * 3.14159265f / 180.0f), std::cos(60.0f * 3.14159265f / 180.0f));
  const Vec3f foot = held - held.dot(n) * n;
  EXPECT_TRUE(last_contact);
  EXPECT_NEAR((g.proxy() - foot).norm(), g.offset(), 2e-6);
}

// A 2 x 2-square hole (an 8-edge loop) in a sheet: closed in preprocessing, the proxy slides
// over it; left open, it falls in, as a point would.
TEST(GodObject, ASlideOverAClosedHoleStaysOnTheSurface) {
  const TriangleMesh raw = test::make_sheet(16, -1, -1, 2, 0, 7, 9);  // the hole: x, y in [-0.125, 0.125]
  PrepOptions closing;
  closing.grid.max_faces_per_cell = 8;
  const HapticModel closed = preprocess(raw, closing);
  ASSERT_EQ(closed.report.clean.holes_filled, 1u);
  const HapticModel open = test::make_model(raw);
  std::vector<Vec3f> hips{{-0.8f, 0.01f, 0.2f}};
  for (int k = 0; k <= 320; ++k) hips.push_back({-0.8f + 0.005f * static_cast<float>(k), 0.01f, -0.05f});
  for (const HapticModel* m : {&closed, &open}) {
    GodObject g(m->mesh, m->grid);
    g.reset(hips.front());
    float lowest = 1;
    std::uint32_t contact = 0;
    for (std::size_t k = 1; k < hips.size(); ++k) {
      const ContactReport r = g.detect(hips[k]);
      lowest = std::min(lowest, r.proxy.z());
      contact += r.contact ? 1 : 0;
    }
    if (m == &closed) {
      EXPECT_GT(lowest, 0.0f);
      EXPECT_EQ(contact, hips.size() - 1);  // every tick
    } else {
      EXPECT_LT(lowest, -0.04f);  // through the hole to the HIP
    }
  }
}

TEST(GodObject, StaticFrictionHoldsTheProxyAndDynamicFrictionTrailsIt) {
  Scene s(test::make_sheet(8, -1, -1, 2, 0));
  GodObjectOptions o;
  o.static_friction = 0.5f;
  o.dynamic_friction = 0.3f;
  GodObject g(s.model.mesh, s.model.grid, o);
  g.reset({0, 0, 0.1f});
  ContactReport r = g.detect({0, 0, -0.1f});
  ASSERT_TRUE(r.contact);
  const Vec3f held = r.proxy;
  r = g.detect({0.04f, 0, -0.1f});  // within the cone (0.04 < 0.5 x 0.1)
  EXPECT_TRUE(r.contact);
  EXPECT_NEAR((r.proxy - held).norm(), 0.0f, 1e-6);
  for (int k = 1; k <= 50; ++k) r = g.detect({0.04f + 0.01f * static_cast<float>(k), 0, -0.1f});
  // Sliding: the proxy trails the HIP by mu_d x depth.
  EXPECT_NEAR(r.hip.x() - r.proxy.x(), 0.3f * (0.1f + g.offset()), 2e-4);
  EXPECT_GT(r.proxy.z(), 0.0f);
}

TEST(GodObject, ForceShadingTurnsTheSpringWithTheVertexNormals) {
  Scene s(test::make_hinge(8, 4, 1, 0.5f, 40));
  GodObjectOptions shaded;
  shaded.force_shading = true;
  GodObject flat(s.model.mesh, s.model.grid), smooth(s.model.mesh, s.model.grid, shaded);
  // Just before the ridge on the flat strip, the vertex normals there lean toward the turn.
  const Vec3f above{0.5f, -0.01f, 0.1f}, in{0.5f, -0.01f, -0.02f};
  flat.reset(above);
  smooth.reset(above);
  const ContactReport a = flat.detect(in), b = smooth.detect(in);
  ASSERT_TRUE(a.contact && b.contact);
  EXPECT_NEAR(a.normal.y(), 0.0f, 1e-4);
  EXPECT_GT(b.normal.y(), 0.05f);
  EXPECT_GT(b.proxy.z(), 0.0f);
}

TEST(GodObject, FastMotionIntoAndAlongANoisySphereNeverPassesThrough) {
  Scene s(make_noisy_sphere(4, 0.05f, 21));
  const float edge = s.model.mesh.median_edge_length();
  std::mt19937 rng(7);
  std::normal_distribution<float> gauss(0, 1);
  std::uint32_t ticks = 0, contact = 0;
  for (const bool smooth : {false, true}) {
    GodObjectOptions o;
    o.force_shading = smooth;
    o.static_friction = smooth ? 0.3f : 0.0f;
    o.dynamic_friction = smooth ? 0.2f : 0.0f;
    GodObject g(s.model.mesh, s.model.grid, o);
    for (const float edges_per_tick : {0.05f, 1.0f, 10.0f}) {
      const float step = edges_per_tick * edge;
      for (int trial = 0; trial < 8; ++trial) {
        Vec3f dir(gauss(rng), gauss(rng), gauss(rng));
        dir.normalize();
        const Vec3f side = dir.cross(Vec3f(gauss(rng), gauss(rng), gauss(rng))).normalized();
        Judged j = run(s, g, line(1.6f * dir, -1.6f * dir, std::max(2, static_cast<int>(3.2f / step))));
        EXPECT_EQ(j.passes, 0u) << edges_per_tick << " edges/tick, straight in: " << j.first_failure;
        ticks += j.ticks;
        contact += j.contact;
        for (const float depth : {0.03f, 0.12f}) {
          std::vector<Vec3f> along{1.3f * dir};
          const float dphi = step / (1 - depth);
          for (int k = 0; k < 300; ++k) {
            const float phi = dphi * static_cast<float>(k);
            along.push_back((1 - depth) * (std::cos(phi) * dir + std::sin(phi) * side));
          }
          j = run(s, g, along);
          EXPECT_EQ(j.passes, 0u) << edges_per_tick << " edges/tick, depth " << depth << ": " << j.first_failure;
          ticks += j.ticks;
          contact += j.contact;
        }
      }
    }
  }
  std::printf("[ god-object ] noisy sphere: %u ticks, %u in contact\n", ticks, contact);
  EXPECT_GT(contact, ticks / 3);
}

TEST(GodObject, WarmingLeavesEveryTickAsItWas) {
  Scene s(make_noisy_sphere(3, 0.03f, 5));
  GodObject a(s.model.mesh, s.model.grid), b(s.model.mesh, s.model.grid);
  std::vector<Vec3f> hips{{1.4f, 0, 0}};
  for (int k = 0; k < 300; ++k) {
    const float phi = 0.01f * static_cast<float>(k);
    hips.push_back(0.9f * Vec3f(std::cos(phi), std::sin(phi), 0.1f));
  }
  a.reset(hips[0]);
  b.reset(hips[0]);
  for (std::size_t k = 1; k < hips.size(); ++k) {
    b.warm(hips[k] + Vec3f(0.01f, -0.02f, 0));
    const ContactReport ra = a.detect(hips[k]), rb = b.detect(hips[k]);
    ASSERT_EQ(ra.proxy, rb.proxy) << k;
    ASSERT_EQ(ra.contact, rb.contact) << k;
  }
}

}  // namespace
}  // namespace tangible
