// `tangible view SCENE [--view N] [--device mouse|sim:T.csv|udp:PORT]`: the photo viewer, a
// window with the photo, the occluded haptic cursor and the panel (issue 6). --seconds,
// --cycle-views and --json make it a measurable, scriptable run (frame and view-switch times).
#include <algorithm>
#include <chrono>
#include <iostream>

#include <fmt/format.h>

#include "cli_common.h"
#include "device_spec.h"
#include "scene_info.h"
#include "tangible/scene/scene.h"
#include "tangible/scene/scene_session.h"
#include "tangible/viewer/viewer.h"

namespace tangible::cli {
namespace {

double percentile(std::vector<double> values, double q) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  const auto i = static_cast<std::size_t>(q * static_cast<double>(values.size() - 1) + 0.5);
  return values[std::min(i, values.size() - 1)];
}

struct ViewArgs {
  std::string scene, view, device = "mouse", haptics = "full", preset = "god-object", model, images, output_dir = ".",
                           screenshot;
  std::optional<std::string> relief;
  DeviceFlags device_flags;
  std::uint32_t width = 1280, height = 960;
  double seconds = 0, cycle_s = 0;
  bool no_realtime = false, no_vsync = false, no_upright = false, json = false;
};

// What the session measured, read when the window closed.
struct ViewSummary {
  ViewerStatus status;
  std::vector<double> frame_ms, switch_ms;  // frames without a view switch; the frames that held one
  std::uint32_t mesh_faces = 0;
  std::string haptics, relief;  // --haptics, and the relief touched with it ("off" for full)
  ServoSnapshot servo;
  LiveTiming live;
  std::string screenshot;
};

// The scene, its session on the first view (--view, or the walkthrough's first), the device
// mapped to that view's workspace, and the window.
Expected<std::unique_ptr<Viewer>> open_viewer(const ViewArgs& args) {
  if (args.haptics == "full" && args.relief && *args.relief != "off")
    return Error{
        args.scene, {}, "--relief " + *args.relief + " needs --haptics view; --haptics full touches the mesh alone"};
  SceneLoadOptions scene_options;
  scene_options.image_dir = args.images;
  scene_options.upright = !args.no_upright;
  Expected<Scene> scene = load_scene(args.scene, scene_options);
  if (!scene) return scene.error();
  std::uint32_t first = kInvalidId;
  if (!args.view.empty()) {
    first = find_view(*scene, args.view);
    if (first == kInvalidId) return Error{args.scene, {}, "no view with id or name " + args.view};
  }
  SceneSessionOptions options;
  options.haptics = *parse_haptics_extent(args.haptics);
  options.relief = parse_relief_mode(args.relief.value_or("fill")).value_or(ReliefMode::kFill);
  options.model_path = args.model;
  Expected<DeviceBox> box = device_box_of(args.device_flags);
  if (!box) return box.error();
  options.box = *box;
  Expected<SceneSession> session = SceneSession::open(std::move(*scene), options);
  if (!session) return session.error();
  if (first == kInvalidId) first = session->first_view();
  Expected<ViewState> state = session->select_view(first);
  if (!state) return state.error();
  Expected<std::unique_ptr<Device>> device = make_device(args.device, state->mapping, DeviceUse::kWindow);
  if (!device) return device.error();
  // Opened before the viewer starts its loop (which then finds it open): without --workspace
  // the views are fitted to the device's own workspace where it reports one (the devices that
  // do take no mapping, so make_device did not depend on the first box), and the force clamp
  // follows its nominal force.
  if (Status opened = (*device)->open(); !opened) return opened.error();
  const DeviceLimits limits = (*device)->limits();
  Expected<DeviceWorkspace> workspace = device_workspace_of(args.device_flags, limits);
  if (!workspace) return workspace.error();
  if (workspace->source == WorkspaceSource::kDevice) session->set_box(workspace->box);
  ViewerOptions vo;
  vo.window_width = args.width;
  vo.window_height = args.height;
  vo.first_view = first;
  vo.force = force_params(args.preset, args.device_flags, &limits);
  if (const std::string w = force_limit_warning(args.device_flags, limits); !w.empty())
    std::cerr << "tangible: warning: " << w << "\n";
  vo.cursor_radius_mm = args.device_flags.cursor_radius_mm;
  vo.box_source = to_string(workspace->source);
  vo.realtime = !args.no_realtime;
  vo.vsync = !args.no_vsync;
  vo.output_dir = args.output_dir;
  return Viewer::open(std::move(*session), std::move(*device), vo);
}

// Draws frames until the window closes or --seconds pass, stepping views every --cycle-views
// seconds; times each frame, and each view switch apart from the frames.
Status drive_viewer(Viewer& v, const ViewArgs& args, ViewSummary& summary) {
  const auto start = std::chrono::steady_clock::now();
  auto last_switch = start;
  std::uint64_t switches_seen = v.status().view_switches;
  while (!v.should_close()) {
    if (Status s = v.frame(); !s) return s;
    const auto now = std::chrono::steady_clock::now();
    if (v.status().view_switches != switches_seen && v.status().frames > 1) {
      // The frame after a switch holds its depth pass: count it as the switch, not a frame.
      switches_seen = v.status().view_switches;
      summary.switch_ms.push_back(v.status().view_switch_ms);
    } else if (v.status().frames > 2) {
      summary.frame_ms.push_back(v.status().frame_ms);
    }
    const double elapsed = std::chrono::duration<double>(now - start).count();
    if (args.seconds > 0 && elapsed >= args.seconds) break;
    if (args.cycle_s > 0 && std::chrono::duration<double>(now - last_switch).count() >= args.cycle_s) {
      last_switch = now;
      if (Status s = v.show_view(v.session().walkthrough().next(v.status().view)); !s) return s;
    }
  }
  return {};
}

// Opens the window, runs it (the keys on stderr first), saves --screenshot and reads the timing.
Expected<ViewSummary> run_view(const ViewArgs& args) {
  Expected<std::unique_ptr<Viewer>> viewer = open_viewer(args);
  if (!viewer) return viewer.error();
  Viewer& v = **viewer;
  if (!args.json) {
    std::cerr << "tangible: viewing " << args.scene << " with " << v.device().name()
              << ": arrows walk the photos, +/- zoom, T tint, R record, P screenshot, Esc quits\n";
  }
  ViewSummary summary;
  if (Status s = drive_viewer(v, args, summary); !s) return s.error();
  if (!args.screenshot.empty()) {
    if (Status s = v.save_screenshot(args.screenshot); !s) return s.error();
  }
  summary.status = v.status();
  summary.mesh_faces = v.session().model()->mesh.face_count();
  summary.haptics = args.haptics;
  summary.relief = v.session().haptics() == HapticsExtent::kView ? to_string(v.session().options().relief) : "off";
  summary.servo = v.servo_state();
  summary.live = v.live_timing();
  summary.screenshot = args.screenshot;
  return summary;
}

// With --json, the session's timing as one JSON object on stdout; nothing otherwise.
void print_view(const ViewSummary& s, bool json) {
  if (!json) return;
  const ViewerStatus& st = s.status;
  print_json({{"frames", st.frames},
              {"frame_ms",
               {{"p50", percentile(s.frame_ms, 0.5)},
                {"p95", percentile(s.frame_ms, 0.95)},
                {"max", percentile(s.frame_ms, 1.0)}}},
              {"view_switches", s.switch_ms.size()},
              {"view_switch_ms", {{"p50", percentile(s.switch_ms, 0.5)}, {"max", percentile(s.switch_ms, 1.0)}}},
              {"depth_pass_ms", st.depth_pass_ms},
              {"last_switch_ms",
               {{"setup", st.setup_ms},
                {"decode", st.decode_ms},
                {"upload", st.upload_ms},
                {"world", st.world_ms},
                {"depth_pass", st.depth_pass_ms}}},
              {"view", st.view},
              {"zoom", st.zoom},
              {"mesh_faces", s.mesh_faces},
              {"haptics", s.haptics},
              {"relief", s.relief},
              {"servo",
               {{"ticks", s.servo.tick},
                {"rate_hz", s.live.rate_hz},
                {"tick_p99_ns", s.live.cost_p99_ns},
                {"late_1ms", s.live.late_1ms},
                {"contact", s.servo.contact}}},
              {"screenshot", s.screenshot}});
}

}  // namespace

