// tangible-bench: the benchmarks that print the tables of docs/benchmarks.md.
#include <filesystem>
#include <iostream>

#include <CLI/CLI.hpp>

#include "bench_collide.h"
#include "bench_latency.h"
#include "bench_prep.h"
#include "bench_relief.h"
#include "bench_servo.h"
#include "bench_stress.h"

int main(int argc, char** argv) {
  using namespace tangible::bench;
  CLI::App app{"tangible-bench: benchmarks, each printing a table"};
  app.require_subcommand(1);
  int exit_code = 0;

  PrepBenchOptions prep;
  prep.base_mesh = std::filesystem::path(TANGIBLE_SHARED_DATA) / "monstree/surface-L3-clean.ply";
  CLI::App* prep_cmd = app.add_subcommand("prep", "Read + preprocess + cache load throughput and memory, vs Assimp");
  prep_cmd->add_option("--base", prep.base_mesh, "Real mesh to subdivide");
  prep_cmd->add_option("--sizes", prep.sizes_millions, "Triangle counts in millions")->delimiter(',');
  prep_cmd->add_option("--work-dir", prep.work_dir, "Where the generated inputs go");
  prep_cmd->add_option("--repetitions", prep.repetitions, "Runs per size (median reported)")->check(CLI::Range(1, 50));
  prep_cmd->add_flag("!--no-assimp", prep.assimp, "Skip the Assimp baseline");
  prep_cmd->callback([&] { exit_code = run_prep_benchmark(prep); });

  CollideBenchOptions collide;
  collide.base_mesh = prep.base_mesh;
  CLI::App* collide_cmd = app.add_subcommand("collide",
                                             "Per-tick collision cost: the god-object vs the same step on Embree; the "
                                             "hybrid detector vs brute force, Embree, grid scan");
  collide_cmd->add_option("--base", collide.base_mesh, "Real mesh to subdivide");
  collide_cmd->add_option("--sizes", collide.sizes_millions, "Triangle counts in millions")->delimiter(',');
  collide_cmd->add_option("--work-dir", collide.work_dir, "Where the generated inputs and caches go");
  collide_cmd->add_option("--out-dir", collide.out_dir, "Where collide.dat and collide.png go");
  collide_cmd->add_option("--ticks", collide.ticks_back_to_back, "Ticks per trajectory, back to back");
  collide_cmd->add_option("--paced-ticks", collide.ticks_paced, "Ticks per trajectory, paced at 1 kHz");
  collide_cmd->add_option("--grid-scan-max-millions", collide.grid_scan_max_millions,
                          "Run the grid-scan baseline only on meshes up to this many million triangles");
  collide_cmd->add_flag("!--no-paced", collide.paced, "Skip the paced runs");
  collide_cmd->add_option(
      "--warm-spin-us", collide.warm_spin_us,
      "Warmed rows: spin this long before each deadline and warm the method there (0: no warmed rows)");
  collide_cmd->add_flag("!--no-plot", collide.plot, "Skip the gnuplot PNG");
  collide_cmd->add_option("--plot-script", collide.plot_script, "The gnuplot script that draws collide.png")
      ->capture_default_str();
  collide_cmd->add_flag("--huge-pages", collide.huge_pages,
                        "Load each model's cache into memory on transparent huge pages instead of mapping it");
  collide_cmd->callback([&] { exit_code = run_collide_benchmark(collide); });

  LatencyBenchOptions latency;
  CLI::App* latency_cmd =
      app.add_subcommand("latency", "This machine's cost of a cold load, by buffer size and page size");
  latency_cmd->add_option("--sizes-mib", latency.sizes_mib, "Buffer sizes in MiB")->delimiter(',');
  latency_cmd->add_option("--paced-chains", latency.paced_chains, "Paced ticks (one chain each)")
      ->check(CLI::Range(1u, 1000000u));
  latency_cmd->add_option("--loads-per-paced-chain", latency.loads_per_paced_chain, "Dependent loads per paced tick");
  latency_cmd->callback([&] { exit_code = run_latency_benchmark(latency); });

  ServoBenchOptions servo;
  servo.base_mesh = prep.base_mesh;
  CLI::App* servo_cmd = app.add_subcommand(
      "servo", "1 kHz loop quality on a large mesh against a bare timer thread in the same run, with and without load");
  servo_cmd->option_defaults()->always_capture_default();  // every option's help shows its default
  servo_cmd->add_option("--model", servo.model_path, "A .tgc or mesh (empty: the subdivided shared mesh)");
  servo_cmd->add_option("--base", servo.base_mesh, "Real mesh to subdivide");
  servo_cmd->add_option("--millions", servo.millions, "Triangles of the subdivided mesh, in millions");
  servo_cmd->add_option("--work-dir", servo.work_dir, "Where the generated inputs and caches go");
  servo_cmd->add_option("--seconds", servo.seconds, "Run time per arm (bare timer, loop, loop + render traffic), s");
  servo_cmd->add_option("--block-seconds", servo.block_seconds,
                        "Length of one block, s (the arms and load conditions take turns by block; rounded so that "
                        "each arm gets --seconds)");
  servo_cmd
      ->add_option("--load-threads", servo.load_threads,
                   "Memory-streaming threads of the render-traffic arm (-1: one per core)")
      ->check(CLI::Range(-1, 256));
  servo_cmd->add_option("--load-mib", servo.load_mib, "Buffer each memory-streaming thread sweeps, MiB")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1} << 16));
  servo_cmd
      ->add_option("--cpu-load-threads", servo.cpu_load_threads,
                   "Busy arithmetic threads in the CPU-loaded blocks (-1: one per core)")
      ->check(CLI::Range(-1, 256));
  servo_cmd->add_flag(
      "!--no-realtime", servo.realtime,
      "Normal scheduling for the servo and bare timer threads instead of SCHED_FIFO (default: SCHED_FIFO)");
  servo_cmd->add_option("--cpu", servo.cpu, "Pin the servo and bare timer threads to this CPU (-1: no pinning)")
      ->check(CLI::Range(-1, 1023));
  servo_cmd->add_option("--trace", servo.trace_path,
                        "Write each loop block's TRACE.csv here, the block, arm and load inserted before the "
                        "extension (empty: none)");
  servo_cmd->add_option("--seed", servo.seed, "Random seed of the strike positions");
  servo_cmd->add_flag("!--no-warm", servo.warm_detector,
                      "No detector warm-up in the spin before each deadline (default: warm-up on)");
  servo_cmd->callback([&] { exit_code = run_servo_benchmark(servo); });

  StressBenchOptions stress;
  stress.monstree_path = prep.base_mesh;
  CLI::App* stress_cmd =
      app.add_subcommand("stress", "Pop-through stress: random trajectories judged by the oracle every tick");
  stress_cmd->add_option("--ticks", stress.ticks, "Ticks per mesh")
      ->check(CLI::Range(std::uint64_t{100}, std::uint64_t{1'000'000'000}));
  stress_cmd->add_option("--seed", stress.seed, "Random seed of the trajectories and the sample");
  stress_cmd
      ->add_option("--meshes", stress.meshes,
                   "monstree, sample, and sizes such as 1M or 20M (the monstree mesh subdivided)")
      ->delimiter(',');
  stress_cmd->add_option("--work-dir", stress.work_dir, "Where the subdivided meshes and their caches go");
  stress_cmd->add_option("--monstree", stress.monstree_path, "The shared MVE mesh");
  stress_cmd->add_option("--sample-triangles", stress.sample_triangles, "Faces of the sample")
      ->check(CLI::Range(std::uint64_t{2000}, std::uint64_t{50'000'000}));
  stress_cmd->add_option("--presets", stress.presets, "Presets to run: god-object, smooth, paper")->delimiter(',');
  stress_cmd->callback([&] { exit_code = run_stress_benchmark(stress); });

  ReliefBenchOptions relief;
  relief.scene = (std::filesystem::path(TANGIBLE_SHARED_DATA) / "monstree").string();
  CLI::App* relief_cmd = app.add_subcommand(
      "relief",
      "Each view's relief: tangible fraction, build time at the depth map's and the photo's size, the view's model");
  relief_cmd->option_defaults()->always_capture_default();
  relief_cmd->add_option("--scene", relief.scene, "MVE scene (with depth maps) or COLMAP model");
  relief_cmd->add_flag("!--no-full-size", relief.full_size, "Skip the build at the photo's own size");
  relief_cmd->add_flag("!--no-preprocess", relief.preprocess,
                       "Skip building each view's model with and without its relief");
  relief_cmd->callback([&] { exit_code = run_relief_benchmark(relief); });

  std::string a, b;
  CLI::App* c1 = app.add_subcommand("child-prep")->group("");
  c1->add_option("input", a)->required();
  c1->add_option("cache", b)->required();
  c1->callback([&] { exit_code = child_prep_one(a, b); });
  CLI::App* c2 = app.add_subcommand("child-load")->group("");
  c2->add_option("cache", a)->required();
  c2->callback([&] { exit_code = child_load_one(a); });
  CLI::App* c3 = app.add_subcommand("child-assimp")->group("");
  c3->add_option("input", a)->required();
  c3->callback([&] { exit_code = child_assimp_one(a); });

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and the like exit 0; a bad command line exits 2, as bad input does in every benchmark.
    return app.exit(e) == 0 ? 0 : 2;
  }
  return exit_code;
}
