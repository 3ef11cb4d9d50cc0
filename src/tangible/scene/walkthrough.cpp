#include "tangible/scene/walkthrough.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "tangible/io/text_scan.h"

namespace tangible {

Expected<WalkthroughOptions> parse_rows_option(const std::string& text) {
  WalkthroughOptions out;
  if (text.find_first_of(",;") == std::string::npos) {
    if (!io_detail::parse_number(text, out.rows) || out.rows == 0)
      return make_error("--rows " + io_detail::quoted(text) +
                        ": expected a number of rows (1 or more) or view ids "
                        "per row like '0,1,2;3,4,5'");
    return out;
  }
  std::vector<std::uint32_t> row;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= text.size(); ++i) {
    if (i < text.size() && text[i] != ',' && text[i] != ';') continue;
    const std::string token = text.substr(start, i - start);
    std::uint32_t id = 0;
    if (!io_detail::parse_number(token, id))
      return make_error("--rows: " + io_detail::quoted(token) + " is not a view id");
    row.push_back(id);
    if (i == text.size() || text[i] == ';') {
      out.explicit_rows.push_back(row);
      row.clear();
    }
    start = i + 1;
  }
  return out;
}

Vec3d estimate_up(const Scene& scene) {
  std::vector<Vec3d> xs, ys;
  for (const View& v : scene.views) {
    if (!v.registered) continue;
    xs.push_back(v.camera_R_world.row(0).transpose());
    ys.push_back(v.camera_R_world.row(1).transpose());
  }
  if (xs.empty()) return Vec3d::UnitZ();
  const auto score = [&](const Vec3d& d) {
    double s = 0;
    for (std::size_t i = 0; i < xs.size(); ++i) s += std::max(std::abs(d.dot(xs[i])), std::abs(d.dot(ys[i])));
    return s;
  };
  Vec3d best = ys[0];
  double best_score = -1;
  for (std::size_t i = 0; i < xs.size(); ++i)
    for (const Vec3d& d : {xs[i], ys[i]})
      if (const double s = score(d); s > best_score + 1e-12) {
        best_score = s;
        best = d;
      }
  // Refine: average the matching axes with their signs aligned; vote the sign with y axes.
  Vec3d up = best;
  double y_vote = 0;
  for (int iteration = 0; iteration < 3; ++iteration) {
    Vec3d sum = Vec3d::Zero();
    y_vote = 0;
    for (std::size_t i = 0; i < xs.size(); ++i) {
      const bool use_y = std::abs(up.dot(ys[i])) >= std::abs(up.dot(xs[i]));
      const Vec3d& axis = use_y ? ys[i] : xs[i];
      const double sign = up.dot(axis) >= 0 ? 1.0 : -1.0;
      sum += sign * axis;
      if (use_y) y_vote -= sign;  // image up is -y: -y agrees with up when sign < 0
    }
    up = sum.normalized();
  }
  if (y_vote == 0) {
    Vec3d mean_up = Vec3d::Zero();
    for (const Vec3d& y : ys) mean_up -= y;
    y_vote = mean_up.dot(up);
  }
  return y_vote < 0 ? Vec3d(-up) : up;
}

std::vector<std::uint32_t> kmeans_1d(const std::vector<double>& values, std::uint32_t k) {
  const std::size_t n = values.size();
  std::vector<std::uint32_t> labels(n, 0);
  if (n == 0 || k <= 1) return labels;
  std::vector<double> sorted = values;
  std::sort(sorted.begin(), sorted.end());
  std::vector<double> centers(k);
  for (std::uint32_t c = 0; c < k; ++c)
    centers[c] = sorted[std::min(n - 1, static_cast<std::size_t>((c + 0.5) * static_cast<double>(n) / k))];
  for (int iteration = 0; iteration < 100; ++iteration) {
    bool changed = false;
    for (std::size_t i = 0; i < n; ++i) {
      std::uint32_t best = 0;
      for (std::uint32_t c = 1; c < k; ++c)
        if (std::abs(values[i] - centers[c]) < std::abs(values[i] - centers[best])) best = c;
      if (iteration == 0 || labels[i] != best) changed = true;
      labels[i] = best;
    }
    if (!changed) break;
    std::vector<double> sum(k, 0);
    std::vector<std::size_t> count(k, 0);
    for (std::size_t i = 0; i < n; ++i) {
      sum[labels[i]] += values[i];
      ++count[labels[i]];
    }
    for (std::uint32_t c = 0; c < k; ++c)
      if (count[c] > 0) centers[c] = sum[c] / static_cast<double>(count[c]);
  }
  // Relabel by increasing mean, dropping empty clusters.
  std::vector<std::uint32_t> used;
  for (std::uint32_t c = 0; c < k; ++c)
    if (std::find(labels.begin(), labels.end(), c) != labels.end()) used.push_back(c);
  std::sort(used.begin(), used.end(), [&](std::uint32_t a, std::uint32_t b) { return centers[a] < centers[b]; });
  std::vector<std::uint32_t> rank(k, 0);
  for (std::uint32_t r = 0; r < used.size(); ++r) rank[used[r]] = r;
  for (std::uint32_t& l : labels) l = rank[l];
  return labels;
}

