// The force from a contact (Sec. 3.4): spring direction and magnitude, clamp, NaN safety,
// ramp, friction cone, and force shading that keeps the force continuous while sliding.
#include "tangible/haptics/force_model.h"

#include <cmath>

#include <gtest/gtest.h>

#include "../collision/collision_fixtures.h"
#include "tangible/mesh/generate.h"

namespace tangible {
namespace {

ContactReport face_contact(const Vec3f& hip, float depth) {
  ContactReport c;
  c.contact = true;
  c.primitive = {PrimitiveKind::kFace, 0};
  c.hip = hip;
  c.proxy = hip + Vec3f(0, 0, depth);
  c.depth = depth;
  c.normal = Vec3f::UnitZ();
  c.primitive_normal = Vec3f::UnitZ();
  return c;
}

struct Sheet {
  Sheet() : model(test::make_model(test::make_sheet(4, 0, 0, 1, 0))) {}
  HapticModel model;
};

ForceParams scaled(ForceParams p) {
  p.stiffness_N_per_mm = 0.5f;
  p.mm_per_world_unit = 100.0f;  // 1 world unit = 10 cm at the device
  return p;
}

TEST(ForceModel, PaperSpringIsStiffnessTimesDepthAlongTheFaceNormal) {
  Sheet s;
  ForceModel model(s.model.mesh, scaled(ForceParams::paper()));
  const ForceSample f = model.compute(face_contact(Vec3f(0.3f, 0.3f, -0.01f), 0.01f), 0.001f);
  EXPECT_TRUE(f.contact);
  EXPECT_NEAR(f.force_N.z(), 0.5f, 1e-5f);  // 0.5 N/mm x 1 mm
  EXPECT_NEAR(f.force_N.x(), 0.0f, 1e-7f);
  EXPECT_NEAR(f.force_N.y(), 0.0f, 1e-7f);
  EXPECT_FALSE(f.clamped);
  EXPECT_EQ(f.proxy, Vec3f(0.3f, 0.3f, 0.0f));
}

TEST(ForceModel, EdgeSpringPointsFromTheHipToTheProxy) {
  Sheet s;
  ForceModel model(s.model.mesh, scaled(ForceParams::paper()));
  ContactReport c;
  c.contact = true;
  c.primitive = {PrimitiveKind::kEdge, 0};
  c.hip = Vec3f(1.006f, 0.3f, -0.008f);
  c.proxy = Vec3f(1.0f, 0.3f, 0.0f);
  c.depth = (c.proxy - c.hip).norm();
  c.normal = (c.proxy - c.hip).normalized();
  const ForceSample f = model.compute(c, 0.001f);
  EXPECT_NEAR(f.force_N.norm(), 0.5f, 1e-4f);  // 0.01 units = 1 mm
  EXPECT_GT(f.force_N.normalized().dot(c.normal), 0.99999f);
  EXPECT_LT(f.force_N.x(), 0);  // back towards the rim, not into the hole
  EXPECT_GT(f.force_N.z(), 0);
}

TEST(ForceModel, ClampsToTheMaximumForce) {
  Sheet s;
  ForceModel model(s.model.mesh, scaled(ForceParams::paper()));
  const ForceSample f = model.compute(face_contact(Vec3f(0.3f, 0.3f, -1), 1.0f), 0.001f);
  EXPECT_TRUE(f.clamped);
  EXPECT_NEAR(f.force_N.norm(), 3.3f, 1e-5f);
  EXPECT_NEAR(f.force_N.normalized().z(), 1.0f, 1e-6f);
}

TEST(ForceModel, FreeSpaceGivesZeroForce) {
  Sheet s;
  ForceModel model(s.model.mesh, scaled(ForceParams::smooth()));
  ContactReport c;
  c.hip = Vec3f(0.2f, 0.2f, 0.3f);
  const ForceSample f = model.compute(c, 0.001f);
  EXPECT_EQ(f.force_N, Vec3f::Zero());
  EXPECT_EQ(f.proxy, c.hip);
  EXPECT_FALSE(f.contact);
}

TEST(ForceModel, NanOrInfAnywhereGivesZeroForce) {
  Sheet s;
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  const ContactReport good = face_contact(Vec3f(0.3f, 0.3f, -0.01f), 0.01f);
  std::vector<ContactReport> bad(5, good);
  bad[0].depth = nan;
  bad[1].hip.x() = inf;
  bad[2].proxy.y() = nan;
  bad[3].normal.z() = nan;
  bad[4].support_weights[0] = nan;  // only read with shading
  for (const ForceParams& preset : {ForceParams::paper(), ForceParams::smooth()}) {
    ForceModel model(s.model.mesh, scaled(preset));
    for (std::size_t i = 0; i < bad.size(); ++i) {
      bad[i].support_vertices = {0, 1, 2};
      const ForceSample f = model.compute(bad[i], 0.001f);
      EXPECT_TRUE(f.force_N.allFinite()) << i;
      if (i < 4) {
        EXPECT_EQ(f.force_N, Vec3f::Zero()) << i;
        EXPECT_TRUE(f.invalid) << i;
      }
    }
    EXPECT_EQ(model.compute(good, nan).force_N, Vec3f::Zero());
    EXPECT_GT(model.compute(good, 0.001f).force_N.z(), 0.0f);  // recovers
  }
  ForceParams broken = scaled(ForceParams::paper());
  broken.stiffness_N_per_mm = nan;
  ForceModel model(s.model.mesh, broken);
  EXPECT_EQ(model.compute(good, 0.001f).force_N, Vec3f::Zero());
}

TEST(ForceModel, RampRisesLinearlyFromEachContactStart) {
  Sheet s;
  ForceParams p = scaled(ForceParams::paper());
  p.ramp_ms = 10;
  ForceModel model(s.model.mesh, p);
  const ContactReport c = face_contact(Vec3f(0.3f, 0.3f, -0.01f), 0.01f);
  for (int k = 1; k <= 14; ++k) {
    const ForceSample f = model.compute(c, 0.001f);
    EXPECT_NEAR(f.force_N.z(), 0.5f * std::min(1.0f, static_cast<float>(k) / 10.0f), 1e-5f) << k;
  }
  ContactReport off;
  off.hip = Vec3f(0.3f, 0.3f, 0.1f);
  model.compute(off, 0.001f);
  EXPECT_NEAR(model.compute(c, 0.001f).force_N.z(), 0.05f, 1e-5f);  // starts again
}

// Press 1 mm in, then move sideways: the proxy sticks until the sideways spring reaches
// mu_s x normal force, then slides with the tangential force at mu_d x normal force.
TEST(ForceModel, FrictionSticksInsideTheConeAndSlidesOutsideIt) {
  Sheet s;
  ForceParams p = scaled(ForceParams::paper());
  p.static_friction = 0.4f;
  p.dynamic_friction = 0.25f;
  ForceModel model(s.model.mesh, p);
  const float depth = 0.01f;  // 1 mm: normal force 0.5 N
  model.compute(face_contact(Vec3f(0.3f, 0.3f, -depth), depth), 0.001f);
  for (int k = 1; k <= 3; ++k) {  // 0.1 mm steps, 0.3 mm < 0.4 mm
    const ForceSample f =
        model.compute(face_contact(Vec3f(0.3f + 0.001f * static_cast<float>(k), 0.3f, -depth), depth), 0.001f);
    EXPECT_TRUE(f.sticking) << k;
    EXPECT_NEAR(f.proxy.x(), 0.3f, 1e-6f);
    EXPECT_NEAR(f.force_N.x(), -0.05f * static_cast<float>(k), 1e-4f);
    EXPECT_NEAR(f.force_N.z(), 0.5f, 1e-5f);
  }
  const ForceSample slip = model.compute(face_contact(Vec3f(0.31f, 0.3f, -depth), depth), 0.001f);  // 1 mm
  EXPECT_FALSE(slip.sticking);
  EXPECT_NEAR(slip.tangential_N, 0.25f * 0.5f, 1e-4f);
  EXPECT_NEAR(slip.force_N.x(), -0.125f, 1e-4f);
  EXPECT_NEAR(slip.proxy.x(), 0.31f - 0.0025f, 1e-5f);  // trails the HIP by mu_d x depth
  // Paper preset: no friction at all.
  ForceModel plain(s.model.mesh, scaled(ForceParams::paper()));
  plain.compute(face_contact(Vec3f(0.3f, 0.3f, -depth), depth), 0.001f);
  EXPECT_NEAR(plain.compute(face_contact(Vec3f(0.302f, 0.3f, -depth), depth), 0.001f).force_N.x(), 0.0f, 1e-7f);
}

// Slide at constant depth along a great circle of a smooth sphere: the paper's face-normal
// force turns in steps at every edge; the smooth preset's shaded force turns continuously.
TEST(ForceModel, SmoothForceIsContinuousWhileSlidingAcrossFaceBoundaries) {
  const HapticModel sphere = test::make_model(make_noisy_sphere(3, 0.0f, 1));
  const float depth = 0.01f, step = 0.0005f;  // 0.0005 rad (20 mm/s) per tick, faces about 0.1 rad wide
  for (const bool smooth : {false, true}) {
    ForceParams p = smooth ? ForceParams::smooth() : ForceParams::paper();
    p.mm_per_world_unit = 40;
    HybridDetector d(sphere.mesh, sphere.grid);
    ForceModel f(sphere.mesh, p);
    const Vec3f a = Vec3f(1, 0.3f, 0.2f).normalized(), b = a.cross(Vec3f(0, 0, 1)).normalized();
    d.reset(1.2f * a);
    Vec3f last = Vec3f::Zero();
    float max_jump = 0, max_force = 0;
    int faces = 0;
    FaceId last_face = kInvalidId;
    for (int k = 0; k < 2000; ++k) {
      const float phi = step * static_cast<float>(k);
      const ContactReport r = d.detect((1 - depth) * (std::cos(phi) * a + std::sin(phi) * b));
      const ForceSample s = f.compute(r, 0.001f);
      ASSERT_TRUE(r.contact) << k;
      if (k > 20) max_jump = std::max(max_jump, (s.force_N - last).norm());
      max_force = std::max(max_force, s.force_N.norm());
      if (r.primitive.kind == PrimitiveKind::kFace && r.primitive.id != last_face) {
        ++faces;
        last_face = r.primitive.id;
      }
      last = s.force_N;
    }
    std::printf("[ force    ] %s: %d faces crossed, max step %.4f N of %.3f N\n", smooth ? "smooth" : "paper", faces,
                max_jump, max_force);
    EXPECT_GT(faces, 10);
    // Smooth: the slope of the flat faces under a round path, well under 1% per tick.
    // Paper: the force turns by the dihedral angle between faces in one tick.
    if (smooth)
      EXPECT_LT(max_jump, 0.01f * max_force);
    else
      EXPECT_GT(max_jump, 0.05f * max_force);
  }
}

TEST(ForceModel, ShadingIsNotUsedOnABoundaryEdge) {
  const HapticModel holed = test::make_model(test::make_sheet(8, 0, 0, 1, 0, 3, 5));
  const HapticMesh& m = holed.mesh;
  ContactReport c;
  c.contact = true;
  const EdgeId rim =
      test::edge_between(m, test::vertex_at(m, Vec3f(0.375f, 0.375f, 0)), test::vertex_at(m, Vec3f(0.375f, 0.5f, 0)));
  ASSERT_NE(rim, kInvalidId);
  c.primitive = {PrimitiveKind::kEdge, rim};
  c.hip = Vec3f(0.4f, 0.45f, -0.01f);
  c.proxy = Vec3f(0.375f, 0.45f, 0);
  c.depth = (c.proxy - c.hip).norm();
  c.normal = (c.proxy - c.hip).normalized();
  c.support_vertices = {m.edge_vertex(rim, 0), m.edge_vertex(rim, 1), kInvalidId};
  c.support_weights = {0.4f, 0.6f, 0};
  ForceParams p = ForceParams::smooth();
  p.ramp_ms = 0;
  ForceModel f(m, p);
  EXPECT_GT(f.compute(c, 0.001f).force_N.normalized().dot(c.normal), 0.9999f);
}

// The contact direction turns away from the vertex normals by 50 to 95 degrees in half-degree
// steps: the shaded force direction turns with it in small steps, with no switch at 90.
TEST(ForceModel, ShadedDirectionBlendsOutContinuouslyTowardNinetyDegrees) {
  Sheet s;
  const HapticMesh& m = s.model.mesh;
  ForceParams p = scaled(ForceParams::paper());
  p.force_shading = true;
  ForceModel model(m, p);
  ContactReport c = face_contact(Vec3f(0.3f, 0.3f, -0.01f), 0.01f);
  c.support_vertices = {m.face_vertex(0, 0), m.face_vertex(0, 1), m.face_vertex(0, 2)};
  c.support_weights = {0.2f, 0.3f, 0.5f};
  Vec3f last = Vec3f::Zero();
  float max_turn_deg = 0;
  for (int k = 0; k <= 90; ++k) {
    const float angle = (50.0f + 0.5f * static_cast<float>(k)) * 3.14159265f / 180.0f;
    c.normal = Vec3f(std::sin(angle), 0, std::cos(angle));  // the vertex normals are +z
    const Vec3f dir = model.compute(c, 0.001f).force_N.normalized();
    if (k <= 20) {
      EXPECT_GT(dir.z(), 0.9999f) << k;  // within 60 degrees: shading whole
    }
    if (k >= 80) {
      EXPECT_GT(dir.dot(c.normal), 0.9999f) << k;  // 90 degrees or more: not used
    }
    if (k > 0) max_turn_deg = std::max(max_turn_deg, std::acos(std::min(1.0f, dir.dot(last))) * 180.0f / 3.14159265f);
    last = dir;
  }
  EXPECT_LT(max_turn_deg, 3.0f);  // 90 degrees of turn spread over 60 half-degree steps
}

// A spring that turns by 90 degrees in one tick (a proxy that jumped): the force moves to the
// new spring in steps of the rate limit, then follows it exactly; before the limit it is the
// spring each tick.
TEST(ForceModel, RateLimitSpreadsAJumpOverTicks) {
  Sheet s;
  ForceParams p = scaled(ForceParams::paper());
  p.max_force_rate_N_per_ms = 0.9f;
  ForceModel model(s.model.mesh, p);
  ContactReport c = face_contact(Vec3f(0.3f, 0.3f, -0.05f), 0.05f);  // 5 mm: 2.5 N
  for (int k = 0; k < 5; ++k) model.compute(c, 0.001f);
  Vec3f last = model.compute(c, 0.001f).force_N;
  ASSERT_NEAR(last.z(), 2.5f, 1e-4f);
  c.normal = Vec3f::UnitX();  // the same depth, turned by 90 degrees: a 3.54 N step
  int limited = 0;
  for (int k = 0; k < 8; ++k) {
    const ForceSample f = model.compute(c, 0.001f);
    EXPECT_LE((f.force_N - last).norm(), 0.9f + 1e-4f) << k;
    EXPECT_NEAR((f.unlimited_force_N - Vec3f(2.5f, 0, 0)).norm(), 0.0f, 1e-4f) << k;
    limited += f.rate_limited ? 1 : 0;
    last = f.force_N;
  }
  EXPECT_EQ(limited, 3);  // 3.54 N: three steps of 0.9 N, the fourth (0.84 N) arrives
  EXPECT_NEAR((last - Vec3f(2.5f, 0, 0)).norm(), 0.0f, 1e-4f);
}

// Pressing in at 1 mm per tick (0.5 N per tick) stays under 0.9 N/ms: the limit never cuts an
// honest spring; leaving contact drops the force at once.
TEST(ForceModel, RateLimitLeavesAnHonestPressAlone) {
  Sheet s;
  ForceParams p = scaled(ForceParams::smooth());
  p.ramp_ms = 0;
  ForceModel model(s.model.mesh, p);
  ASSERT_GT(p.max_force_rate_N_per_ms, 0.0f);
  for (int k = 1; k <= 6; ++k) {
    const float depth = 0.01f * static_cast<float>(k);
    const ForceSample f = model.compute(face_contact(Vec3f(0.3f, 0.3f, -depth), depth), 0.001f);
    EXPECT_FALSE(f.rate_limited) << k;
    EXPECT_NEAR(f.force_N.norm(), std::min(p.max_force_N, 0.5f * static_cast<float>(k)), 1e-4f) << k;
  }
  ContactReport off;
  off.hip = Vec3f(0.3f, 0.3f, 0.1f);
  EXPECT_EQ(model.compute(off, 0.001f).force_N, Vec3f::Zero());
}

}  // namespace
}  // namespace tangible
