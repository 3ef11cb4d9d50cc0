// Shared pieces of the CLI verbs: exit codes, the one-line error print, JSON output, and the
// progress line on stderr.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "tangible/core/expected.h"
#include "tangible/devices/device.h"
#include "tangible/haptics/force_model.h"
#include "tangible/prep/haptic_model.h"
#include "tangible/render/scene_frame.h"
#include "tangible/scene/workspace.h"

namespace tangible::cli {

// DESIGN.md contract: 0 ok, 2 bad input or usage, 1 internal error.
inline constexpr int kExitOk = 0;
inline constexpr int kExitInternal = 1;
inline constexpr int kExitBadInput = 2;

// Prints "tangible: <message>" on stderr and returns kExitBadInput.
int fail(const Error& error);

// The one failure path of every verb: its work's error as one line on stderr (exit 2), or its
// summary handed to `print` (exit 0).
template <typename Summary, typename Print>
int report(const Expected<Summary>& result, Print&& print) {
  if (!result) return fail(result.error());
  print(*result);
  return kExitOk;
}

// --preset: its help and the parameters it names (the CLI checks the name is one of them).
inline constexpr const char* kPresetHelp =
    "Collision response and force: god-object (the proxy never passes through the surface), smooth (the "
    "god-object with force shading, friction and a ramp) or paper (Sec. 3.3-3.4 as published; can pop through)";
inline const std::vector<std::string> kPresetNames{"god-object", "smooth", "paper"};
ForceParams preset_params(const std::string& name);

// The device's box and force on the verbs that map a device onto a view: --workspace WxHxD (mm),
// --stiffness (N/mm), --max-force (N), and where a cursor is drawn --cursor-radius (mm).
struct DeviceFlags {
  std::string workspace;                    // empty: the device's own workspace, else the Touch's 160x120x70
  std::optional<float> stiffness_N_per_mm;  // unset: the preset's
  std::optional<float> max_force_N;         // unset: the preset's, at most the device's max_force_N
  double cursor_radius_mm = kCursorRadiusMm;
};
void add_device_flags(CLI::App& verb, DeviceFlags& flags, bool cursor);
// --workspace, or the Touch's 160x120x70 without it (a verb with no device).
Expected<DeviceBox> device_box_of(const DeviceFlags& flags);

// Where a verb's device box came from: --workspace, the open device's own report
// (DeviceLimits::reports_workspace), or the Touch's default.
enum class WorkspaceSource { kFlag, kDevice, kDefault };
const char* to_string(WorkspaceSource source);  // "flag", "device", "default"
struct DeviceWorkspace {
  DeviceBox box;
  WorkspaceSource source = WorkspaceSource::kDefault;
};
// --workspace when given; else the box of `limits` (an open device's) where it reports one;
// else the Touch's 160x120x70.
Expected<DeviceWorkspace> device_workspace_of(const DeviceFlags& flags, const DeviceLimits& limits);

// The preset's parameters with --stiffness and --max-force. Without --max-force, and given an
// open device's `limits`, the clamp is the preset's or the device's max_force_N (OpenHaptics:
// its nominal continuous force), whichever is smaller; the servo loop clamps to the device's
// anyway.
ForceParams force_params(const std::string& preset, const DeviceFlags& flags, const DeviceLimits* limits = nullptr);

// A warning when --max-force asks for more than the device's nominal continuous force (the
// servo loop still holds every force to the device's limit); empty otherwise.
std::string force_limit_warning(const DeviceFlags& flags, const DeviceLimits& limits);

// `--size WxH`: whole numbers from `min_side` to 16384 (photos, frames, windows).
Expected<std::pair<std::uint32_t, std::uint32_t>> parse_frame_size(const std::string& text, std::uint32_t min_side);

// Checks before any work that `path` can be written: its folder exists and is a folder, and
// `path` is not a folder itself. The error names the flag and the path.
Status check_output_path(const std::string& path, const std::string& flag);

// Whether stderr is a terminal: progress redrawn with '\r' only then, else one line per step.
bool stderr_is_terminal();

// Prints exactly one JSON object on stdout.
void print_json(const nlohmann::json& object);

// The report of preprocessing, with the keys `tangible prep --json` promises.
nlohmann::json prep_report_json(const PrepReport& report, const HapticModel& model);

// A one-line progress bar on stderr for steps longer than a second, when stderr is a
// terminal and not --quiet. Steps are announced with step(); it redraws in its own thread.
class ProgressLine {
 public:
  ProgressLine(bool enabled, int total_steps);
  ~ProgressLine();
  void step(const std::string& name);
  void done();

 private:
  void run();
  bool enabled_;
  int total_steps_;
  std::atomic<int> step_index_{0};
  std::atomic<bool> stop_{false};
  std::string name_;  // written before step_index_ is bumped, read after
  std::atomic<const char*> name_ptr_{nullptr};
  std::chrono::steady_clock::time_point step_start_;
  std::atomic<std::int64_t> step_start_ns_{0};
  std::thread thread_;
};

// Where the verbs register themselves.
void register_info(CLI::App& app, int& exit_code);
void register_prep(CLI::App& app, int& exit_code);
void register_make_mesh(CLI::App& app, int& exit_code);
void register_project(CLI::App& app, int& exit_code);
void register_check_alignment(CLI::App& app, int& exit_code);
void register_replay(CLI::App& app, int& exit_code);
void register_run(CLI::App& app, int& exit_code);
void register_render(CLI::App& app, int& exit_code);
void register_view(CLI::App& app, int& exit_code);
void register_make_sample(CLI::App& app, int& exit_code);

}  // namespace tangible::cli
