// The two CSV files of the haptic verbs: trajectories (scripted or recorded HIP motion, read
// strictly) and traces (one row per servo tick, written by replay and run).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "tangible/core/expected.h"
#include "tangible/core/types.h"

namespace tangible {

// Which frame a trajectory's positions are in, told by its header.
enum class TrajectoryFrame : std::uint8_t {
  kWorld = 0,   // `t_ms,x,y,z`: world (mesh) units
  kDevice = 1,  // `t_ms,dx_mm,dy_mm,dz_mm`: device millimetres
};

// Samples in time order (t_ms non-decreasing); at least one.
struct Trajectory {
  TrajectoryFrame frame = TrajectoryFrame::kWorld;
  std::vector<double> t_ms;
  std::vector<Vec3f> points;

  std::size_t size() const { return t_ms.size(); }
  double duration_ms() const { return t_ms.empty() ? 0.0 : t_ms.back() - t_ms.front(); }
};

// Parses a trajectory. Strict: the header must be one of the two above; every row has
// exactly 4 numeric fields (spaces around a field are allowed), none NaN or Inf, and time
// never goes backwards. Empty lines are skipped; CRLF is accepted. Errors carry `path` and
// "line N".
Expected<Trajectory> parse_trajectory_csv(std::string_view text, const std::string& path = {});
Expected<Trajectory> read_trajectory_csv(const std::string& path);

// The position at `t_ms`, linear between samples, clamped to the first and last.
// `hint` (in/out, may be null) is the index of the segment last used: a caller that walks
// forward in time gets O(1) per call. noexcept, allocates nothing (servo-thread safe).
Vec3f sample_trajectory(const Trajectory& trajectory, double t_ms, std::size_t* hint = nullptr) noexcept;

// What a user should hear before a session follows `trajectory` (read from `path`): times
// that look like seconds (t_ms is in milliseconds), and, when a trace is written, a trace of
// more than 1 GB at one row per 1 kHz tick. One line each, naming the file; none when all is
// well.
std::vector<std::string> trajectory_warnings(const Trajectory& trajectory, const std::string& path, bool writes_trace);

// Writes `t_ms,x,y,z` (or the device header) and one row per sample.
std::string format_trajectory_csv(const Trajectory& trajectory);

// One row of TRACE.csv (DESIGN.md contract). Positions in world units, force in N along the
// world axes, query_ns the collision query's cost.
struct TraceRow {
  std::uint64_t tick = 0;
  double t_ms = 0;
  std::array<float, 3> hip{};
  std::array<float, 3> proxy{};
  std::array<float, 3> force{};
  bool contact = false;
  PrimitiveKind primitive_kind = PrimitiveKind::kNone;
  std::uint32_t primitive_id = kInvalidId;  // written as an empty field when kInvalidId
  std::uint32_t iterations = 0;
  std::uint64_t query_ns = 0;
};

// "tick,t_ms,hip_x,...,query_ns\n".
const char* trace_csv_header();

// Appends one row (with its newline). Floats are written shortest-round-trip; allocates only
// when `out` must grow (reserve it).
void append_trace_row(std::string& out, const TraceRow& row);

// Reads a TRACE.csv back (for tests and tools), strictly: header, field count, numbers,
// primitive kinds.
Expected<std::vector<TraceRow>> parse_trace_csv(std::string_view text, const std::string& path = {});
Expected<std::vector<TraceRow>> read_trace_csv(const std::string& path);

}  // namespace tangible
