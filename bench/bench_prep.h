// The prep benchmark (issue: foundation, section 6) and its child-process entry points.
#pragma once

#include <string>
#include <vector>

namespace tangible::bench {

struct PrepBenchOptions {
  std::string base_mesh;                             // the real shared mesh
  std::vector<double> sizes_millions{1, 5, 10, 20};  // triangles, in millions
  std::string work_dir = "/tmp/tangible-bench";      // generated inputs (kept for reuse)
  int repetitions = 3;
  bool assimp = true;
  bool keep_files = true;
};

int run_prep_benchmark(const PrepBenchOptions& options);

// Each runs in a fresh process and prints one JSON line on stdout.
int child_prep_one(const std::string& input, const std::string& cache);
int child_load_one(const std::string& cache);
int child_assimp_one(const std::string& input);

}  // namespace tangible::bench
