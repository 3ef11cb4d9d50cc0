// `tangible run SCENE_OR_MESH --device sim:T.csv|udp:PORT|openhaptics`: the real-time 1 kHz
// servo loop, headless, with its timing, trace and pop-through count (issue 5).
#include <signal.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <thread>

#include <fmt/format.h>

#include "cli_common.h"
#include "device_spec.h"
#include "scene_info.h"
#include "tangible/collision/pop_through_oracle.h"
#include "tangible/haptics/servo_loop.h"
#include "tangible/haptics/trace_writer.h"
#include "tangible/io/csv.h"
#include "tangible/scene/scene.h"
#include "tangible/scene/scene_session.h"

namespace tangible::cli {
namespace {

volatile sig_atomic_t g_interrupted = 0;
extern "C" void on_interrupt(int) { g_interrupted = 1; }

// `tangible run`: what CLI11 parses into.
struct RunArgs {
  std::string input, device, trace, mesh, images, preset = "god-object";
  std::optional<std::string> view, haptics, relief;
  DeviceFlags device_flags;
  double seconds = 0;  // 0: until the device finishes (a sim script) or Ctrl-C
  int cpu = -1;
  bool no_realtime = false, no_upright = false, json = false;
};

// What the loop drives: the model and the device mapping of one view, and for a scene which
// view and which part of the mesh ("view" and "haptics" in the summary).
struct RunTarget {
  std::shared_ptr<const HapticModel> model;
  DeviceMapping mapping;
  std::optional<nlohmann::json> view;
  std::optional<HapticsExtent> haptics;
  ReliefMode relief = ReliefMode::kOff;
  std::uint32_t relief_faces = 0;         // of `model`'s faces, the relief's
  std::string relief_cache;               // ViewState::relief_cache
  std::optional<SurfaceDepthMm> surface;  // a scene: where the view's surface lies in device mm
  std::vector<std::string> warnings;
  // A scene: its session and view, kept so that the view can be fitted again to the device's
  // own workspace once the device is open (fit_to_device), and where the box came from.
  std::shared_ptr<SceneSession> session;
  std::uint32_t view_index = kInvalidId;
  WorkspaceSource workspace_source = WorkspaceSource::kDefault;
};

// The target's view on its session's box: the model, the mapping, where the surface lies.
Status map_view(RunTarget& t) {
  Expected<ViewState> state = t.session->select_view(t.view_index);
  if (!state) return state.error();
  t.model = state->model;
  t.mapping = state->mapping;
  t.relief_faces = state->relief_faces;
  t.relief_cache = state->relief_cache;
  t.surface = surface_depth_at_center(state->workspace, state->setup->center_points);
  return {};
}

// A scene folder: the view's workspace map (Fig. 3) gives the mapping, and the model is the
// whole mesh or the view's part of it (Fig. 9b). The view is checked before the mesh is
// prepared, so a bad --view fails at once.
Expected<RunTarget> load_scene_target(const RunArgs& args) {
  const std::string& folder = args.input;
  const std::optional<std::string>& view = args.view;
  const HapticsExtent haptics = parse_haptics_extent(args.haptics.value_or("full")).value_or(HapticsExtent::kFull);
  const ReliefMode relief = parse_relief_mode(args.relief.value_or("fill")).value_or(ReliefMode::kFill);
  if (haptics == HapticsExtent::kFull && args.relief && relief != ReliefMode::kOff)
    return Error{
        folder, {}, "--relief " + *args.relief + " needs --haptics view; --haptics full touches the mesh alone"};
  SceneSessionOptions options;
  options.scene.mesh_path = args.mesh;  // a mesh or its .tgc cache, in the scene's world frame
  options.scene.image_dir = args.images;
  options.scene.upright = !args.no_upright;
  Expected<DeviceBox> box = device_box_of(args.device_flags);
  if (!box) return box.error();
  options.box = *box;
  options.scene.require_images = false;  // the loop needs cameras, not pixels
  options.scene.load_points = false;
  options.haptics = haptics;
  options.relief = haptics == HapticsExtent::kView ? relief : ReliefMode::kOff;
  Expected<Scene> scene = load_scene(folder, options.scene);
  if (!scene) return scene.error();
  std::uint32_t index = kInvalidId;
  if (view) {
    index = find_view(*scene, *view);
    if (index == kInvalidId) {
      return Error{
          folder,
          {},
          "--view " + *view + ": no view has this id or name (`tangible info " + folder + "` lists the views)"};
    }
    if (!scene->views[index].registered) {
      return Error{folder, {}, "--view " + *view + ": this view has no camera (not registered); pick another"};
    }
  }
  Expected<SceneSession> session = SceneSession::open(std::move(*scene), options);
  if (!session) return session.error();
  if (index == kInvalidId) index = session->first_view();
  RunTarget t;
  t.session = std::make_shared<SceneSession>(std::move(*session));
  t.view_index = index;
  t.workspace_source = args.device_flags.workspace.empty() ? WorkspaceSource::kDefault : WorkspaceSource::kFlag;
  if (Status mapped = map_view(t); !mapped) return mapped.error();
  const View& v = t.session->scene().views[index];
  t.view = nlohmann::json{{"index", index}, {"id", v.id}, {"name", v.name}};
  t.haptics = haptics;
  t.relief = options.relief;
  t.warnings = t.session->scene().warnings;
  t.warnings.insert(t.warnings.end(), t.session->warnings().begin(), t.session->warnings().end());
  return t;
}

// The device is open: without --workspace, a scene's view is fitted again to the device's own
// workspace where it reports one. (The devices that report one take no mapping of their own, so
// make_device did not depend on the box the view was first fitted to.)
Status fit_to_device(RunTarget& t, const RunArgs& args, const DeviceLimits& limits) {
  if (!t.session) return {};
  Expected<DeviceWorkspace> workspace = device_workspace_of(args.device_flags, limits);
  if (!workspace) return workspace.error();
  t.workspace_source = workspace->source;
  if (workspace->source != WorkspaceSource::kDevice) return {};
  t.session->set_box(workspace->box);
  return map_view(t);
}

// A scene folder (above); a mesh or a cache: device frame = world frame, 1 mm per mesh unit.
Expected<RunTarget> load_run_target(const RunArgs& args) {
  const std::string& path = args.input;
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    if (!is_scene_folder(path)) {
      return Error{path,
                   {},
                   "is a folder but not a scene (no MVE views/ folder, no COLMAP cameras.txt or cameras.bin); "
                   "pass a scene folder, a mesh or a .tgc cache"};
    }
    return load_scene_target(args);
  }
  if (args.view) return Error{path, {}, "--view needs a scene folder; a mesh has no views"};
  if (args.haptics) return Error{path, {}, "--haptics needs a scene folder; on a mesh the whole mesh is touched"};
  if (args.relief) return Error{path, {}, "--relief needs a scene folder; a mesh has no photos to build it from"};
  if (!args.mesh.empty()) return Error{path, {}, "--mesh needs a scene folder; pass the mesh itself instead"};
  if (!args.images.empty()) return Error{path, {}, "--images needs a scene folder; a mesh has no photos"};
  if (!args.device_flags.workspace.empty())
    return Error{path, {}, "--workspace needs a scene folder; on a mesh 1 mm is one mesh unit"};
  Expected<HapticModel> model = load_haptic_model(path, PrepOptions{});
  if (!model) return model.error();
  RunTarget t;
  t.model = std::make_shared<const HapticModel>(std::move(*model));
  t.mapping = DeviceMapping::identity(1.0f);
  return t;
}

// What a run measured: the loop's timing and counts, the device's health, what was touched.
struct RunSummary {
  std::string device_name;
  std::string network_protocol;  // "udp" for a network device, whose packets are counted; else empty
  DeviceStats device;
  std::uint64_t ticks = 0, contact_ticks = 0, pop_throughs = 0, lost_trace_samples = 0;
  double rate_hz = 0, seconds = 0;
  LatencySummary cost, lateness, warm;
  std::uint64_t late_100us = 0, late_1ms = 0, skipped_deadlines = 0, warm_skips = 0, warm_overruns = 0;
  SchedulingReport scheduling;
  std::string trace;  // --trace, or empty
  std::optional<nlohmann::json> view;
  std::optional<HapticsExtent> haptics;
  ReliefMode relief = ReliefMode::kOff;
  std::uint32_t relief_faces = 0;
  std::string relief_cache;
  std::uint32_t model_faces = 0;
  std::optional<SurfaceDepthMm> surface;
  ForceParams force;
  std::optional<DeviceBox> workspace;  // a scene: the device box the view was mapped onto
  WorkspaceSource workspace_source = WorkspaceSource::kDefault;
  ClockReport clock;
};

// The loop's timing, its counts and the trace writer's pop-throughs, once both have stopped.
RunSummary summarize_run(const ServoLoop& loop, const TraceWriter& writer, const Device& device,
                         const RunTarget& target, double seconds) {
  RunSummary s;
  s.device_name = device.name();
  s.network_protocol = device.network_protocol();
  s.device = device.stats();
  s.ticks = loop.ticks();
  s.contact_ticks = loop.contact_ticks();
  s.pop_throughs = writer.summary().pop_throughs;
  s.lost_trace_samples = loop.lost_trace_samples();
  s.rate_hz = loop.measured_rate_hz();
  s.seconds = seconds;
  const TickTiming& timing = loop.timing();
  s.cost = summarize(timing.cost_ns);
  s.lateness = summarize(timing.lateness_ns);
  s.warm = summarize(timing.warm_ns);
  s.late_100us = timing.late_100us;
  s.late_1ms = timing.late_1ms;
  s.skipped_deadlines = timing.skipped_deadlines;
  s.warm_skips = timing.warm_skips;
  s.warm_overruns = timing.warm_overruns;
  s.scheduling = loop.scheduling();
  s.clock = loop.clock();
  s.view = target.view;
  s.haptics = target.haptics;
  s.relief = target.relief;
  s.relief_faces = target.relief_faces;
  s.relief_cache = target.relief_cache;
  s.model_faces = target.model ? target.model->mesh.face_count() : 0;
  s.surface = target.surface;
  return s;
}

// "tangible: running sim in view 0 (name), full mesh, 12.5 mm per world unit": what is about
// to run, and how it stops when neither --seconds nor the device ends it.
void announce_run(const Device& device, const RunTarget& target, double limit_s) {
  std::cerr << "tangible: running " << device.name();
  if (target.view) {
    std::cerr << " in view " << (*target.view)["id"].get<std::uint32_t>() << " ("
              << (*target.view)["name"].get<std::string>() << "), " << to_string(*target.haptics) << " mesh"
              << (target.relief != ReliefMode::kOff ? std::string(" and its relief (") + to_string(target.relief) + ")"
                                                    : "")
              << ", " << fmt::format("{:.4g}", target.mapping.mm_per_world_unit) << " mm per world unit";
  }
  std::cerr << (limit_s > 0 || device.ends_by_itself() ? "" : " (Ctrl-C stops)") << "\n";
}

// Waits while the loop runs: until `limit_s` (when > 0), the device's end (when 0) or Ctrl-C,
// telling on stderr when the device goes silent and comes back. Returns the seconds waited.
double wait_for_end(const Device& device, double limit_s, std::chrono::steady_clock::time_point start) {
  bool reported_silent = false;
  std::string reported_condition;
  while (g_interrupted == 0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (limit_s > 0 && elapsed >= limit_s) break;
    if (limit_s == 0 && device.finished()) break;
    if (device.failed()) break;  // run_loop reports why
    if (std::string condition = device.condition(); condition != reported_condition) {
      if (!condition.empty()) std::cerr << "tangible: " << device.name() << ": " << condition << "\n";
      reported_condition = std::move(condition);
    }
    const DeviceStats ds = device.stats();
    if (ds.silent && !reported_silent) std::cerr << "tangible: " << device.name() << ": the device stopped sending\n";
    if (!ds.silent && reported_silent) std::cerr << "tangible: " << device.name() << ": the device is back\n";
    reported_silent = ds.silent;
  }
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Ctrl-C ends the wait (not the program) while this lives.
class InterruptCatcher {
 public:
  InterruptCatcher() {
    struct sigaction action {};
    action.sa_handler = on_interrupt;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, &previous_);
    sigaction(SIGTERM, &action, &previous_term_);  // a service manager's stop ends the run as Ctrl-C does
    g_interrupted = 0;
  }
  ~InterruptCatcher() {
    sigaction(SIGINT, &previous_, nullptr);
    sigaction(SIGTERM, &previous_term_, nullptr);
  }
  InterruptCatcher(const InterruptCatcher&) = delete;
  InterruptCatcher& operator=(const InterruptCatcher&) = delete;

 private:
  struct sigaction previous_ {};
  struct sigaction previous_term_ {};
};

// Starts the loop on the open `device` with the target's model, waits for the end (above),
// stops the loop and the trace writer; fails where a network device never sent a state.
Expected<RunSummary> run_loop(Device& device, const RunTarget& target, const RunArgs& args) {
  ServoConfig config;
  config.realtime = !args.no_realtime;
  config.cpu = args.cpu;
  config.lock_memory = true;
  ServoLoop loop(device, config);
  const DeviceLimits limits = device.limits();
  const ForceParams force = force_params(args.preset, args.device_flags, &limits);
  loop.publish(std::make_unique<ServoWorld>(target.model, target.mapping, force));
  const PopThroughOracle oracle(target.model->mesh);  // judged in the trace writer's thread
  if (Status started = loop.start(); !started) return started.error();
  TraceWriterOptions trace_options;
  trace_options.path = args.trace;
  trace_options.oracle = &oracle;
  TraceWriter writer(*loop.trace(), trace_options);
  writer.start();

  const double limit_s = args.seconds > 0 ? args.seconds : 0.0;
  double seconds = 0;
  {
    const InterruptCatcher catcher;
    const auto start = std::chrono::steady_clock::now();
    if (!args.json) announce_run(device, target, limit_s);
    seconds = wait_for_end(device, limit_s, start);
  }
  loop.stop();
  if (Status written = writer.finish(); !written) return written.error();
  if (device.failed())
    return make_error(device.name() + ": the device failed after " + fmt::format("{:.1f}", seconds) +
                      " s: " + device.condition());
  if (!device.network_protocol().empty() && device.stats().readings == 0) {
    return make_error(device.name() + ": no state packet arrived in " + fmt::format("{:.1f}", seconds) +
                      " s: " + device.no_state_hint());
  }
  RunSummary summary = summarize_run(loop, writer, device, target, seconds);
  summary.trace = args.trace;
  summary.force = force;
  if (target.session) summary.workspace = target.session->box();
  summary.workspace_source = target.workspace_source;
  return summary;
}

// Loads what to touch, makes the device and runs the loop on it.
Expected<RunSummary> run_run(const RunArgs& args) {
  // The trace's folder is checked first: a session that cannot write its result does not start.
  if (!args.trace.empty())
    if (Status writable = check_output_path(args.trace, "--trace"); !writable) return writable.error();
  Expected<RunTarget> target = load_run_target(args);
  if (!target) return target.error();
  for (const std::string& w : target->warnings) std::cerr << "tangible: warning: " << w << "\n";
  Expected<std::unique_ptr<Device>> device =
      make_device(args.device, target->mapping, DeviceUse::kHeadless, !args.trace.empty());
  if (!device) return device.error();
  // Open before the world is built: the device's workspace and force shape it (the loop's
  // start() then finds it open).
  if (Status opened = (*device)->open(); !opened) return opened.error();
  if (Status fitted = fit_to_device(*target, args, (*device)->limits()); !fitted) return fitted.error();
  if (const std::string w = force_limit_warning(args.device_flags, (*device)->limits()); !w.empty())
    std::cerr << "tangible: warning: " << w << "\n";
  return run_loop(**device, *target, args);
}

nlohmann::json latency_json(const LatencySummary& s) {
  return {{"p50", s.p50}, {"p99", s.p99}, {"p999", s.p999}, {"max", s.max}};
}

void print_run_json(const RunSummary& s) {
  const DeviceStats& ds = s.device;
  nlohmann::json j = {
      {"ticks", s.ticks},
      {"rate_hz", s.rate_hz},
      {"tick_ns", latency_json(s.cost)},
      {"late_100us", s.late_100us},
      {"late_1ms", s.late_1ms},
      {"lost_trace_samples", s.lost_trace_samples},
      {"contact_ticks", s.contact_ticks},
      {"pop_throughs", s.pop_throughs},
      {"lateness_ns", latency_json(s.lateness)},
      {"warm_ns", latency_json(s.warm)},
      {"warm_skips", s.warm_skips},
      {"warm_overruns", s.warm_overruns},
      {"skipped_deadlines", s.skipped_deadlines},
      {"seconds", s.seconds},
      {"realtime", s.scheduling.realtime ? "SCHED_FIFO" : "normal"},
      {"clock", s.clock.device_clock ? "device" : "loop"},
      {"clock_timeouts", s.clock.timeouts},
      {"pinned", s.scheduling.pinned},
      {"memory_locked", s.scheduling.memory_locked},
      {"device",
       {{"name", s.device_name},
        {"readings", ds.readings},
        {"missed_ticks", ds.missed_ticks},
        {"lost_packets", ds.lost_packets},
        {"late_packets", ds.late_packets},
        {"bad_packets", ds.bad_packets},
        {"silent_episodes", ds.silent_episodes}}},
  };
  if (!s.trace.empty()) j["trace"] = s.trace;
  if (s.view) j["view"] = *s.view;
  if (s.haptics) {
    j["haptics"] = to_string(*s.haptics);
    j["relief"] = to_string(s.relief);
    j["relief_faces"] = s.relief_faces;
    if (!s.relief_cache.empty()) j["relief_cache"] = s.relief_cache;
  }
  j["model_faces"] = s.model_faces;
  j["stiffness_N_per_mm"] = s.force.stiffness_N_per_mm;
  j["max_force_N"] = s.force.max_force_N;
  if (s.workspace) {
    const Vec3d& size = s.workspace->size_mm;
    const Vec3d& center = s.workspace->center_mm;
    j["workspace_mm"] = {size.x(), size.y(), size.z()};
    j["workspace_center_mm"] = {center.x(), center.y(), center.z()};
    j["workspace_source"] = to_string(s.workspace_source);
  }
  if (s.surface && s.surface->vertices > 0)  // where the surface lies at the view's centre, device z in mm
    j["surface_mm"] = {{"nearest", s.surface->nearest},
                       {"median", s.surface->median},
                       {"farthest", s.surface->farthest},
                       {"vertices", s.surface->vertices}};
  print_json(j);
}

// The summary: a few lines on stderr, or one JSON object on stdout with --json.
void print_run(const RunSummary& s, bool json) {
  if (json) {
    print_run_json(s);
    return;
  }
  std::cerr << fmt::format(
      "{}: {} ticks in {:.2f} s ({:.1f} Hz, {}), {} in contact, {} pop-throughs\n"
      "  tick cost p50 {} ns, p99 {} ns, p99.9 {} ns, max {} ns; late >100 us: {}, >1 ms: {}; lost trace samples {}\n",
      s.device_name, s.ticks, s.seconds, s.rate_hz, s.scheduling.realtime ? "SCHED_FIFO" : "normal scheduling",
      s.contact_ticks, s.pop_throughs, s.cost.p50, s.cost.p99, s.cost.p999, s.cost.max, s.late_100us, s.late_1ms,
      s.lost_trace_samples);
  if (!s.network_protocol.empty()) {
    const DeviceStats& ds = s.device;
    std::cerr << fmt::format("  {}: {} states, {} ticks without one, {} lost, {} late, {} silent episodes\n",
                             s.network_protocol, ds.readings, ds.missed_ticks, ds.lost_packets, ds.late_packets,
                             ds.silent_episodes);
  }
  if (s.workspace) {
    const Vec3d& size = s.workspace->size_mm;
    std::cerr << fmt::format("  device box {:.0f} x {:.0f} x {:.0f} mm ({})\n", size.x(), size.y(), size.z(),
                             s.workspace_source == WorkspaceSource::kFlag     ? "--workspace"
                             : s.workspace_source == WorkspaceSource::kDevice ? "the device's own workspace"
                                                                              : "the Touch's, by default");
  }
  if (s.surface && s.surface->vertices > 0)
    std::cerr << fmt::format(
        "  the surface at the view's centre lies at device z {:.1f} mm (nearest), {:.1f} (median), "
        "{:.1f} (farthest)\n",
        s.surface->nearest, s.surface->median, s.surface->farthest);
  if (!s.trace.empty()) std::cerr << "  wrote " << s.trace << "\n";
}

}  // namespace

