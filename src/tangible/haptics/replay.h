// Headless replay of a trajectory through the detector and the force model on a simulated
// 1 kHz clock, as fast as it goes (issue 3 sec. 4): the trace and the pop-through count.
#pragma once

#include <cstdint>
#include <string>

#include "tangible/collision/contact_detector.h"
#include "tangible/core/expected.h"
#include "tangible/haptics/force_model.h"
#include "tangible/haptics/tick_timing.h"
#include "tangible/io/csv.h"
#include "tangible/prep/haptic_model.h"

namespace tangible {

struct ReplayOptions {
  ForceParams force;       // its response is the detector's
  std::string trace_path;  // TRACE.csv to write (atomically); empty: none
  double period_ms = 1.0;  // the simulated clock
  bool judge = true;       // count pop-throughs with the independent oracle
};

struct ReplayResult {
  std::uint64_t ticks = 0;
  std::uint64_t contact_ticks = 0;
  std::uint64_t pop_throughs = 0;
  std::uint64_t first_pop_through_tick = 0;  // valid when pop_throughs > 0
  LatencySummary query_ns;                   // detect() per tick, measured
  double max_step = 0;                       // largest HIP motion in one tick, world units
  double mean_step = 0;                      // mean HIP motion per tick, world units
};

// Tick k is at t0 + k * period_ms, for every such time up to the last sample (to 1e-6 tick);
// the HIP is the trajectory interpolated there. World (mesh) units throughout: the force
// model's mm_per_world_unit is taken as given (1 by default). A device-frame trajectory is
// refused (it needs a view's mapping: `tangible run`). Errors: the trajectory frame, writing
// the trace.
Expected<ReplayResult> replay_trajectory(const HapticModel& model, const Trajectory& trajectory,
                                         const ReplayOptions& options);

}  // namespace tangible
