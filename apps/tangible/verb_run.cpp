// `tangible run SCENE_OR_MESH --device sim:T.csv|udp:PORT|openhaptics`: the real-time 1 kHz
// servo loop, headless, with its timing, trace and pop-through count (issue 5).
#include <signal.h>

#include <atomic>
#include <filesystem>
#include <iostream>
#include <optional>

#include <fmt/format.h>

#include "cli_common.h"
#include "device_spec.h"
#include "tangible/collision/pop_through_oracle.h"
#include "tangible/devices/sim_device.h"
#include "tangible/devices/udp_device.h"
#include "tangible/haptics/servo_loop.h"
#include "tangible/haptics/trace_writer.h"
#include "tangible/io/csv.h"
#include "tangible/scene/scene.h"
#include "tangible/scene/scene_session.h"

namespace tangible::cli {
namespace {

volatile sig_atomic_t g_interrupted = 0;
extern "C" void on_interrupt(int) { g_interrupted = 1; }

// What the loop drives: the model and the device mapping of one view, and for a scene which
// view and which part of the mesh ("view" and "haptics" in the summary).
struct RunTarget {
  std::shared_ptr<const HapticModel> model;
  DeviceMapping mapping;
  std::optional<nlohmann::json> view;
  std::optional<HapticsExtent> haptics;
  std::vector<std::string> warnings;
};

// A scene folder: the view's workspace map (Fig. 3) gives the mapping, and the model is the
// whole mesh or the view's part of it (Fig. 9b). The view is checked before the mesh is
// prepared, so a bad --view fails at once.
Expected<RunTarget> load_scene_target(const std::string& folder, const std::optional<std::string>& view,
                                      HapticsExtent haptics, const std::string& mesh) {
  SceneSessionOptions options;
  options.scene.mesh_path = mesh;  // a mesh or its .tgc cache, in the scene's world frame
  options.scene.require_images = false;  // the loop needs cameras, not pixels
  options.scene.load_points = false;
  options.haptics = haptics;
  Expected<Scene> scene = load_scene(folder, options.scene);
  if (!scene) return scene.error();
  std::uint32_t index = kInvalidId;
  if (view) {
    index = find_view(*scene, *view);
    if (index == kInvalidId) {
      return Error{folder, {},
                   "--view " + *view + ": no view has this id or name (`tangible info " + folder +
                       "` lists the views)"};
    }
    if (!scene->views[index].registered) {
      return Error{folder, {}, "--view " + *view + ": this view has no camera (not registered); pick another"};
    }
  }
  Expected<SceneSession> session = SceneSession::open(std::move(*scene), options);
  if (!session) return session.error();
  if (index == kInvalidId) index = session->first_view();
  Expected<ViewState> state = session->select_view(index);
  if (!state) return state.error();
  const View& v = session->scene().views[index];
  RunTarget t;
  t.model = state->model;
  t.mapping = state->mapping;
  t.view = nlohmann::json{{"index", index}, {"id", v.id}, {"name", v.name}};
  t.haptics = haptics;
  t.warnings = session->scene().warnings;
  t.warnings.insert(t.warnings.end(), session->warnings().begin(), session->warnings().end());
  return t;
}

// A scene folder (above); a mesh or a cache: device frame = world frame, 1 mm per mesh unit.
Expected<RunTarget> load_run_target(const std::string& path, const std::optional<std::string>& view,
                                    const std::optional<std::string>& haptics, const std::string& mesh) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    if (!is_scene_folder(path)) {
      return Error{path, {},
                   "is a folder but not a scene (no MVE views/ folder, no COLMAP cameras.txt or cameras.bin); "
                   "pass a scene folder, a mesh or a .tgc cache"};
    }
    return load_scene_target(path, view, parse_haptics_extent(haptics.value_or("full")).value_or(HapticsExtent::kFull),
                             mesh);
  }
  if (view) return Error{path, {}, "--view needs a scene folder; a mesh has no views"};
  if (haptics) return Error{path, {}, "--haptics needs a scene folder; on a mesh the whole mesh is touched"};
  if (!mesh.empty()) return Error{path, {}, "--mesh needs a scene folder; pass the mesh itself instead"};
  Expected<HapticModel> model = load_haptic_model(path, PrepOptions{});
  if (!model) return model.error();
  RunTarget t;
  t.model = std::make_shared<const HapticModel>(std::move(*model));
  t.mapping = DeviceMapping::identity(1.0f);
  return t;
}

