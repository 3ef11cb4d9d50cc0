// Helpers shared by the tests: the shared real data, temporary folders, small fixture meshes.
#pragma once

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "tangible/mesh/triangle_mesh.h"

namespace tangible::test {

// ../shared/data, as configured by CMake.
std::filesystem::path shared_data();

// Skips the current test with a visible message when ../shared/data/PATH is absent.
#define TANGIBLE_REQUIRE_SHARED(relative_path)                                                      \
  do {                                                                                              \
    if (!std::filesystem::exists(::tangible::test::shared_data() / (relative_path)))                \
      GTEST_SKIP() << "shared data absent: " << (::tangible::test::shared_data() / (relative_path)) \
                   << " (tests on the real reconstruction need ../shared beside the checkout)";     \
  } while (0)

// A fresh empty folder under the system temp dir, removed when the object dies.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

void write_text_file(const std::string& path, const std::string& text);
std::string read_text_file(const std::string& path);

// A shell command's exit code (-1 when it did not exit normally), its stdout, and its stderr
// (sent to `err_path`, then read back).
struct CommandResult {
  int exit_code = -1;
  std::string out, err;
};
CommandResult run_command(const std::string& command, const std::string& err_path);

}  // namespace tangible::test
