#include "cli_common.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include <fmt/format.h>

#include "tangible/io/text_scan.h"

namespace tangible::cli {

Expected<std::pair<std::uint32_t, std::uint32_t>> parse_frame_size(const std::string& text, std::uint32_t min_side) {
  const std::size_t x = text.find('x');
  double w = 0, h = 0;
  if (x == std::string::npos || !io_detail::parse_number(std::string_view(text).substr(0, x), w) ||
      !io_detail::parse_number(std::string_view(text).substr(x + 1), h) || w < min_side || h < min_side || w > 16384 ||
      h > 16384 || w != std::floor(w) || h != std::floor(h)) {
    return make_error("--size " + text + ": expected WxH, whole numbers from " + std::to_string(min_side) +
                      " to 16384");
  }
  return std::pair{static_cast<std::uint32_t>(w), static_cast<std::uint32_t>(h)};
}

int fail(const Error& error) {
  std::cerr << "tangible: " << error.message() << "\n";
  return kExitBadInput;
}

Status check_output_path(const std::string& path, const std::string& flag) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(path, ec)) return Error{path, {}, flag + ": is a folder; give a file name"};
  const fs::path folder = fs::path(path).parent_path();
  if (!folder.empty() && !fs::is_directory(folder, ec))
    return Error{path, {}, flag + ": the folder " + folder.string() + " does not exist"};
  if (::access(folder.empty() ? "." : folder.c_str(), W_OK) != 0)
    return Error{
        path, {}, flag + ": the folder " + (folder.empty() ? std::string(".") : folder.string()) + " is not writable"};
  return {};
}

bool stderr_is_terminal() { return ::isatty(STDERR_FILENO) == 1; }

void print_json(const nlohmann::json& object) { std::cout << object.dump(2) << std::endl; }

nlohmann::json prep_report_json(const PrepReport& r, const HapticModel& model) {
  nlohmann::json seconds = nlohmann::json::object();
  double total = 0;
  for (const auto& [step, s] : r.seconds) {
    seconds[step] = s;
    total += s;
  }
  seconds["total"] = total;
  const auto& g = r.grid;
  return {
      {"vertices_in", r.clean.vertices_in},
      {"faces_in", r.clean.faces_in},
      {"duplicate_groups", r.clean.duplicate_groups},
      {"duplicate_vertices", r.clean.duplicate_vertices},
      {"faces_removed_duplicate_vertices", r.clean.faces_removed_duplicate_vertices},
      {"faces_removed_zero_area", r.clean.faces_removed_zero_area},
      {"faces_removed_duplicate", r.clean.faces_removed_duplicate},
      {"vertices_removed_unreferenced", r.clean.vertices_removed_unreferenced},
      {"holes_filled", r.clean.holes_filled},
      {"faces_added_filling_holes", r.clean.faces_added_filling_holes},
      {"vertices_added_filling_holes", r.clean.vertices_added_filling_holes},
      {"vertices", model.mesh.vertex_count()},
      {"faces", model.mesh.face_count()},
      {"edges", model.mesh.edge_count()},
      {"boundary_edges", r.topology.boundary_edges},
      {"nonmanifold_edges", r.topology.nonmanifold_edges},
      {"inconsistent_orientation_edges", r.topology.inconsistent_orientation_edges},
      {"faces_flipped", r.topology.faces_flipped},
      {"components", r.topology.components},
      {"median_edge_length", model.mesh.median_edge_length()},
      {"grid",
       {{"dims", g.dims},
        {"cell_size", g.cell_size},
        {"max_faces_per_cell", g.max_faces_per_cell},
        {"max_faces_per_cell_bound", g.bound},
        {"bound_reached", g.bound_reached},
        {"sizes_tried", g.sizes_tried},
        {"mean_faces_per_nonempty_cell", g.mean_faces_per_nonempty_cell},
        {"nonempty_cells", g.nonempty_cells},
        {"refined_cells", g.refined_cells},
        {"leaf_cells", g.leaf_cells},
        {"finest_cell_size", g.finest_cell_size},
        {"bytes", g.bytes}}},
      {"bytes_total", r.bytes_total},
      {"seconds", seconds},
  };
}

ProgressLine::ProgressLine(bool enabled, int total_steps)
    : enabled_(enabled && stderr_is_terminal()), total_steps_(total_steps) {
  if (enabled_) thread_ = std::thread([this] { run(); });
}

ProgressLine::~ProgressLine() { done(); }

void ProgressLine::step(const std::string& name) {
  if (!enabled_) return;
  name_ = name;
  name_ptr_.store(name_.c_str());
  step_start_ns_.store(std::chrono::steady_clock::now().time_since_epoch().count());
  step_index_.fetch_add(1);
}

void ProgressLine::done() {
  if (!enabled_ || stop_.exchange(true)) return;
  thread_.join();
  std::fprintf(stderr, "\r\033[K");
}

