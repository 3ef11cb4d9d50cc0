#include "tangible/haptics/replay.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>

#include "tangible/collision/pop_through_oracle.h"
#include "tangible/core/file_io.h"

namespace tangible {
namespace {
std::array<float, 3> arr(const Vec3f& v) { return {v.x(), v.y(), v.z()}; }
}  // namespace

Expected<ReplayResult> replay_trajectory(const HapticModel& model, const Trajectory& trajectory,
                                         const ReplayOptions& options) {
  if (trajectory.frame != TrajectoryFrame::kWorld) {
    return make_error(
        "replay takes a trajectory in world (mesh) units with the header t_ms,x,y,z; one in device "
        "millimetres (t_ms,dx_mm,dy_mm,dz_mm) needs a view's mapping: use tangible run");
  }
  if (trajectory.size() == 0) return make_error("the trajectory has no samples");
  if (!(options.period_ms > 0)) return make_error("the replay period must be positive");

  ContactDetector detector(model.mesh, model.grid, options.force.collision());
  ForceModel force(model.mesh, options.force);
  std::unique_ptr<PopThroughOracle> oracle;
  if (options.judge) oracle = std::make_unique<PopThroughOracle>(model.mesh);

  const double t0 = trajectory.t_ms.front();
  const auto ticks = static_cast<std::uint64_t>(std::floor(trajectory.duration_ms() / options.period_ms + 1e-6)) + 1;
  const float dt_s = static_cast<float>(options.period_ms * 1e-3);
  ReplayResult result;
  result.ticks = ticks;
  LatencyHistogram query;

  // The tick loop; rows stream to `text` (flushed to `out` in blocks) when a trace is asked.
  const auto run = [&](FileWriter* out) -> Status {
    std::string text;
    if (out != nullptr) {
      text = trace_csv_header();
      text.reserve(1u << 17);
    }
    std::size_t hint = 0;
    Vec3f last_proxy = Vec3f::Zero(), last_hip = Vec3f::Zero();
    double step_sum = 0;
    for (std::uint64_t k = 0; k < ticks; ++k) {
      const double t = t0 + static_cast<double>(k) * options.period_ms;
      const Vec3f hip = sample_trajectory(trajectory, t, &hint);
      const auto q0 = std::chrono::steady_clock::now();
      const ContactReport report = detector.detect(hip);
      const auto q1 = std::chrono::steady_clock::now();
      const ForceSample sample = force.compute(report, dt_s);
      const auto query_ns =
          static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(q1 - q0).count());
      query.record(query_ns);
      if (report.contact) ++result.contact_ticks;
      if (oracle && k > 0 && oracle->passes_through(last_proxy, hip, report.contact, report.proxy)) {
        if (result.pop_throughs == 0) result.first_pop_through_tick = k;
        ++result.pop_throughs;
      }
      if (k > 0) {
        const double step = (hip - last_hip).norm();
        step_sum += step;
        result.max_step = std::max(result.max_step, step);
      }
      last_proxy = report.proxy;
      last_hip = hip;
      if (out != nullptr) {
        TraceRow row;
        row.tick = k;
        row.t_ms = t;
        row.hip = arr(hip);
        row.proxy = arr(report.proxy);
        row.force = arr(sample.force_N);
        row.contact = report.contact;
        row.primitive_kind = report.primitive.kind;
        row.primitive_id = report.primitive.id;
        row.iterations = report.iterations;
        row.query_ns = query_ns;
        append_trace_row(text, row);
        if (text.size() > (1u << 16)) {
          out->write(text);
          text.clear();
        }
      }
    }
    if (out != nullptr && !text.empty()) out->write(text);
    result.mean_step = ticks > 1 ? step_sum / static_cast<double>(ticks - 1) : 0.0;
    return {};
  };

  if (options.trace_path.empty()) {
    (void)run(nullptr);
  } else {
    Status written = write_file_atomic(options.trace_path, [&](FileWriter& out) { return run(&out); });
    if (!written) return written.error();
  }
  result.query_ns = summarize(query);
  return result;
}

}  // namespace tangible
