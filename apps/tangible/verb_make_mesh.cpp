// `tangible make-mesh OUT.ply`: a mesh the project makes itself (a noisy subdivided sphere
// with seams of exact duplicate vertices, as reconstructions have), for the demo and tests.
#include <iostream>

#include <fmt/format.h>

#include "cli_common.h"
#include "tangible/io/mesh_file.h"
#include "tangible/mesh/generate.h"

namespace tangible::cli {

void register_make_mesh(CLI::App& app, int& exit_code) {
  struct Args {
    std::string output;
    std::uint32_t subdivisions = 7;
    float noise = 0.01f;
    double duplicates = 0.01;
    std::uint64_t seed = 1;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* verb = app.add_subcommand("make-mesh", "Write a noisy subdivided sphere with duplicate-vertex seams (binary PLY)");
  verb->add_option("OUT", args->output, "Output .ply")->required();
  verb->add_option("--subdivisions", args->subdivisions, "1-to-4 subdivisions of an icosahedron (20 x 4^N faces)")
      ->check(CLI::Range(0u, 10u));
  verb->add_option("--noise", args->noise, "Radial noise, relative")->check(CLI::Range(0.0f, 0.5f));
  verb->add_option("--duplicates", args->duplicates, "Fraction of vertices split into exact duplicates")
      ->check(CLI::Range(0.0, 1.0));
  verb->add_option("--seed", args->seed, "Random seed");
  verb->add_flag("--json", args->json, "Print one JSON object on stdout");
  verb->callback([args, &exit_code] {
    TriangleMesh mesh = make_noisy_sphere(args->subdivisions, args->noise, args->seed);
    const std::uint32_t duplicates = split_into_duplicates(mesh, args->duplicates, args->seed);
    Status written = write_ply(args->output, mesh);
    if (!written) {
      exit_code = fail(written.error());
      return;
    }
    if (args->json) {
      print_json({{"file", args->output},
                  {"vertices", mesh.vertex_count()},
                  {"faces", mesh.face_count()},
                  {"duplicate_vertices", duplicates}});
    } else {
      std::cerr << fmt::format("wrote {}: {} vertices ({} exact duplicates), {} faces\n", args->output,
                               mesh.vertex_count(), duplicates, mesh.face_count());
    }
  });
}

}  // namespace tangible::cli
