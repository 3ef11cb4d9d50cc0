// Mesh files from a path: map the file, hand its bytes to the parser, pick the format by content.
#include "tangible/io/mesh_file.h"

#include <algorithm>
#include <cctype>
#include <cstring>

#include "tangible/core/file_io.h"

namespace tangible {

Expected<TriangleMesh> read_ply(const std::string& path) {
  auto file = MappedFile::open(path);
  if (!file) return file.error();
  return parse_ply(file->bytes(), path);
}

Expected<TriangleMesh> read_obj(const std::string& path) {
  auto file = MappedFile::open(path);
  if (!file) return file.error();
  return parse_obj(file->bytes(), path);
}

Expected<TriangleMesh> read_mesh(const std::string& path) {
  auto file = MappedFile::open(path);
  if (!file) return file.error();
  const std::span<const std::byte> bytes = file->bytes();
  const auto* text = reinterpret_cast<const char*>(bytes.data());
  const bool ply_magic = (bytes.size() >= 4 && std::memcmp(text, "ply\n", 4) == 0) ||
                         (bytes.size() >= 5 && std::memcmp(text, "ply\r\n", 5) == 0);
  if (ply_magic) return parse_ply(bytes, path);
  std::string extension = path.size() >= 4 ? path.substr(path.size() - 4) : std::string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (extension == ".obj") return parse_obj(bytes, path);
  return Error{path, {}, "unknown mesh format: the file does not begin with \"ply\" and its name does not end in .obj"};
}

}  // namespace tangible
