// `tangible replay MESH_OR_CACHE --trajectory T.csv --out TRACE.csv`: the detector and force
// model tick by tick over a trajectory on a simulated 1 kHz clock, headless (issue 3 sec. 4).
#include <iostream>

#include <fmt/format.h>

#include "cli_common.h"
#include "tangible/haptics/replay.h"
#include "tangible/io/csv.h"

namespace tangible::cli {
namespace {

struct ReplayArgs {
  std::string input, trajectory, out, preset = "god-object";
  bool json = false;
};

// The replay's counts and timing, and the mesh's scale to judge the motion per tick by.
struct ReplaySummary {
  ReplayResult result;
  std::uint32_t faces = 0;
  double median_edge_length = 0;
};

// Reads the trajectory (mesh units) and the mesh, and replays one over the other into --out.
Expected<ReplaySummary> run_replay(const ReplayArgs& args) {
  if (Status writable = check_output_path(args.out, "--out"); !writable) return writable.error();
  Expected<Trajectory> trajectory = read_trajectory_csv(args.trajectory);
  if (!trajectory) return trajectory.error();
  for (const std::string& w : trajectory_warnings(*trajectory, args.trajectory, true))
    std::cerr << "tangible: warning: " << w << "\n";
  if (trajectory->frame != TrajectoryFrame::kWorld) {
    return Error{args.trajectory, "line 1",
                 "replay works in mesh units: the header must be t_ms,x,y,z (a t_ms,dx_mm,dy_mm,dz_mm "
                 "trajectory needs a view's device mapping: tangible run)"};
  }
  Expected<HapticModel> model = load_haptic_model(args.input, PrepOptions{});
  if (!model) return model.error();
  ReplayOptions options;
  options.force = preset_params(args.preset);
  options.trace_path = args.out;
  Expected<ReplayResult> result = replay_trajectory(*model, *trajectory, options);
  if (!result) return result.error();
  return ReplaySummary{std::move(*result), model->mesh.face_count(), model->mesh.median_edge_length()};
}

// The summary: one JSON object on stdout with --json, else two lines on stderr.
void print_replay(const ReplaySummary& s, const ReplayArgs& args) {
  const ReplayResult& r = s.result;
  const double edge = s.median_edge_length;
  if (args.json) {
    print_json({
        {"ticks", r.ticks},
        {"contact_ticks", r.contact_ticks},
        {"pop_throughs", r.pop_throughs},
        {"query_ns",
         {{"p50", r.query_ns.p50}, {"p99", r.query_ns.p99}, {"p999", r.query_ns.p999}, {"max", r.query_ns.max}}},
        {"preset", args.preset},
        {"faces", s.faces},
        {"median_edge_length", edge},
        {"step_per_tick",
         {{"max", r.max_step},
          {"mean", r.mean_step},
          {"max_edges", edge > 0 ? r.max_step / edge : 0.0},
          {"mean_edges", edge > 0 ? r.mean_step / edge : 0.0}}},
        {"trace", args.out},
    });
  } else {
    std::cerr << fmt::format(
        "{}: {} ticks, {} in contact, {} pop-throughs; query p50 {} ns, p99 {} ns, p99.9 {} ns, max {} ns\n"
        "  motion per tick: max {:.4g} ({:.2f} median edges), mean {:.4g}; wrote {}\n",
        args.trajectory, r.ticks, r.contact_ticks, r.pop_throughs, r.query_ns.p50, r.query_ns.p99, r.query_ns.p999,
        r.query_ns.max, r.max_step, edge > 0 ? r.max_step / edge : 0.0, r.mean_step, args.out);
  }
}

}  // namespace

void register_replay(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<ReplayArgs>();
  CLI::App* verb = app.add_subcommand(
      "replay", "Run collision detection and force over a trajectory, tick by tick (1 kHz simulated)");
  verb->footer("Example: tangible replay sphere.ply --trajectory press.csv --out trace.csv --json");
  verb->add_option("MESH_OR_CACHE", args->input, "PLY/OBJ mesh or .tgc cache")->required();
  verb->add_option("--trajectory", args->trajectory, "CSV with header t_ms,x,y,z (mesh units)")->required();
  verb->add_option("--out", args->out, "Write TRACE.csv here (one row per tick)")->required();
  verb->add_option("--preset", args->preset, kPresetHelp)->capture_default_str()->check(CLI::IsMember(kPresetNames));
  verb->add_flag("--json", args->json, "Print the summary as one JSON object on stdout");
  verb->callback([args, &exit_code] {
    exit_code = report(run_replay(*args), [&args](const ReplaySummary& s) { print_replay(s, *args); });
  });
}

}  // namespace tangible::cli
