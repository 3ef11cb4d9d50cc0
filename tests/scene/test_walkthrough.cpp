// Walkthrough order: up from the cameras, rows by elevation, moves within and across rows.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "scene_fixtures.h"
#include "tangible/scene/walkthrough.h"

namespace tangible {
namespace {

// A camera at `center` looking at the origin with world +z up; `portrait` turns it by 90
// degrees about its axis (as a photo taken upright but stored landscape).
View looking_at_origin(std::uint32_t id, const Vec3d& center, bool portrait) {
  const Vec3d f = (-center).normalized();
  const Vec3d r = f.cross(Vec3d::UnitZ()).normalized();
  const Vec3d d = f.cross(r);
  View v;
  v.id = id;
  v.name = "IMG_" + std::to_string(id);
  v.registered = true;
  if (portrait) {
    v.camera_R_world.row(0) = d;
    v.camera_R_world.row(1) = -r;
  } else {
    v.camera_R_world.row(0) = r;
    v.camera_R_world.row(1) = d;
  }
  v.camera_R_world.row(2) = f;
  v.camera_t_world = -(v.camera_R_world * center);
  return v;
}

// Three rows (heights 2, 0, -2) of five cameras on an arc, ids shuffled against rows.
Scene three_row_scene(double portrait_fraction) {
  Scene s;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> noise(-0.05, 0.05);
  std::uint32_t id = 0;
  for (int row = 0; row < 3; ++row)
    for (int i = 0; i < 5; ++i) {
      const double azimuth = -0.6 + 0.3 * i;
      const Vec3d c(6 * std::cos(azimuth), 6 * std::sin(azimuth), 2.0 - 2.0 * row + noise(rng));
      s.views.push_back(looking_at_origin(id, c, (id % 10) < portrait_fraction * 10));
      ++id;
    }
  View unregistered;
  unregistered.id = 99;
  s.views.push_back(unregistered);
  return s;
}

TEST(EstimateUp, FindsUpWhenMostPhotosAreTurned) {
  for (const double portrait : {0.0, 0.7}) {
    const Vec3d up = estimate_up(three_row_scene(portrait));
    EXPECT_GT(up.z(), 0.99) << "portrait fraction " << portrait << ": " << up.transpose();
  }
}

TEST(Walkthrough, GroupsThreeClearRowsTopFirst) {
  const Scene s = three_row_scene(0.7);
  const Walkthrough w = Walkthrough::build(s);
  ASSERT_EQ(w.row_count(), 3u);
  EXPECT_EQ(w.rows()[0], (std::vector<std::uint32_t>{0, 1, 2, 3, 4}));
  EXPECT_EQ(w.rows()[2], (std::vector<std::uint32_t>{10, 11, 12, 13, 14}));
  EXPECT_EQ(w.order().size(), 15u);  // the unregistered view is left out
  EXPECT_EQ(w.row_of(15), kInvalidId);
}

TEST(Walkthrough, AnEvenSpreadOfHeightsIsOneRow) {
  Scene s;
  // An arc with heights rising evenly (a camera that only moves up and down would leave up
  // ambiguous: its x axis never changes).
  for (std::uint32_t i = 0; i < 12; ++i) {
    const double azimuth = -0.8 + 0.15 * i;
    s.views.push_back(looking_at_origin(i, Vec3d(6 * std::cos(azimuth), 6 * std::sin(azimuth), 0.3 * i), false));
  }
  EXPECT_EQ(Walkthrough::build(s).row_count(), 1u);
  WalkthroughOptions three;
  three.rows = 3;
  const Walkthrough w = Walkthrough::build(s, three);
  ASSERT_EQ(w.row_count(), 3u);
  EXPECT_EQ(w.rows()[0].back(), 11u);  // the highest camera on top
  EXPECT_EQ(w.rows()[2].front(), 0u);
  EXPECT_EQ(w.rows()[0].size() + w.rows()[1].size() + w.rows()[2].size(), 12u);
}

TEST(Walkthrough, MovesWithinARowWrapOrStop) {
  const Scene s = three_row_scene(0);
  Walkthrough w = Walkthrough::build(s);
  EXPECT_EQ(w.next(5), 6u);
  EXPECT_EQ(w.previous(5), 9u);  // wraps
  EXPECT_EQ(w.next(9), 5u);
  WalkthroughOptions no_wrap;
  no_wrap.wrap = false;
  w = Walkthrough::build(s, no_wrap);
  EXPECT_EQ(w.previous(5), 5u);
  EXPECT_EQ(w.next(9), 9u);
  EXPECT_EQ(w.row_above(2), 2u);
}

TEST(Walkthrough, RowAboveAndBelowPickTheNearestCamera) {
  const Walkthrough w = Walkthrough::build(three_row_scene(0.5));
  EXPECT_EQ(w.row_above(7), 2u);  // middle row, third on the arc -> top row, third
  EXPECT_EQ(w.row_below(7), 12u);
  EXPECT_EQ(w.row_above(1), 11u);  // wraps from the top to the bottom row
}

TEST(Walkthrough, ExplicitRowsOverrideElevation) {
  WalkthroughOptions options;
  options.explicit_rows = {{14, 0}, {3}};
  const Walkthrough w = Walkthrough::build(three_row_scene(0), options);
  ASSERT_EQ(w.row_count(), 3u);
  EXPECT_EQ(w.rows()[0], (std::vector<std::uint32_t>{0, 14}));  // by id within the row
  EXPECT_EQ(w.rows()[1], (std::vector<std::uint32_t>{3}));
  EXPECT_EQ(w.rows()[2].size(), 12u);  // the rest
}

TEST(KMeans1d, SeparatesClustersInOrderOfMean) {
  EXPECT_EQ(kmeans_1d({10, 0, 5.1, 0.1, 5}, 3), (std::vector<std::uint32_t>{2, 0, 1, 0, 1}));
  EXPECT_EQ(kmeans_1d({1, 1, 1}, 3), (std::vector<std::uint32_t>{0, 0, 0}));  // no empty labels
  EXPECT_EQ(rows_from_gaps({0, 0.1, 0.2, 3, 3.1, 3.2}), (std::vector<std::uint32_t>{0, 0, 0, 1, 1, 1}));
}

TEST(RowsOption, ParsesACountOrViewIdsPerRow) {
  Expected<WalkthroughOptions> count = parse_rows_option("3");
  ASSERT_TRUE(count);
  EXPECT_EQ(count->rows, 3u);
  Expected<WalkthroughOptions> lists = parse_rows_option("0,1,2;3,4");
  ASSERT_TRUE(lists);
  EXPECT_EQ(lists->explicit_rows, (std::vector<std::vector<std::uint32_t>>{{0, 1, 2}, {3, 4}}));
  Expected<WalkthroughOptions> bad = parse_rows_option("0,x");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().message(), "--rows: 'x' is not a view id");
  EXPECT_FALSE(parse_rows_option("0"));
}

}  // namespace
}  // namespace tangible
