// libFuzzer target: the strict trajectory CSV reader (io/csv.h). An accepted trajectory has
// at least one sample, finite values and time that never goes backwards; sampling it at and
// between its times stays finite.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "fuzz_check.h"
#include "tangible/io/csv.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tangible;
  const auto trajectory = parse_trajectory_csv(fuzz::as_text(data, size), "trajectory.csv");
  if (!trajectory) return 0;
  const Trajectory& t = *trajectory;
  TANGIBLE_FUZZ_CHECK(t.size() >= 1 && t.points.size() == t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    TANGIBLE_FUZZ_CHECK(std::isfinite(t.t_ms[i]));
    if (i > 0) TANGIBLE_FUZZ_CHECK(t.t_ms[i] >= t.t_ms[i - 1]);
  }
  std::size_t hint = 0;
  for (std::size_t i = 0; i < t.size() && i < 64; ++i) {
    const Vec3f p = sample_trajectory(t, t.t_ms[i] + 0.5, &hint);
    TANGIBLE_FUZZ_CHECK(std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z()));
  }
  return 0;
}
