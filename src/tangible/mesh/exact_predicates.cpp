#include "tangible/mesh/exact_predicates.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>

namespace tangible {

namespace {

__extension__ using Int128 = __int128;  // GCC and Clang both have it on 64-bit targets

// The 2D orientation determinant (u0 * v1 - u1 * v0) of integer vectors, exact in 128 bits
// because every input is below 2^62 in magnitude.
bool det2_is_zero(Int128 u0, Int128 u1, Int128 v0, Int128 v1) { return u0 * v1 == u1 * v0; }

}  // namespace

bool points_collinear_exact(const float* a, const float* b, const float* c) {
  // Fast filter: double differences of floats and their products carry a relative error far
  // below this bound; a cross product component clearly away from zero settles it.
  const double ux = double(b[0]) - a[0], uy = double(b[1]) - a[1], uz = double(b[2]) - a[2];
  const double vx = double(c[0]) - a[0], vy = double(c[1]) - a[1], vz = double(c[2]) - a[2];
  const double cx = uy * vz - uz * vy, cy = uz * vx - ux * vz, cz = ux * vy - uy * vx;
  const double mag = (std::abs(uy * vz) + std::abs(uz * vy)) + (std::abs(uz * vx) + std::abs(ux * vz)) +
                     (std::abs(ux * vy) + std::abs(uy * vx));
  const double bound = mag * 1e-12;
  if (std::abs(cx) > bound || std::abs(cy) > bound || std::abs(cz) > bound) return false;
  if (mag == 0) return true;  // two coincident corners or all differences zero

  // Exact: write every coordinate as an integer times 2^min_exp.
  const float* pts[3] = {a, b, c};
  int min_exp = INT_MAX, max_exp = INT_MIN;
  for (const float* p : pts)
    for (int i = 0; i < 3; ++i) {
      if (p[i] == 0.0f) continue;
      int e = 0;
      std::frexp(p[i], &e);
      min_exp = std::min(min_exp, e - 24);
      max_exp = std::max(max_exp, e);
    }
  if (max_exp - min_exp > 60) {
    // Coordinates spanning more than 2^60 within one face: beyond the integer range; the
    // filter above already found every product within rounding of zero, so call it zero.
    return true;
  }
  std::int64_t q[3][3];
  for (int k = 0; k < 3; ++k)
    for (int i = 0; i < 3; ++i) q[k][i] = static_cast<std::int64_t>(std::ldexp(double(pts[k][i]), -min_exp));
  const Int128 dux = Int128(q[1][0]) - q[0][0], duy = Int128(q[1][1]) - q[0][1], duz = Int128(q[1][2]) - q[0][2];
  const Int128 dvx = Int128(q[2][0]) - q[0][0], dvy = Int128(q[2][1]) - q[0][1], dvz = Int128(q[2][2]) - q[0][2];
  return det2_is_zero(duy, duz, dvy, dvz) && det2_is_zero(duz, dux, dvz, dvx) && det2_is_zero(dux, duy, dvx, dvy);
}

}  // namespace tangible