void register_run(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* verb =
      app.add_subcommand("run", "Run the 1 kHz haptic loop headless on a device (sim, udp or openhaptics)");
  verb->footer("Example: tangible run sample --device sim:press.csv --seconds 2 --trace trace.csv");
  verb->add_option("SCENE_OR_MESH", args->input, "Scene folder (MVE or COLMAP), PLY/OBJ mesh or .tgc cache")
      ->required();
  verb->add_option("--device", args->device, "sim:TRAJECTORY.csv, udp:PORT (loopback), openhaptics or dhd")->required();
  verb->add_option("--view", args->view, "View (id or name) whose workspace the device maps to (default: the first)");
  verb->add_option("--haptics", args->haptics,
                   "Scene: touch the full mesh or only the view's part of it (default full)")
      ->check(CLI::IsMember({"full", "view"}));
  add_relief_option(*verb, args->relief);
  verb->add_option("--mesh", args->mesh,
                   "Scene: the mesh (or its .tgc cache) to touch instead of the one found in the folder");
  verb->add_option("--images", args->images,
                   "COLMAP: the folder of the photos (default: images/ in or above the model)");
  verb->add_option("--seconds", args->seconds, "Stop after S seconds (default: the sim script's length; else Ctrl-C)")
      ->check(CLI::Range(0.0, 1e6));
  verb->add_option("--trace", args->trace, "Write TRACE.csv here (one row per tick)");
  verb->add_option("--preset", args->preset, kPresetHelp)->capture_default_str()->check(CLI::IsMember(kPresetNames));
  add_device_flags(*verb, args->device_flags, false);
  verb->add_option("--cpu", args->cpu, "Pin the servo thread to this CPU")->check(CLI::Range(0, 1023));
  verb->add_flag("--no-realtime", args->no_realtime, "Do not ask for SCHED_FIFO");
  add_no_upright_flag(*verb, args->no_upright);
  verb->add_flag("--json", args->json, "Print the summary as one JSON object on stdout");
  verb->callback([args, &exit_code] {
    exit_code = report(run_run(*args), [&args](const RunSummary& s) { print_run(s, args->json); });
  });
}

}  // namespace tangible::cli
