// Inputs the fuzz targets (fuzz/) found crashing, kept as bytes so every build runs them; the
// ASan + UBSan build (scripts/test) is the one that catches a regression of the fault itself.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include <gtest/gtest.h>

#include "tangible/io/csv.h"
#include "tangible/io/mve_scene.h"

namespace tangible {
namespace {

template <std::size_t N>
std::span<const std::byte> bytes_of(const std::array<std::uint8_t, N>& a) {
  return {reinterpret_cast<const std::byte*>(a.data()), a.size()};
}

// fuzz_mve crash-b7863f3f (selector byte 2 dropped): a prebundle.sfm whose views declare no
// features. The reader called memcpy with the null data() of an empty vector (UBSan:
// "null pointer passed as argument 1", mve_scene.cpp, parse_mve_prebundle).
TEST(FuzzRegression, PrebundleWithViewsWithoutFeaturesIsRead) {
  const std::array<std::uint8_t, 57> input = {
      0x4d, 0x56, 0x45, 0x5f, 0x50, 0x52, 0x45, 0x42, 0x55, 0x4e, 0x44, 0x4c, 0x45, 0x0a,  // "MVE_PREBUNDLE\n"
      0x02, 0x00, 0x00, 0x00,                                                              // 2 views
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // view 0: 0 features, 0 colours
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // view 1: 0 features, 0 colours
      0x00, 0x00, 0x00, 0x00, 0x02, 0x00, 0x00, 0x00, 0xcd, 0xcc, 0xcc, 0x3d, 0xcd, 0xcc,  // matches (not read)
      0x4c, 0xbe, 0x9a, 0x60, 0x99, 0x00, 0x00, 0x00, 0x00};
  const Expected<MvePrebundle> pre = parse_mve_prebundle(bytes_of(input), "prebundle.sfm");
  ASSERT_TRUE(pre) << pre.error().message();
  EXPECT_EQ(pre->view_count(), 2u);
  EXPECT_EQ(pre->feature_count(0), 0u);
  EXPECT_EQ(pre->feature_count(1), 0u);
  EXPECT_TRUE(pre->positions.empty());
}

// fuzz_trajectory_csv crash-437a8c3a: a y of -5.55e74 is a finite double but no float; the
// reader's static_cast<float> (csv.cpp, parse_trajectory_csv) turned it into -inf (undefined
// behaviour), so a trajectory it accepted had an infinite position. The header promises none.
TEST(FuzzRegression, TrajectoryCoordinateBeyondFloatRangeIsAnError) {
  const std::string input =
      "t_ms,x,y,z\n0,0,-0,1.25\n2,0.1,-" + std::string(74, '5') + "0.5,1.\n4,0.2,-0.5,1.25\n6,1.3,-0.5,125\n";
  const Expected<Trajectory> t = parse_trajectory_csv(input, "trajectory.csv");
  ASSERT_FALSE(t) << "accepted, y = " << t->points[1].y();
  EXPECT_NE(t.error().message().find("line 3"), std::string::npos) << t.error().message();
}

}  // namespace
}  // namespace tangible
