// One face per small cube of space near the surface: a start for tracking at a point in one
// hash probe, where a grid leaf holds tens of faces that would all have to be read to choose.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <type_traits>

#include "tangible/core/types.h"

namespace tangible {

struct SurfaceCellSlot {
  std::uint64_t key;  // ix | iy << 21 | iz << 42; kEmptySurfaceCell when free
  FaceId face;
  float centre_distance2;  // of the face's centroid to the cube's centre (the build's choice)
};
static_assert(sizeof(SurfaceCellSlot) == 16 && std::is_trivially_copyable_v<SurfaceCellSlot>,
              "slots are written to the cache as they lie in memory");
inline constexpr std::uint64_t kEmptySurfaceCell = ~std::uint64_t{0};
inline constexpr std::uint32_t kMaxSurfaceCubesPerAxis = 1u << 21;
// The cubes' edge in median edge lengths that preprocessing builds and the detector's foot seed
// asks for by default: two edges hold about ten centroids, so nearly every cube on the surface
// keeps a face and the face kept lies within a cube of the point asked.
inline constexpr float kSurfaceCellEdges = 2.0f;

// Cubes of cell_size over the box of the referenced vertices, from half a cube below it; a cube
// is kept when some face's centroid lies in it, with the face whose centroid is nearest the
// cube's centre (ties to the smaller id), so the result does not depend on the face order.
// Open addressing, power-of-two capacity, load factor <= 0.5; 16 bytes a slot. Built in
// parallel (runs of faces, then their cubes merged in run order: the same bytes for any number
// of threads), in preprocessing, and kept in the .tgc cache, so that a detector takes it over
// (a copy of two pointers) instead of building it
// (docs/experiments/2026-12-surface-cells-in-parallel.md).
class SurfaceCells {
 public:
  struct Arrays {
    std::span<const SurfaceCellSlot> slots;  // empty, or a power of two with free slots left
    std::array<double, 3> origin{};
    float cell_size = 0;                  // the cubes' edge (asked_cell_size, doubled where the box needed it)
    float asked_cell_size = 0;            // what the build was asked for: a detector compares its own wish with it
    std::array<std::uint32_t, 3> dims{};  // each below kMaxSurfaceCubesPerAxis
    std::uint64_t cubes = 0;              // slots in use

    // f(name, span) for the one array (as the mesh's and the grid's for_each_array).
    template <typename F>
    void for_each_array(F&& f) const {
      f("surface_cell_slots", slots);
    }
    template <typename F>
    void for_each_array(F&& f) {
      f("surface_cell_slots", slots);
    }
  };

  SurfaceCells() = default;
  // `positions` (3 floats per vertex) and `faces` (3 vertex ids each). A cell_size that is not
  // positive and finite, or no face, gives an empty index (face_near answers kInvalidId).
  // Cubes per axis stay below 2^21: the size grows by doubling where the box needs it.
  SurfaceCells(std::span<const float> positions, std::span<const std::uint32_t> faces, float cell_size);
  // Over arrays kept alive by `owner` (a mapped cache), checked by whoever made them (load_cache).
  SurfaceCells(const Arrays& arrays, std::shared_ptr<const void> owner) : a_(arrays), owner_(std::move(owner)) {}

  // The face kept for the cube that holds p; kInvalidId for an empty cube, a point outside the
  // box or one that is not finite. One hash probe (and linear probing after it); no allocation.
  FaceId face_near(const Vec3f& p) const noexcept;
  // face_near for each point (at most kMaxBatch; kInvalidId beyond), with every point's home
  // slot fetched before the first is probed: the probes wait on memory together, about one
  // latency for all where one after the other would wait on each. No allocation.
  static constexpr std::size_t kMaxBatch = 8;
  void faces_near(std::span<const Vec3f> points, std::span<FaceId> faces) const noexcept;

  const Arrays& arrays() const { return a_; }
  bool empty() const { return a_.slots.empty(); }
  float cell_size() const { return a_.cell_size; }
  std::size_t cubes() const { return a_.cubes; }
  std::size_t bytes() const { return a_.slots.size_bytes(); }

 private:
  Arrays a_;
  std::shared_ptr<const void> owner_;
};

}  // namespace tangible
