// `tangible prep MESH [-o OUT.tgc]`: preprocess a mesh (Sec. 3.2) and write the cache.
#include <iostream>

#include <fmt/format.h>

#include "cli_common.h"
#include "tangible/prep/cache.h"

namespace tangible::cli {

void register_prep(CLI::App& app, int& exit_code) {
  struct Args {
    std::string input, output;
    double weld_eps = 0;
    std::uint32_t max_faces_per_cell = GridBuildOptions{}.max_faces_per_cell;
    std::uint32_t max_hole_edges = PrepOptions{}.max_hole_edges;
    bool orient = false, quiet = false, json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* verb = app.add_subcommand("prep", "Preprocess a mesh (weld, clean, connectivity, normals, grid) and cache it");
  verb->add_option("MESH", args->input, "PLY or OBJ mesh")->required();
  verb->add_option("-o,--output", args->output, "Write the preprocessed model to this .tgc cache");
  verb->add_option("--weld-eps", args->weld_eps, "Weld vertices closer than E x bounding-box diagonal (default 0: exact)")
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
    // read, clean, (orient,) vertex order, topology, (holes,) grid, surface cells, (write cache)
    ProgressLine progress(!args->quiet, 6 + (args->orient ? 1 : 0) + (args->max_hole_edges > 0 ? 1 : 0) +
                                            (args->output.empty() ? 0 : 1));
    PrepOptions options;
    options.clean.weld_eps = args->weld_eps;
    options.orient = args->orient;
    options.max_hole_edges = args->max_hole_edges;
    options.grid.max_faces_per_cell = args->max_faces_per_cell;
    options.on_step = [&progress](const std::string& step) { progress.step(step); };
    Expected<HapticModel> model = load_haptic_model(args->input, options);
    if (!model) {
      progress.done();
      exit_code = fail(model.error());
      return;
    }
    if (!args->output.empty()) {
      progress.step("write cache");
      const auto start = std::chrono::steady_clock::now();
      Status saved = save_cache(args->output, *model);
      model->report.seconds.emplace_back("write", std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      if (!saved) {
        progress.done();
        exit_code = fail(saved.error());
        return;
      }
    }
    progress.done();
    const PrepReport& r = model->report;
    if (args->json) {
      print_json(prep_report_json(r, *model));
    } else {
      double total = 0;
      for (const auto& [step, s] : r.seconds) total += s;
      std::cerr << fmt::format(
          "{}: {} vertices, {} faces in; {} duplicate groups ({} duplicates), removed {} faces with duplicate "
          "vertices, {} zero-area, {} duplicate faces; closed {} holes with {} faces\n"
          "  {} vertices, {} faces, {} edges ({} boundary, {} non-manifold, {} inconsistent orientation)\n"
          "  grid {}x{}x{}, cell {:.4g}, at most {} faces per cell, {:.1f} MB; surface cells {} cubes of {:.4g}, "
          "{:.1f} MB; total {:.1f} MB ({:.0f} B/face); {:.2f} s\n",
          args->input, r.clean.vertices_in, r.clean.faces_in, r.clean.duplicate_groups, r.clean.duplicate_vertices,
          r.clean.faces_removed_duplicate_vertices, r.clean.faces_removed_zero_area, r.clean.faces_removed_duplicate,
          r.clean.holes_filled, r.clean.faces_added_filling_holes, model->mesh.vertex_count(), model->mesh.face_count(), model->mesh.edge_count(), r.topology.boundary_edges,
          r.topology.nonmanifold_edges, r.topology.inconsistent_orientation_edges, r.grid.dims[0], r.grid.dims[1],
          r.grid.dims[2], r.grid.cell_size, r.grid.max_faces_per_cell, double(r.grid.bytes) / 1e6,
          model->surface_cells.cubes(), model->surface_cells.cell_size(), double(r.surface_cells_bytes) / 1e6,
          double(r.bytes_total) / 1e6, double(r.bytes_total) / std::max(1u, model->mesh.face_count()), total);
      if (!args->output.empty()) std::cerr << "  wrote " << args->output << "\n";
    }
  });
}

}  // namespace tangible::cli