void register_view(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<ViewArgs>();
  CLI::App* verb = app.add_subcommand("view", "Open the photo viewer: touch the scene behind its photos");
  verb->footer("Example: tangible view sample --device mouse");
  verb->add_option("SCENE", args->scene, "MVE scene folder or COLMAP model folder")->required();
  verb->add_option("--view", args->view, "First view: id or photo name (default: the first of the walkthrough)");
  verb->add_option("--device", args->device, "mouse (default), sim:TRAJECTORY.csv, udp:PORT, openhaptics or dhd");
  verb->add_option("--haptics", args->haptics, "Touch the full mesh or only the view's faces")
      ->check(CLI::IsMember({"full", "view"}));
  add_relief_option(*verb, args->relief);
  verb->add_option("--preset", args->preset, kPresetHelp)->capture_default_str()->check(CLI::IsMember(kPresetNames));
  verb->add_option("--mesh", args->model, "Mesh or .tgc cache to touch instead of the scene's mesh");
  verb->add_option("--images", args->images,
                   "COLMAP: the folder of the photos (default: images/ in or above the model)");
  add_device_flags(*verb, args->device_flags, true);
  verb->add_option("--width", args->width, "Window width")->check(CLI::Range(64, 16384));
  verb->add_option("--height", args->height, "Window height")->check(CLI::Range(64, 16384));
  verb->add_option("--output-dir", args->output_dir, "Where screenshots (P, F12) and traces (R) go");
  verb->add_option("--seconds", args->seconds, "Close after S seconds")->check(CLI::Range(0.0, 1e6));
  verb->add_option("--cycle-views", args->cycle_s, "Step to the next view every S seconds (for measuring)")
      ->check(CLI::Range(0.0, 1e6));
  verb->add_option("--screenshot", args->screenshot, "Save the last frame here (PNG) when closing");
  verb->add_flag("--no-realtime", args->no_realtime, "Do not ask for SCHED_FIFO");
  add_no_upright_flag(*verb, args->no_upright);
  verb->add_flag("--no-vsync", args->no_vsync, "Draw as fast as possible (for measuring frame time)");
  verb->add_flag("--json", args->json, "Print a summary as one JSON object on stdout when closing");
  verb->callback([args, &exit_code] {
    exit_code = report(run_view(*args), [&args](const ViewSummary& s) { print_view(s, args->json); });
  });
}

}  // namespace tangible::cli
