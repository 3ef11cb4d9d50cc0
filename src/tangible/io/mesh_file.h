// Reading and writing mesh files: PLY (ascii, binary little and big endian) and OBJ.
// Parsers take bytes so tests and fuzzers feed memory; read_* map the file and call them.
#pragma once

#include <cstddef>
#include <span>
#include <string>

#include "tangible/core/expected.h"
#include "tangible/mesh/triangle_mesh.h"

namespace tangible {

// `path` only names the source in error messages ("PATH: byte 1234: reason").
Expected<TriangleMesh> parse_ply(std::span<const std::byte> bytes, const std::string& path);
Expected<TriangleMesh> parse_obj(std::span<const std::byte> bytes, const std::string& path);

Expected<TriangleMesh> read_ply(const std::string& path);
Expected<TriangleMesh> read_obj(const std::string& path);
// By content: "ply\n" magic means PLY; otherwise by the extension .obj; otherwise an error.
Expected<TriangleMesh> read_mesh(const std::string& path);

// Binary little-endian PLY (float x y z, list uchar uint vertex_indices), written atomically.
Status write_ply(const std::string& path, const TriangleMesh& mesh);

}  // namespace tangible
