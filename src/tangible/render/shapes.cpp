#include "tangible/render/shapes.h"

#include <cmath>
#include <numbers>

namespace tangible {

ShapeMesh make_unit_sphere(std::uint32_t rings, std::uint32_t segments) {
  ShapeMesh m;
  for (std::uint32_t r = 0; r <= rings; ++r) {
    const double theta = std::numbers::pi * r / rings;
    for (std::uint32_t s = 0; s <= segments; ++s) {
      const double phi = 2 * std::numbers::pi * s / segments;
      const float p[3] = {static_cast<float>(std::sin(theta) * std::cos(phi)),
                          static_cast<float>(std::sin(theta) * std::sin(phi)), static_cast<float>(std::cos(theta))};
      m.positions.insert(m.positions.end(), p, p + 3);
      m.normals.insert(m.normals.end(), p, p + 3);
    }
  }
  const std::uint32_t row = segments + 1;
  for (std::uint32_t r = 0; r < rings; ++r) {
    for (std::uint32_t s = 0; s < segments; ++s) {
      const std::uint32_t a = r * row + s, b = a + row;
      m.faces.insert(m.faces.end(), {a, b, a + 1, a + 1, b, b + 1});
    }
  }
  return m;
}

ShapeMesh make_unit_cylinder(std::uint32_t segments) {
  ShapeMesh m;
  auto add = [&m](float x, float y, float z, float nx, float ny, float nz) {
    m.positions.insert(m.positions.end(), {x, y, z});
    m.normals.insert(m.normals.end(), {nx, ny, nz});
    return static_cast<std::uint32_t>(m.positions.size() / 3 - 1);
  };
  const std::uint32_t bottom_center = add(0, 0, 0, 0, 0, -1), top_center = add(0, 0, 1, 0, 0, 1);
  for (std::uint32_t s = 0; s < segments; ++s) {
    const double a0 = 2 * std::numbers::pi * s / segments, a1 = 2 * std::numbers::pi * (s + 1) / segments;
    const auto c0 = static_cast<float>(std::cos(a0)), s0 = static_cast<float>(std::sin(a0));
    const auto c1 = static_cast<float>(std::cos(a1)), s1 = static_cast<float>(std::sin(a1));
    const std::uint32_t b0 = add(c0, s0, 0, c0, s0, 0), b1 = add(c1, s1, 0, c1, s1, 0);
    const std::uint32_t t0 = add(c0, s0, 1, c0, s0, 0), t1 = add(c1, s1, 1, c1, s1, 0);
    m.faces.insert(m.faces.end(), {b0, b1, t1, b0, t1, t0});
    const std::uint32_t cb0 = add(c0, s0, 0, 0, 0, -1), cb1 = add(c1, s1, 0, 0, 0, -1);
    const std::uint32_t ct0 = add(c0, s0, 1, 0, 0, 1), ct1 = add(c1, s1, 1, 0, 0, 1);
    m.faces.insert(m.faces.end(), {bottom_center, cb1, cb0, top_center, ct0, ct1});
  }
  return m;
}

}  // namespace tangible
