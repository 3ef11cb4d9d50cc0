// `tangible make-mesh OUT.ply`: a mesh the project makes itself (a noisy subdivided sphere
// with seams of exact duplicate vertices, as reconstructions have), for the demo and tests.
#include <filesystem>
#include <iostream>

#include <fmt/format.h>

#include "cli_common.h"
#include "tangible/io/mesh_file.h"
#include "tangible/mesh/generate.h"

namespace tangible::cli {
namespace {

struct MakeMeshArgs {
  std::string output;
  std::uint32_t subdivisions = 7;
  float noise = 0.01f;
  double duplicates = 0.01;
  std::uint64_t seed = 1;
  bool force = false, json = false;
};

struct MakeMeshSummary {
  std::string file;
  std::uint32_t vertices = 0, faces = 0, duplicate_vertices = 0;
};

// Makes the sphere, splits its seams into duplicates and writes it.
Expected<MakeMeshSummary> run_make_mesh(const MakeMeshArgs& args) {
  std::error_code ec;
  if (std::filesystem::exists(args.output, ec) && !args.force)
    return Error{args.output, {}, "already exists; choose another name or add --force to overwrite it"};
  if (Status writable = check_output_path(args.output, "OUT"); !writable) return writable.error();
  TriangleMesh mesh = make_noisy_sphere(args.subdivisions, args.noise, args.seed);
  const std::uint32_t duplicates = split_into_duplicates(mesh, args.duplicates, args.seed);
  if (Status written = write_ply(args.output, mesh); !written) return written.error();
  return MakeMeshSummary{args.output, mesh.vertex_count(), mesh.face_count(), duplicates};
}

void print_make_mesh(const MakeMeshSummary& s, bool json) {
  if (json) {
    print_json(
        {{"file", s.file}, {"vertices", s.vertices}, {"faces", s.faces}, {"duplicate_vertices", s.duplicate_vertices}});
  } else {
    std::cerr << fmt::format("wrote {}: {} vertices ({} exact duplicates), {} faces\n", s.file, s.vertices,
                             s.duplicate_vertices, s.faces);
  }
}

}  // namespace

void register_make_mesh(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<MakeMeshArgs>();
  CLI::App* verb =
      app.add_subcommand("make-mesh", "Write a noisy subdivided sphere with duplicate-vertex seams (binary PLY)");
  verb->footer("Example: tangible make-mesh sphere.ply --subdivisions 5");
  verb->add_option("OUT", args->output, "Output .ply")->required();
  verb->add_option("--subdivisions", args->subdivisions, "1-to-4 subdivisions of an icosahedron (20 x 4^N faces)")
      ->check(CLI::Range(0u, 10u));
  verb->add_option("--noise", args->noise, "Radial noise, relative")->check(CLI::Range(0.0f, 0.5f));
  verb->add_option("--duplicates", args->duplicates, "Fraction of vertices split into exact duplicates")
      ->check(CLI::Range(0.0, 1.0));
  verb->add_option("--seed", args->seed, "Random seed");
  verb->add_flag("--force", args->force, "Overwrite OUT if it exists");
  verb->add_flag("--json", args->json, "Print one JSON object on stdout");
  verb->callback([args, &exit_code] {
    exit_code = report(run_make_mesh(*args), [&args](const MakeMeshSummary& s) { print_make_mesh(s, args->json); });
  });
}

}  // namespace tangible::cli