nlohmann::json summary_json(const LatencySummary& s) {
  return {{"p50", s.p50}, {"p99", s.p99}, {"p999", s.p999}, {"max", s.max}};
}

}  // namespace

void register_run(CLI::App& app, int& exit_code) {
  struct Args {
    std::string input, device, trace, mesh, preset = "god-object";
    std::optional<std::string> view, haptics;
    double seconds = 0;
    int cpu = -1;
    bool no_realtime = false, json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* verb = app.add_subcommand("run", "Run the 1 kHz haptic loop headless on a device (sim, udp or openhaptics)");
  verb->add_option("SCENE_OR_MESH", args->input, "Scene folder (MVE or COLMAP), PLY/OBJ mesh or .tgc cache")->required();
  verb->add_option("--device", args->device, "sim:TRAJECTORY.csv, udp:PORT (loopback) or openhaptics")->required();
  verb->add_option("--view", args->view, "View (id or name) whose workspace the device maps to (default: the first)");
  verb->add_option("--haptics", args->haptics, "Scene: touch the full mesh or only the view's part of it (default full)")
      ->check(CLI::IsMember({"full", "view"}));
  verb->add_option("--mesh", args->mesh, "Scene: the mesh (or its .tgc cache) to touch instead of the one found in the folder");
  verb->add_option("--seconds", args->seconds, "Stop after S seconds (default: the sim script's length; else Ctrl-C)")
      ->check(CLI::Range(0.0, 1e6));
  verb->add_option("--trace", args->trace, "Write TRACE.csv here (one row per tick)");
  verb->add_option("--preset", args->preset, kPresetHelp)->capture_default_str()->check(CLI::IsMember(kPresetNames));
  verb->add_option("--cpu", args->cpu, "Pin the servo thread to this CPU")->check(CLI::Range(0, 1023));
  verb->add_flag("--no-realtime", args->no_realtime, "Do not ask for SCHED_FIFO");
  verb->add_flag("--json", args->json, "Print the summary as one JSON object on stdout");
  verb->callback([args, &exit_code] {
    Expected<RunTarget> target = load_run_target(args->input, args->view, args->haptics, args->mesh);
    if (!target) {
      exit_code = fail(target.error());
      return;
    }
    for (const std::string& w : target->warnings) std::cerr << "tangible: warning: " << w << "\n";
    Expected<std::unique_ptr<Device>> made = make_device(args->device, target->mapping, DeviceUse::kHeadless);
    if (!made) {
      exit_code = fail(made.error());
      return;
    }
    Device& device = **made;
    auto* sim = dynamic_cast<SimDevice*>(&device);
    auto* udp = dynamic_cast<UdpDevice*>(&device);

    ServoConfig config;
    config.realtime = !args->no_realtime;
    config.cpu = args->cpu;
    config.lock_memory = true;
    ServoLoop loop(device, config);
    const ForceParams params = preset_params(args->preset);
    loop.publish(std::make_unique<ServoWorld>(target->model, target->mapping, params));
    const PopThroughOracle oracle(target->model->mesh);  // judged in the trace writer's thread

    if (Status started = loop.start(); !started) {
      exit_code = fail(started.error());
      return;
    }
    TraceWriterOptions trace_options;
    trace_options.path = args->trace;
    trace_options.oracle = &oracle;
    TraceWriter writer(*loop.trace(), trace_options);
    writer.start();

    struct sigaction action {}, previous {};
    action.sa_handler = on_interrupt;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, &previous);
    g_interrupted = 0;
    const auto start = std::chrono::steady_clock::now();
    const double limit_s = args->seconds > 0 ? args->seconds : 0.0;
    bool reported_silent = false;
    if (!args->json) {
      std::cerr << "tangible: running " << device.name();
      if (target->view) {
        std::cerr << " in view " << (*target->view)["id"].get<std::uint32_t>() << " ("
                  << (*target->view)["name"].get<std::string>() << "), " << to_string(*target->haptics) << " mesh, "
                  << fmt::format("{:.4g}", target->mapping.mm_per_world_unit) << " mm per world unit";
      }
      std::cerr << (limit_s > 0 || sim ? "" : " (Ctrl-C stops)") << "\n";
    }
    while (g_interrupted == 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (limit_s > 0 && elapsed >= limit_s) break;
      if (limit_s == 0 && sim != nullptr && sim->finished()) break;
      const DeviceStats ds = device.stats();
      if (ds.silent && !reported_silent) std::cerr << "tangible: " << device.name() << ": the device stopped sending\n";
      if (!ds.silent && reported_silent) std::cerr << "tangible: " << device.name() << ": the device is back\n";
      reported_silent = ds.silent;
    }
    sigaction(SIGINT, &previous, nullptr);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    loop.stop();
    const Status written = writer.finish();
    if (!written) {
      exit_code = fail(written.error());
      return;
    }
    const DeviceStats ds = device.stats();
    if (udp != nullptr && ds.readings == 0) {
      exit_code = fail(make_error(device.name() + ": no state packet arrived in " + fmt::format("{:.1f}", seconds) +
                                  " s: is the bridge (or tangible-device-sim --port " + std::to_string(udp->port()) +
                                  ") running and sending to 127.0.0.1:" + std::to_string(udp->port()) + "?"));
      return;
    }

    const TickTiming& timing = loop.timing();
    const LatencySummary cost = summarize(timing.cost_ns);
    const LatencySummary lateness = summarize(timing.lateness_ns);
    const TraceSummary& trace = writer.summary();
    const SchedulingReport sched = loop.scheduling();
    if (args->json) {
      nlohmann::json j = {
          {"ticks", loop.ticks()},
          {"rate_hz", loop.measured_rate_hz()},
          {"tick_ns", summary_json(cost)},
          {"late_100us", timing.late_100us},
          {"late_1ms", timing.late_1ms},
          {"lost_trace_samples", loop.lost_trace_samples()},
          {"contact_ticks", loop.contact_ticks()},
          {"pop_throughs", trace.pop_throughs},
          {"lateness_ns", summary_json(lateness)},
          {"warm_ns", summary_json(summarize(timing.warm_ns))},
          {"warm_skips", timing.warm_skips},
          {"warm_overruns", timing.warm_overruns},
          {"skipped_deadlines", timing.skipped_deadlines},
          {"seconds", seconds},
          {"realtime", sched.realtime ? "SCHED_FIFO" : "normal"},
          {"pinned", sched.pinned},
          {"memory_locked", sched.memory_locked},
          {"device",
           {{"name", device.name()},
            {"readings", ds.readings},
            {"missed_ticks", ds.missed_ticks},
            {"lost_packets", ds.lost_packets},
            {"late_packets", ds.late_packets},
            {"bad_packets", ds.bad_packets},
            {"silent_episodes", ds.silent_episodes}}},
      };
      if (!args->trace.empty()) j["trace"] = args->trace;
      if (target->view) j["view"] = *target->view;
      if (target->haptics) j["haptics"] = to_string(*target->haptics);
      print_json(j);
    } else {
      std::cerr << fmt::format(
          "{}: {} ticks in {:.2f} s ({:.1f} Hz, {}), {} in contact, {} pop-throughs\n"
          "  tick cost p50 {} ns, p99 {} ns, p99.9 {} ns, max {} ns; late >100 us: {}, >1 ms: {}; lost trace samples {}\n",
          device.name(), loop.ticks(), seconds, loop.measured_rate_hz(), sched.realtime ? "SCHED_FIFO" : "normal scheduling",
          loop.contact_ticks(), trace.pop_throughs, cost.p50, cost.p99, cost.p999, cost.max, timing.late_100us,
          timing.late_1ms, loop.lost_trace_samples());
      if (udp != nullptr) {
        std::cerr << fmt::format("  udp: {} states, {} ticks without one, {} lost, {} late, {} silent episodes\n",
                                 ds.readings, ds.missed_ticks, ds.lost_packets, ds.late_packets, ds.silent_episodes);
      }
      if (!args->trace.empty()) std::cerr << "  wrote " << args->trace << "\n";
    }
  });
}

}  // namespace tangible::cli