std::vector<std::uint32_t> rows_from_gaps(const std::vector<double>& values) {
  const std::size_t n = values.size();
  std::vector<std::uint32_t> labels(n, 0);
  if (n < 2) return labels;
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return values[a] < values[b]; });
  std::vector<double> gaps(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) gaps[i] = values[order[i + 1]] - values[order[i]];
  std::vector<double> sorted_gaps = gaps;
  std::sort(sorted_gaps.begin(), sorted_gaps.end());
  const double median_gap = sorted_gaps[sorted_gaps.size() / 2];
  const double span = values[order.back()] - values[order.front()];
  const double threshold = std::max(kRowGapFactor * median_gap, kRowGapSpan * span);
  std::uint32_t row = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0 && gaps[i - 1] > threshold && span > 0) ++row;
    labels[order[i]] = row;
  }
  return labels;
}

Walkthrough Walkthrough::build(const Scene& scene, const WalkthroughOptions& options) {
  Walkthrough w;
  w.wrap_ = options.wrap;
  w.up_ = estimate_up(scene);
  const std::size_t n = scene.views.size();
  w.row_of_.assign(n, kInvalidId);
  w.elevation_.assign(n, 0);
  w.centers_.assign(n, Vec3d::Zero());
  for (std::uint32_t i = 0; i < n; ++i) {
    if (!scene.views[i].registered) continue;
    w.order_.push_back(i);
    w.centers_[i] = scene.views[i].center();
    w.elevation_[i] = w.centers_[i].dot(w.up_);
  }
  std::stable_sort(w.order_.begin(), w.order_.end(), [&](std::uint32_t a, std::uint32_t b) {
    const View &va = scene.views[a], &vb = scene.views[b];
    return va.id != vb.id ? va.id < vb.id : va.name < vb.name;
  });
  if (w.order_.empty()) return w;

  std::vector<std::uint32_t> label(w.order_.size(), 0);  // per entry of order_, 0 = top row
  if (!options.explicit_rows.empty()) {
    const std::uint32_t rest = static_cast<std::uint32_t>(options.explicit_rows.size());
    for (std::size_t i = 0; i < w.order_.size(); ++i) {
      label[i] = rest;
      const std::uint32_t id = scene.views[w.order_[i]].id;
      for (std::uint32_t r = 0; r < rest && label[i] == rest; ++r)
        if (std::find(options.explicit_rows[r].begin(), options.explicit_rows[r].end(), id) !=
            options.explicit_rows[r].end())
          label[i] = r;
    }
  } else {
    std::vector<double> values;
    for (const std::uint32_t v : w.order_) values.push_back(w.elevation_[v]);
    label = options.rows == 0 ? rows_from_gaps(values) : kmeans_1d(values, options.rows);
    const std::uint32_t top = *std::max_element(label.begin(), label.end());
    for (std::uint32_t& l : label) l = top - l;  // highest elevation first
  }
  const std::uint32_t count = *std::max_element(label.begin(), label.end()) + 1;
  w.rows_.assign(count, {});
  for (std::size_t i = 0; i < w.order_.size(); ++i) w.rows_[label[i]].push_back(w.order_[i]);
  w.rows_.erase(std::remove_if(w.rows_.begin(), w.rows_.end(), [](const auto& r) { return r.empty(); }), w.rows_.end());
  for (std::uint32_t r = 0; r < w.rows_.size(); ++r)
    for (const std::uint32_t v : w.rows_[r]) w.row_of_[v] = r;
  return w;
}

std::uint32_t Walkthrough::row_of(std::uint32_t view) const {
  return view < row_of_.size() ? row_of_[view] : kInvalidId;
}

std::uint32_t Walkthrough::step_in_row(std::uint32_t view, int step) const {
  const std::uint32_t r = row_of(view);
  if (r == kInvalidId) return view;
  const std::vector<std::uint32_t>& row = rows_[r];
  const auto at = static_cast<std::int64_t>(std::find(row.begin(), row.end(), view) - row.begin());
  const auto size = static_cast<std::int64_t>(row.size());
  std::int64_t next = at + step;
  if (next < 0 || next >= size) {
    if (!wrap_) return view;
    next = (next + size) % size;
  }
  return row[static_cast<std::size_t>(next)];
}

std::uint32_t Walkthrough::step_row(std::uint32_t view, int step) const {
  const std::uint32_t r = row_of(view);
  if (r == kInvalidId || rows_.size() < 2) return view;
  const auto count = static_cast<std::int64_t>(rows_.size());
  std::int64_t target = static_cast<std::int64_t>(r) + step;
  if (target < 0 || target >= count) {
    if (!wrap_) return view;
    target = (target + count) % count;
  }
  // The nearest camera centre, measured across the up direction (heights differ by design).
  const auto across = [&](std::uint32_t v) {
    const Vec3d d = centers_[v] - centers_[view];
    return (d - d.dot(up_) * up_).squaredNorm();
  };
  std::uint32_t best = kInvalidId;
  for (const std::uint32_t v : rows_[static_cast<std::size_t>(target)])
    if (best == kInvalidId || across(v) < across(best)) best = v;
  return best;
}

std::uint32_t Walkthrough::next(std::uint32_t view) const { return step_in_row(view, +1); }
std::uint32_t Walkthrough::previous(std::uint32_t view) const { return step_in_row(view, -1); }
std::uint32_t Walkthrough::row_above(std::uint32_t view) const { return step_row(view, -1); }
std::uint32_t Walkthrough::row_below(std::uint32_t view) const { return step_row(view, +1); }

}  // namespace tangible
