// Preprocesses the mesh given on the command line with the installed tangible::core.
#include <cstdio>

#include "tangible/prep/haptic_model.h"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const auto model = tangible::load_haptic_model(argv[1], tangible::PrepOptions{});
  if (!model) return std::fprintf(stderr, "%s\n", model.error().message().c_str()), 2;
  std::printf("%u faces, %u edges, %u grid leaves\n", model->mesh.face_count(), model->mesh.edge_count(),
              model->grid.arrays().leaf_cells);
}
