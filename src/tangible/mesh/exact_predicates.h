// Exact geometric predicates on float coordinates, for decisions that must not depend on
// rounding (zero-area faces). Floats are turned into exact integers sharing one exponent.
#pragma once

namespace tangible {

// True when the three points (3 floats each) are collinear or coincident, decided exactly:
// (b - a) x (c - a) == 0 in exact arithmetic.
bool points_collinear_exact(const float* a, const float* b, const float* c);

}  // namespace tangible
