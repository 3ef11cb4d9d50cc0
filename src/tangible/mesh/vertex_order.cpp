#include "tangible/mesh/vertex_order.h"

#include <cstring>

#include "tangible/mesh/parallel_steps.h"

namespace tangible {

std::vector<std::uint32_t> order_vertices_by_first_use(TriangleMesh& mesh) {
  const std::uint32_t vertex_count = mesh.vertex_count();
  const std::size_t corner_count = mesh.faces.size();
  std::vector<std::uint32_t> new_from_old;
  assign_prefaulted(new_from_old, vertex_count, kInvalidId);
  std::vector<std::uint32_t> old_from_new;
  resize_prefaulted(old_from_new, vertex_count);
  // First use is a serial property: one pass over the corners (ids out of range are left to
  // the mesh's own checks and stay as they are).
  std::uint32_t next = 0;
  for (std::size_t i = 0; i < corner_count; ++i) {
    const std::uint32_t v = mesh.faces[i];
    if (v < vertex_count && new_from_old[v] == kInvalidId) {
      new_from_old[v] = next;
      old_from_new[next++] = v;
    }
  }
  for (std::uint32_t v = 0; v < vertex_count; ++v)
    if (new_from_old[v] == kInvalidId) {
      new_from_old[v] = next;
      old_from_new[next++] = v;
    }

  std::vector<float> positions;
  resize_prefaulted(positions, mesh.positions.size());
  parallel_blocks(vertex_count, 1u << 14, [&](std::uint32_t begin, std::uint32_t end) {
    for (std::uint32_t i = begin; i < end; ++i)
      std::memcpy(&positions[3 * std::size_t{i}], &mesh.positions[3 * std::size_t{old_from_new[i]}], 3 * sizeof(float));
  });
  mesh.positions = std::move(positions);
  const auto face_count = mesh.face_count();
  parallel_blocks(face_count, 1u << 12, [&](std::uint32_t begin, std::uint32_t end) {
    for (std::size_t i = 3 * std::size_t{begin}; i < 3 * std::size_t{end}; ++i)
      if (mesh.faces[i] < vertex_count) mesh.faces[i] = new_from_old[mesh.faces[i]];
  });
  return old_from_new;
}

}  // namespace tangible