void ProgressLine::run() {
  using namespace std::chrono;
  while (!stop_.load()) {
    std::this_thread::sleep_for(milliseconds(100));
    const int index = step_index_.load();
    const char* name = name_ptr_.load();
    if (index == 0 || name == nullptr) continue;
    const double elapsed =
        duration<double>(steady_clock::now().time_since_epoch() - steady_clock::duration(step_start_ns_.load()))
            .count();
    if (elapsed < 1.0) continue;  // only steps longer than a second
    const int width = 20, filled = width * (index - 1) / std::max(1, total_steps_);
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.resize(width, '.');
    std::fprintf(stderr, "\r\033[K[%s] %d/%d %s %.1f s", bar.c_str(), index, total_steps_, name, elapsed);
    std::fflush(stderr);
  }
}

ForceParams preset_params(const std::string& name) {
  ForceParams p;
  (void)ForceParams::from_name(name, p);
  return p;
}

void add_device_flags(CLI::App& verb, DeviceFlags& flags, bool cursor) {
  verb.add_option("--workspace", flags.workspace,
                  "The device's usable box WxHxD in mm, about its origin (default: the device's own workspace, else "
                  "160x120x70)");
  verb.add_option("--stiffness", flags.stiffness_N_per_mm,
                  "Spring stiffness at the device, N/mm (default: the preset's, 0.5)")
      ->check(CLI::Range(0.001f, 10.0f));
  verb.add_option("--max-force", flags.max_force_N,
                  "Force clamp, N (default: the preset's 3.3, or the device's nominal continuous force where smaller)")
      ->check(CLI::Range(0.01f, 100.0f));
  if (cursor)
    verb.add_option("--cursor-radius", flags.cursor_radius_mm, "The cursor ball's radius in device mm")
        ->check(CLI::Range(0.1, 50.0));
}

Expected<DeviceBox> device_box_of(const DeviceFlags& flags) {
  DeviceBox box;
  if (flags.workspace.empty()) return box;
  double v[3];
  std::string_view rest = flags.workspace;
  for (int i = 0; i < 3; ++i) {
    const std::size_t x = i < 2 ? rest.find('x') : rest.size();
    if (x == std::string_view::npos || !io_detail::parse_number(rest.substr(0, x), v[i]) || !(v[i] >= 10) ||
        !(v[i] <= 2000))
      return make_error("--workspace " + flags.workspace +
                        ": expected WxHxD in mm, each from 10 to 2000 (e.g. 160x120x70)");
    rest = i < 2 ? rest.substr(x + 1) : std::string_view{};
  }
  box.size_mm = Vec3d(v[0], v[1], v[2]);
  return box;
}

const char* to_string(WorkspaceSource source) {
  switch (source) {
    case WorkspaceSource::kFlag: return "flag";
    case WorkspaceSource::kDevice: return "device";
    case WorkspaceSource::kDefault: break;
  }
  return "default";
}

Expected<DeviceWorkspace> device_workspace_of(const DeviceFlags& flags, const DeviceLimits& limits) {
  DeviceWorkspace out;
  if (!flags.workspace.empty()) {
    Expected<DeviceBox> box = device_box_of(flags);
    if (!box) return box.error();
    out.box = *box;
    out.source = WorkspaceSource::kFlag;
    return out;
  }
  const Vec3d lo = limits.workspace_min_mm.cast<double>(), hi = limits.workspace_max_mm.cast<double>();
  if (limits.reports_workspace && lo.allFinite() && hi.allFinite() && (hi - lo).minCoeff() > 0) {
    out.box.center_mm = 0.5 * (lo + hi);
    out.box.size_mm = hi - lo;
    out.source = WorkspaceSource::kDevice;
  }
  return out;
}

ForceParams force_params(const std::string& preset, const DeviceFlags& flags, const DeviceLimits* limits) {
  ForceParams p = preset_params(preset);
  if (flags.stiffness_N_per_mm) p.stiffness_N_per_mm = *flags.stiffness_N_per_mm;
  if (flags.max_force_N) {
    p.max_force_N = *flags.max_force_N;
  } else if (limits != nullptr && std::isfinite(limits->max_force_N) && limits->max_force_N > 0) {
    p.max_force_N = std::min(p.max_force_N, limits->max_force_N);
  }
  return p;
}

std::string force_limit_warning(const DeviceFlags& flags, const DeviceLimits& limits) {
  if (!flags.max_force_N || !std::isfinite(limits.max_force_N) || limits.max_force_N <= 0 ||
      *flags.max_force_N <= limits.max_force_N)
    return {};
  return fmt::format("--max-force {:g} N is above the device's {:g} N; forces stay within {:g} N", *flags.max_force_N,
                     limits.max_force_N, limits.max_force_N);
}

}  // namespace tangible::cli
