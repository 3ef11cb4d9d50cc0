// One face per small cube of space near the surface: a start for tracking at a point in one
// hash probe, where a grid leaf holds tens of faces that would all have to be read to choose.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "tangible/core/types.h"

namespace tangible {

// Cubes of cell_size over the box of the referenced vertices, from half a cube below it; a cube
// is kept when some face's centroid lies in it, with the face whose centroid is nearest the
// cube's centre (ties to the smaller id), so the result does not depend on the face order. Open addressing, power-of-two
// capacity, load factor <= 0.5; 16 bytes a slot (figures for the benchmark meshes in
// docs/benchmarks.md).
class SurfaceCells {
 public:
  SurfaceCells() = default;
  // `positions` (3 floats per vertex) and `faces` (3 vertex ids each). A cell_size that is not
  // positive and finite, or no face, gives an empty index (face_near answers kInvalidId).
  // Cubes per axis stay below 2^21: the size grows by doubling where the box needs it.
  SurfaceCells(std::span<const float> positions, std::span<const std::uint32_t> faces, float cell_size);

  // The face kept for the cube that holds p; kInvalidId for an empty cube, a point outside the
  // box or one that is not finite. One hash probe (and linear probing after it); no allocation.
  FaceId face_near(const Vec3f& p) const noexcept;

  float cell_size() const { return cell_size_; }
  std::size_t cubes() const { return cubes_; }
  std::size_t bytes() const { return slots_.size() * sizeof(Slot); }

 private:
  struct Slot {
    std::uint64_t key;  // ix | iy << 21 | iz << 42; kEmpty when free
    FaceId face;
    float centre_distance2;  // of the face's centroid to the cube's centre (the build's choice)
  };
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};
  // The key of p's cube (and its centre, when asked); false outside the cubes or for NaN.
  bool key_of(const Vec3f& p, std::uint64_t& key, Vec3f* centre = nullptr) const noexcept;
  void insert(std::uint64_t key, FaceId face, float distance2);
  void grow();  // doubles the table

  std::vector<Slot> slots_;
  std::size_t cubes_ = 0;
  std::array<double, 3> origin_{};
  float cell_size_ = 0;
  std::array<std::uint32_t, 3> dims_{};
};

}  // namespace tangible
