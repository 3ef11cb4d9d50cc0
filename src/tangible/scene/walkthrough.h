// The walkthrough of the photos (paper Sec. 3 and Fig. 2: "rotation of the scene simulated by a
// series of images"): views as captured, grouped into rows by camera elevation, and moves.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "tangible/core/expected.h"
#include "tangible/core/types.h"
#include "tangible/io/scene_data.h"

namespace tangible {

struct WalkthroughOptions {
  // 0: rows from the gaps between sorted elevations: a gap wider than kRowGapFactor times the
  // median gap and than kRowGapSpan times the elevation span starts a new row (so an even
  // spread of heights is one row). Otherwise this many rows, by 1D k-means.
  std::uint32_t rows = 0;
  // Explicit rows (view ids, top row first); when not empty it overrides `rows`. Registered
  // views it leaves out form a last row of their own.
  std::vector<std::vector<std::uint32_t>> explicit_rows;
  bool wrap = true;  // next of the last view is the first; the row above the top is the bottom
};
inline constexpr double kRowGapFactor = 4.0;
inline constexpr double kRowGapSpan = 0.2;

// "--rows": "3" (a count) or "0,1,2;3,4,5" (view ids per row, top first).
Expected<WalkthroughOptions> parse_rows_option(const std::string& text);

// The world "up" of the scene, which SfM frames do not have. Photos are taken upright or turned
// by 90 degrees (and MVE ignores EXIF orientation), so up is one of each camera's image axes
// +-x, +-y: the axis direction that the most cameras share (sum over cameras of the largest
// |cos| to one of their x, y axes) is refined by averaging the matching axes, and its sign is
// taken from the cameras whose y axis matched (image y points down). Without such cameras the
// sign is that of the mean -y.
Vec3d estimate_up(const Scene& scene);

class Walkthrough {
 public:
  // Registered views only, ordered by (id, name). Elevation = camera centre . up; rows as
  // WalkthroughOptions says, top row first.
  static Walkthrough build(const Scene& scene, const WalkthroughOptions& options = {});

  // Rows of view indices (into Scene::views), top (highest elevation) first, each by (id, name).
  const std::vector<std::vector<std::uint32_t>>& rows() const { return rows_; }
  std::uint32_t row_count() const { return static_cast<std::uint32_t>(rows_.size()); }
  // The row of a view index, or kInvalidId for an unregistered or unknown view.
  std::uint32_t row_of(std::uint32_t view) const;
  // The order as captured: all registered views by (id, name).
  const std::vector<std::uint32_t>& order() const { return order_; }
  const std::vector<double>& elevation() const { return elevation_; }  // per view index
  const Vec3d& up() const { return up_; }

  // Moves; without wrap-around a move past the end returns the view itself.
  std::uint32_t next(std::uint32_t view) const;
  std::uint32_t previous(std::uint32_t view) const;
  // The view of the row above / below whose camera centre is nearest (ties: the earlier one).
  std::uint32_t row_above(std::uint32_t view) const;
  std::uint32_t row_below(std::uint32_t view) const;

 private:
  std::uint32_t step_in_row(std::uint32_t view, int step) const;
  std::uint32_t step_row(std::uint32_t view, int step) const;
  std::vector<std::vector<std::uint32_t>> rows_;
  std::vector<std::uint32_t> order_;
  std::vector<std::uint32_t> row_of_;  // per view index
  std::vector<double> elevation_;
  std::vector<Vec3d> centers_;
  Vec3d up_ = Vec3d::UnitZ();
  bool wrap_ = true;
};

// 1D k-means of `values` into at most k clusters (Lloyd's iterations from evenly spaced
// quantiles; deterministic): labels 0.. in increasing order of cluster mean, no empty label.
std::vector<std::uint32_t> kmeans_1d(const std::vector<double>& values, std::uint32_t k);
// Labels from the gap rule of WalkthroughOptions::rows == 0, increasing with the value.
std::vector<std::uint32_t> rows_from_gaps(const std::vector<double>& values);

}  // namespace tangible
