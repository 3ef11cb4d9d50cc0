// tangible-bench: the benchmarks that print the tables of docs/benchmarks.md.
#include <filesystem>
#include <iostream>

#include <CLI/CLI.hpp>

#include "bench_collide.h"
#include "bench_prep.h"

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
  CLI::App* collide_cmd = app.add_subcommand("collide", "Per-tick collision cost: hybrid vs brute force, Embree, grid scan");
  collide_cmd->add_option("--base", collide.base_mesh, "Real mesh to subdivide");
  collide_cmd->add_option("--sizes", collide.sizes_millions, "Triangle counts in millions")->delimiter(',');
  collide_cmd->add_option("--work-dir", collide.work_dir, "Where the generated inputs and caches go");
  collide_cmd->add_option("--out-dir", collide.out_dir, "Where collide.dat and collide.png go");
  collide_cmd->add_option("--ticks", collide.ticks_back_to_back, "Ticks per trajectory, back to back");
  collide_cmd->add_option("--paced-ticks", collide.ticks_paced, "Ticks per trajectory, paced at 1 kHz");
  collide_cmd->add_flag("!--no-paced", collide.paced, "Skip the paced runs");
  collide_cmd->add_flag("!--no-plot", collide.plot, "Skip the gnuplot PNG");
  collide_cmd->callback([&] { exit_code = run_collide_benchmark(collide); });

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

  CLI11_PARSE(app, argc, argv);
  return exit_code;
}
