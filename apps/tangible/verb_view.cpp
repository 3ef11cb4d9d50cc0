// `tangible view SCENE [--view N] [--device mouse|sim:T.csv|udp:PORT]`: the photo viewer, a
// window with the photo, the occluded haptic cursor and the panel (issue 6). --seconds,
// --cycle-views and --json make it a measurable, scriptable run (frame and view-switch times).
#include <algorithm>
#include <chrono>
#include <iostream>

#include <fmt/format.h>

#include "cli_common.h"
#include "device_spec.h"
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

}  // namespace

void register_view(CLI::App& app, int& exit_code) {
  struct Args {
    std::string scene, view, device = "mouse", haptics = "full", preset = "god-object", model, output_dir = ".",
                screenshot;
    std::uint32_t width = 1280, height = 960;
    double seconds = 0, cycle_s = 0;
    bool no_realtime = false, no_vsync = false, json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* verb = app.add_subcommand("view", "Open the photo viewer: touch the scene behind its photos");
  verb->add_option("SCENE", args->scene, "MVE scene folder or COLMAP model folder")->required();
  verb->add_option("--view", args->view, "First view: id or photo name (default: the first of the walkthrough)");
  verb->add_option("--device", args->device, "mouse (default), sim:TRAJECTORY.csv, udp:PORT or openhaptics");
  verb->add_option("--haptics", args->haptics, "Touch the full mesh or only the view's faces")
      ->check(CLI::IsMember({"full", "view"}));
  verb->add_option("--preset", args->preset, kPresetHelp)->capture_default_str()->check(CLI::IsMember(kPresetNames));
  verb->add_option("--model", args->model, "Mesh or .tgc cache to touch instead of the scene's mesh");
  verb->add_option("--width", args->width, "Window width")->check(CLI::Range(64, 16384));
  verb->add_option("--height", args->height, "Window height")->check(CLI::Range(64, 16384));
  verb->add_option("--output-dir", args->output_dir, "Where screenshots (P, F12) and traces (R) go");
  verb->add_option("--seconds", args->seconds, "Close after S seconds")->check(CLI::Range(0.0, 1e6));
  verb->add_option("--cycle-views", args->cycle_s, "Step to the next view every S seconds (for measuring)")
      ->check(CLI::Range(0.0, 1e6));
  verb->add_option("--screenshot", args->screenshot, "Save the last frame here (PNG) when closing");
  verb->add_flag("--no-realtime", args->no_realtime, "Do not ask for SCHED_FIFO");
  verb->add_flag("--no-vsync", args->no_vsync, "Draw as fast as possible (for measuring frame time)");
  verb->add_flag("--json", args->json, "Print a summary as one JSON object on stdout when closing");
  verb->callback([args, &exit_code] {
    Expected<Scene> scene = load_scene(args->scene);
    if (!scene) {
      exit_code = fail(scene.error());
      return;
    }
    std::uint32_t first = kInvalidId;
    if (!args->view.empty()) {
      first = find_view(*scene, args->view);
      if (first == kInvalidId) {
        exit_code = fail(Error{args->scene, {}, "no view with id or name " + args->view});
        return;
      }
    }
    SceneSessionOptions options;
    options.haptics = *parse_haptics_extent(args->haptics);
    options.model_path = args->model;
    Expected<SceneSession> session = SceneSession::open(std::move(*scene), options);
    if (!session) {
      exit_code = fail(session.error());
      return;
    }
    if (first == kInvalidId) first = session->first_view();
    Expected<ViewState> state = session->select_view(first);
    if (!state) {
      exit_code = fail(state.error());
      return;
    }
    Expected<std::unique_ptr<Device>> device = make_device(args->device, state->mapping, DeviceUse::kWindow);
    if (!device) {
      exit_code = fail(device.error());
      return;
    }
    ViewerOptions vo;
    vo.window_width = args->width;
    vo.window_height = args->height;
    vo.first_view = first;
    vo.force = preset_params(args->preset);
    vo.realtime = !args->no_realtime;
    vo.vsync = !args->no_vsync;
    vo.output_dir = args->output_dir;
    Expected<std::unique_ptr<Viewer>> viewer = Viewer::open(std::move(*session), std::move(*device), vo);
    if (!viewer) {
      exit_code = fail(viewer.error());
      return;
    }
    Viewer& v = **viewer;
    if (!args->json) {
      std::cerr << "tangible: viewing " << args->scene << " with " << v.device().name()
                << ": arrows walk the photos, +/- zoom, T tint, R record, P screenshot, Esc quits\n";
    }
    const auto start = std::chrono::steady_clock::now();
    auto last_switch = start;
    std::vector<double> frame_ms, switch_ms;
    std::uint64_t switches_seen = v.status().view_switches;
    while (!v.should_close()) {
      if (Status s = v.frame(); !s) {
        exit_code = fail(s.error());
        return;
      }
      const auto now = std::chrono::steady_clock::now();
      if (v.status().view_switches != switches_seen && v.status().frames > 1) {
        // The frame after a switch holds its depth pass: count it as the switch, not a frame.
        switches_seen = v.status().view_switches;
        switch_ms.push_back(v.status().view_switch_ms);
      } else if (v.status().frames > 2) {
        frame_ms.push_back(v.status().frame_ms);
      }
      const double elapsed = std::chrono::duration<double>(now - start).count();
      if (args->seconds > 0 && elapsed >= args->seconds) break;
      if (args->cycle_s > 0 && std::chrono::duration<double>(now - last_switch).count() >= args->cycle_s) {
        last_switch = now;
        if (Status s = v.show_view(v.session().walkthrough().next(v.status().view)); !s) {
          exit_code = fail(s.error());
          return;
        }
      }
    }
    if (!args->screenshot.empty()) {
      if (Status s = v.save_screenshot(args->screenshot); !s) {
        exit_code = fail(s.error());
        return;
      }
    }
    const ServoSnapshot servo = v.servo_state();
    const LiveTiming live = v.live_timing();
    if (args->json) {
      print_json({{"frames", v.status().frames},
                  {"frame_ms", {{"p50", percentile(frame_ms, 0.5)}, {"p95", percentile(frame_ms, 0.95)}, {"max", percentile(frame_ms, 1.0)}}},
                  {"view_switches", switch_ms.size()},
                  {"view_switch_ms", {{"p50", percentile(switch_ms, 0.5)}, {"max", percentile(switch_ms, 1.0)}}},
                  {"depth_pass_ms", v.status().depth_pass_ms},
                  {"last_switch_ms", {{"setup", v.status().setup_ms}, {"decode", v.status().decode_ms},
                                      {"upload", v.status().upload_ms}, {"world", v.status().world_ms},
                                      {"depth_pass", v.status().depth_pass_ms}}},
                  {"view", v.status().view},
                  {"zoom", v.status().zoom},
                  {"mesh_faces", v.session().model()->mesh.face_count()},
                  {"servo", {{"ticks", servo.tick}, {"rate_hz", live.rate_hz}, {"tick_p99_ns", live.cost_p99_ns},
                             {"late_1ms", live.late_1ms}, {"contact", servo.contact}}},
                  {"screenshot", args->screenshot}});
    }
  });
}

}  // namespace tangible::cli
