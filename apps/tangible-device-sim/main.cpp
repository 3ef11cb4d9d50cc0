// tangible-device-sim: the device side of the UDP protocol (docs/udp-protocol.md). A simulated
// hand follows a script, sends its position at 1 kHz and is pushed back by the forces it gets.
#include <chrono>
#include <cmath>
#include <iostream>
#include <thread>

#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "tangible/devices/sim_device.h"
#include "tangible/devices/udp_device.h"
#include "tangible/io/csv.h"

namespace {

constexpr int kExitOk = 0, kExitInternal = 1, kExitBadInput = 2;

int fail(const tangible::Error& e) {
  std::cerr << "tangible-device-sim: " << e.message() << "\n";
  return kExitBadInput;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace tangible;
  CLI::App app{"tangible-device-sim: a simulated haptic device speaking tangible's UDP protocol"};
  app.option_defaults()->always_capture_default();  // --help shows each option's default
  std::string host = "127.0.0.1", trajectory_path, pattern = "press";
  int port = udp::kDefaultPort;
  double seconds = 0, rate_hz = 1000, depth_mm = 5, radius_mm = 20, surface_z_mm = 0;
  std::uint32_t drop_every = 0;
  double silent_after_ms = -1;
  bool kinematic = false, json = false;
  app.add_option("--host", host, "Where tangible listens (IPv4)");
  app.add_option("--port", port, "Its port (tangible run --device udp:PORT)")->check(CLI::Range(1, 65535));
  app.add_option("--trajectory", trajectory_path, "Script: CSV t_ms,dx_mm,dy_mm,dz_mm (or t_ms,x,y,z taken as mm)");
  app.add_option("--pattern", pattern,
                 "Procedural script when no --trajectory, from 10 mm in front of the surface: press (down "
                 "through it and hold) or circle (down, then circles in it)")
      ->check(CLI::IsMember({"press", "circle"}));
  app.add_option("--surface-z", surface_z_mm,
                 "Where the surface lies along device z, mm: surface_mm.nearest of `tangible run --json`");
  app.add_option("--depth", depth_mm, "How far behind the surface the script aims, mm");
  app.add_option("--radius", radius_mm, "Circle radius, mm");
  app.add_option("--seconds", seconds, "Run this long (default: the script's length)")->check(CLI::Range(0.0, 1e6));
  app.add_option("--rate", rate_hz, "Packets per second")->check(CLI::Range(1.0, 10000.0));
  app.add_option("--drop-every", drop_every,
                 "Do not send every Nth state (a lost packet; its sequence number is skipped)");
  app.add_option("--silent-after-ms", silent_after_ms, "Stop sending after this long (a device gone silent)");
  app.add_flag("--kinematic", kinematic, "The cursor follows the script exactly (forces are only recorded)");
  app.add_flag("--json", json, "Print a summary as one JSON object on stdout");
  app.footer("Example: tangible-device-sim --port 7000 --pattern press --surface-z 12 --depth 3");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitBadInput;
  }

  Trajectory script;
  if (!trajectory_path.empty()) {
    Expected<Trajectory> t = read_trajectory_csv(trajectory_path);
    if (!t) return fail(t.error());
    script = std::move(*t);
  } else {
    // Both patterns start in free space, 10 mm in front of the surface.
    const auto z = [&](double mm) { return static_cast<float>(surface_z_mm + mm); };
    if (pattern == "press") {
      script = make_press_script(Vec3f(0, 0, z(10)), Vec3f(0, 0, z(-depth_mm)), 500, 1000);
    } else {
      script = make_circle_script(Vec3f(0, 0, z(-depth_mm)), static_cast<float>(radius_mm), 1000, 1.5);
      for (double& t : script.t_ms) t += 500;  // first the approach, from in front of the circle's start
      script.t_ms.insert(script.t_ms.begin(), 0.0);
      script.points.insert(script.points.begin(), Vec3f(script.points.front().x(), script.points.front().y(), z(10)));
    }
  }
  Expected<UdpDeviceEndpoint> endpoint = UdpDeviceEndpoint::connect(host, static_cast<std::uint16_t>(port));
  if (!endpoint) return fail(endpoint.error());

  const double period_ms = 1000.0 / rate_hz;
  const double run_ms = seconds > 0 ? seconds * 1000.0 : script.duration_ms();
  SimHand hand;
  std::size_t hint = 0;
  std::uint64_t ticks = 0, force_ticks = 0, dropped = 0;
  float max_force = 0;
  double min_z = 1e30;
  // The longest run of ticks without a fresh force while the hand was pressed (the last fresh
  // force was not zero): a stall of either process or of the loopback path. Over it the hand
  // moves on a held, then faded, force and sinks in, so the peak force measures the loop
  // only when this stays short.
  std::uint64_t stale_run = 0, longest_pressed_stale_run = 0;
  bool pressed = false;
  const auto start = std::chrono::steady_clock::now();
  const auto period = std::chrono::nanoseconds(static_cast<std::int64_t>(period_ms * 1e6));
  auto deadline = start;
  for (double t = 0; t <= run_ms + 1e-9; t += period_ms, ++ticks) {
    std::this_thread::sleep_until(deadline);
    deadline += period;
    const Vec3f target = sample_trajectory(script, script.t_ms.front() + t, &hint);
    bool fresh = false;
    const Vec3f force = endpoint->receive_force(&fresh);
    if (fresh) pressed = force.norm() > 0;
    stale_run = fresh || !pressed ? 0 : stale_run + 1;
    longest_pressed_stale_run = std::max(longest_pressed_stale_run, stale_run);
    if (ticks == 0 || kinematic) {
      hand.reset(target);
    } else {
      hand.step(target, force, static_cast<float>(period_ms * 1e-3));
    }
    max_force = std::max(max_force, force.norm());
    if (force.norm() > 0) ++force_ticks;
    min_z = std::min(min_z, static_cast<double>(hand.position_mm().z()));
    const bool silent = silent_after_ms >= 0 && t >= silent_after_ms;
    if (silent) continue;
    if (drop_every > 0 && (ticks + 1) % drop_every == 0) {
      endpoint->skip_sequence();
      ++dropped;
      continue;
    }
    endpoint->send_state(hand.position_mm(), 0);
  }
  // Let the last forces arrive before the summary.
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  (void)endpoint->receive_force();

  const Vec3f p = hand.position_mm();
  if (json) {
    nlohmann::json j = {
        {"ticks", ticks},
        {"states_sent", endpoint->sent()},
        {"states_dropped", dropped},
        {"forces_received", endpoint->forces_received()},
        {"forces_lost", endpoint->forces_lost()},
        {"force_ticks", force_ticks},
        {"max_force_N", max_force},
        {"longest_pressed_stale_ticks", longest_pressed_stale_run},
        {"final_position_mm", {p.x(), p.y(), p.z()}},
        {"min_z_mm", min_z},
    };
    std::cout << j.dump(2) << std::endl;
  } else {
    std::cerr << fmt::format(
        "tangible-device-sim: {} ticks, {} states sent ({} dropped), {} forces received ({} lost), max force {:.3f} N, "
        "final position ({:.3f}, {:.3f}, {:.3f}) mm\n",
        ticks, endpoint->sent(), dropped, endpoint->forces_received(), endpoint->forces_lost(), max_force, p.x(), p.y(),
        p.z());
  }
  return endpoint->sent() > 0 || silent_after_ms == 0 ? kExitOk : kExitInternal;
}
