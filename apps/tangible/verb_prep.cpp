// `tangible prep MESH [-o OUT.tgc]`: preprocess a mesh (Sec. 3.2) and write the cache.
#include <algorithm>
#include <chrono>
#include <iostream>

#include <fmt/format.h>

#include "cli_common.h"
#include "tangible/prep/cache.h"

namespace tangible::cli {
namespace {

struct PrepArgs {
  std::string input, output;
  double weld_eps = 0;
  std::uint32_t max_faces_per_cell = GridBuildOptions{}.max_faces_per_cell;
  std::uint32_t max_hole_edges = PrepOptions{}.max_hole_edges;
  bool orient = false, quiet = false, json = false;
};

// The preprocessed model, with its report (the cache write's seconds included).
struct PrepSummary {
  HapticModel model;
  std::string input, output;
};

// The steps the progress line counts: read, clean, (orient,) vertex order, topology, (holes,)
// grid, (write cache).
int prep_step_count(const PrepArgs& args) {
  return 5 + (args.orient ? 1 : 0) + (args.max_hole_edges > 0 ? 1 : 0) + (args.output.empty() ? 0 : 1);
}

// Preprocesses the mesh and writes the cache (-o); the progress line is gone on return.
Expected<PrepSummary> run_prep(const PrepArgs& args) {
  ProgressLine progress(!args.quiet, prep_step_count(args));
  PrepOptions options;
  options.clean.weld_eps = args.weld_eps;
  options.orient = args.orient;
  options.max_hole_edges = args.max_hole_edges;
  options.grid.max_faces_per_cell = args.max_faces_per_cell;
  options.on_step = [&progress](const std::string& step) { progress.step(step); };
  Expected<HapticModel> model = load_haptic_model(args.input, options);
  if (!model) return model.error();
  if (!args.output.empty()) {
    progress.step("write cache");
    const auto start = std::chrono::steady_clock::now();
    Status saved = save_cache(args.output, *model);
    model->report.seconds.emplace_back("write",
                                       std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    if (!saved) return saved.error();
  }
  return PrepSummary{std::move(*model), args.input, args.output};
}

// The report: one JSON object on stdout with --json, else three lines on stderr.
void print_prep(const PrepSummary& summary, bool json) {
  const HapticModel& model = summary.model;
  const PrepReport& r = model.report;
  if (json) {
    print_json(prep_report_json(r, model));
    return;
  }
  double total = 0;
  for (const auto& [step, s] : r.seconds) total += s;
  std::cerr << fmt::format(
      "{}: {} vertices, {} faces in; {} duplicate groups ({} duplicates), removed {} faces with duplicate "
      "vertices, {} zero-area, {} duplicate faces; closed {} holes with {} faces\n"
      "  {} vertices, {} faces, {} edges ({} boundary, {} non-manifold, {} inconsistent orientation)\n"
      "  grid {}x{}x{}, cell {:.4g}, at most {} faces per cell, {:.1f} MB; "
      "total {:.1f} MB ({:.0f} B/face); {:.2f} s\n",
      summary.input, r.clean.vertices_in, r.clean.faces_in, r.clean.duplicate_groups, r.clean.duplicate_vertices,
      r.clean.faces_removed_duplicate_vertices, r.clean.faces_removed_zero_area, r.clean.faces_removed_duplicate,
      r.clean.holes_filled, r.clean.faces_added_filling_holes, model.mesh.vertex_count(), model.mesh.face_count(),
      model.mesh.edge_count(), r.topology.boundary_edges, r.topology.nonmanifold_edges,
      r.topology.inconsistent_orientation_edges, r.grid.dims[0], r.grid.dims[1], r.grid.dims[2], r.grid.cell_size,
      r.grid.max_faces_per_cell, double(r.grid.bytes) / 1e6, double(r.bytes_total) / 1e6,
      double(r.bytes_total) / std::max(1u, model.mesh.face_count()), total);
  if (!summary.output.empty()) std::cerr << "  wrote " << summary.output << "\n";
}

}  // namespace

void register_prep(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<PrepArgs>();
  CLI::App* verb =
      app.add_subcommand("prep", "Preprocess a mesh (weld, clean, connectivity, normals, grid) and cache it");
  verb->footer("Example: tangible prep scene/surface-L3-clean.ply -o scene/surface-L3-clean.tgc");
  verb->add_option("MESH", args->input, "PLY or OBJ mesh")->required();
  verb->add_option("-o,--out", args->output, "Write the preprocessed model to this .tgc cache");
  verb->add_option("--weld-eps", args->weld_eps,
                   "Weld vertices closer than E x bounding-box diagonal (default 0: exact)")
      ->check(CLI::Range(0.0, 0.1));
  verb->add_option("--max-faces-per-cell", args->max_faces_per_cell, "Bound on faces per grid cell")
      ->check(CLI::Range(1u, 1u << 20));
  verb->add_option("--max-hole-edges", args->max_hole_edges,
                   "Close boundary loops of at most N edges (reconstruction holes); 0: close none")
      ->capture_default_str()
      ->check(CLI::Range(0u, 1u << 20));
  verb->add_flag("--orient", args->orient, "Make face orientation consistent per connected component");
  verb->add_flag("--quiet", args->quiet, "No progress line");
  verb->add_flag("--json", args->json, "Print the report as one JSON object on stdout");
  verb->callback([args, &exit_code] {
    exit_code = report(run_prep(*args), [&args](const PrepSummary& s) { print_prep(s, args->json); });
  });
}

}  // namespace tangible::cli
