#include "tangible/collision/pop_through_oracle.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace tangible {

const char* to_string(PopThrough verdict) {
  switch (verdict) {
    case PopThrough::kNone: return "none";
    case PopThrough::kCrossedWithoutContact: return "crossed_without_contact";
    case PopThrough::kProxyOnFarSide: return "proxy_on_far_side";
    case PopThrough::kPathThroughSurface: return "path_through_surface";
  }
  return "none";
}

namespace {

// ---- Exact orientation for float inputs -------------------------------------------------
// orient(a, b, c, d) = sign of det[b - a, c - a, d - a], positive when d lies on the side
// (b - a) x (c - a) points to. A filtered double evaluation (error bound after Shewchuk 1997,
// "Adaptive Precision Floating-Point Arithmetic and Fast Robust Geometric Predicates", with
// margin), else the exact sign of the 4x4 form det[[a 1] [b 1] [c 1] [d 1]] = -det3: its 24
// terms are products of three floats, each exact as a two-double sum (fma), summed exactly
// as a floating-point expansion.

void two_sum(double a, double b, double& s, double& e) {
  s = a + b;
  const double bv = s - a;
  const double av = s - bv;
  e = (a - av) + (b - bv);
}

struct Permutation {
  std::array<int, 4> p;
  int sign;
};

constexpr std::array<Permutation, 24> make_permutations() {
  std::array<Permutation, 24> out{};
  int n = 0;
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b)
      for (int c = 0; c < 4; ++c)
        for (int d = 0; d < 4; ++d) {
          if (a == b || a == c || a == d || b == c || b == d || c == d) continue;
          const std::array<int, 4> p{a, b, c, d};
          int inversions = 0;
          for (int i = 0; i < 4; ++i)
            for (int j = i + 1; j < 4; ++j)
              if (p[i] > p[j]) ++inversions;
          out[static_cast<std::size_t>(n++)] = {p, inversions % 2 == 0 ? 1 : -1};
        }
  return out;
}
constexpr std::array<Permutation, 24> kPermutations = make_permutations();

int exact_orient_sign(const Vec3f& a, const Vec3f& b, const Vec3f& c, const Vec3f& d) {
  const Vec3f* rows[4] = {&a, &b, &c, &d};
  double expansion[48];
  int n = 0;
  for (const Permutation& perm : kPermutations) {
    double factors[3];
    int k = 0;
    for (int i = 0; i < 4; ++i)
      if (perm.p[static_cast<std::size_t>(i)] != 3)
        factors[k++] = static_cast<double>((*rows[i])[perm.p[static_cast<std::size_t>(i)]]);
    const double p2 = factors[0] * factors[1];  // 48 significant bits: exact
    const double hi = p2 * factors[2];
    const double lo = std::fma(p2, factors[2], -hi);
    for (const double term : {perm.sign * hi, perm.sign * lo}) {
      if (term == 0) continue;
      // Grow-Expansion with zero elimination (Shewchuk 1997, Fig. 7).
      double q = term;
      int m = 0;
      for (int i = 0; i < n; ++i) {
        double s, e;
        two_sum(q, expansion[i], s, e);
        if (e != 0) expansion[m++] = e;
        q = s;
      }
      if (q != 0) expansion[m++] = q;
      n = m;
    }
  }
  if (n == 0) return 0;
  return expansion[n - 1] > 0 ? -1 : 1;  // det3 = -det4
}

int orient(const Vec3f& a, const Vec3f& b, const Vec3f& c, const Vec3f& d, double* value = nullptr) {
  const double bax = double(b.x()) - a.x(), bay = double(b.y()) - a.y(), baz = double(b.z()) - a.z();
  const double cax = double(c.x()) - a.x(), cay = double(c.y()) - a.y(), caz = double(c.z()) - a.z();
  const double dax = double(d.x()) - a.x(), day = double(d.y()) - a.y(), daz = double(d.z()) - a.z();
  const double m1 = cay * daz - caz * day, m2 = caz * dax - cax * daz, m3 = cax * day - cay * dax;
  const double det = bax * m1 + bay * m2 + baz * m3;
  if (value != nullptr) *value = det;
  const double permanent = std::abs(bax) * (std::abs(cay * daz) + std::abs(caz * day)) +
                           std::abs(bay) * (std::abs(caz * dax) + std::abs(cax * daz)) +
                           std::abs(baz) * (std::abs(cax * day) + std::abs(cay * dax));
  const double bound = 1e-15 * permanent;  // Shewchuk's orient3d bound A is 7.8e-16
  if (det > bound) return 1;
  if (-det > bound) return -1;
  if (permanent == 0) return 0;  // a zero factor in every term: exactly zero
  return exact_orient_sign(a, b, c, d);
}

enum class Crossing { kNone, kFront, kBack };

// Exact classification of segment p -> q against triangle (a, b, c); `t` approximate.
Crossing classify(const Vec3f& p, const Vec3f& q, const Vec3f& a, const Vec3f& b, const Vec3f& c, double& t) {
  double vp = 0, vq = 0;
  const int sp = orient(a, b, c, p, &vp);
  const int sq = orient(a, b, c, q, &vq);
  Crossing kind;
  if (sp >= 0 && sq <= 0 && (sp != 0 || sq != 0))
    kind = Crossing::kFront;
  else if (sp <= 0 && sq >= 0 && (sp != 0 || sq != 0))
    kind = Crossing::kBack;
  else
    return Crossing::kNone;
  const int g0 = orient(p, q, a, b), g1 = orient(p, q, b, c), g2 = orient(p, q, c, a);
  const bool pierces = (g0 >= 0 && g1 >= 0 && g2 >= 0) || (g0 <= 0 && g1 <= 0 && g2 <= 0);
  if (!pierces) return Crossing::kNone;
  t = vp != vq ? std::clamp(vp / (vp - vq), 0.0, 1.0) : 0.0;
  return kind;
}

// Distance from p to the closed triangle: the plane distance when the foot is inside,
// else the nearest of the three edges.
double point_segment_distance(const Vec3d& p, const Vec3d& a, const Vec3d& b) {
  const Vec3d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

double point_triangle_distance(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c) {
  const Vec3d n = (b - a).cross(c - a);
  const double n2 = n.squaredNorm();
  if (n2 > 0) {
    const double s0 = (b - a).cross(p - a).dot(n), s1 = (c - b).cross(p - b).dot(n), s2 = (a - c).cross(p - c).dot(n);
    if (s0 >= 0 && s1 >= 0 && s2 >= 0) return std::abs((p - a).dot(n)) / std::sqrt(n2);
  }
  return std::min({point_segment_distance(p, a, b), point_segment_distance(p, b, c), point_segment_distance(p, c, a)});
}

// Slab test of segment p + t (q - p), t in [0, 1], against a box grown by `pad`.
bool segment_hits_box(const Vec3d& p, const Vec3d& d, const float* lo, const float* hi, double pad) {
  double t0 = 0, t1 = 1;
  for (int i = 0; i < 3; ++i) {
    const double l = lo[i] - pad, h = hi[i] + pad;
    if (d[i] == 0) {
      if (p[i] < l || p[i] > h) return false;
      continue;
    }
    double ta = (l - p[i]) / d[i], tb = (h - p[i]) / d[i];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

bool point_near_box(const Vec3d& p, const float* lo, const float* hi, double pad) {
  for (int i = 0; i < 3; ++i)
    if (p[i] < lo[i] - pad || p[i] > hi[i] + pad) return false;
  return true;
}

}  // namespace

PopThroughOracle::PopThroughOracle(std::span<const float> positions, std::span<const std::uint32_t> faces,
                                   double tolerance)
    : positions_(positions.begin(), positions.end()), faces_(faces.begin(), faces.end()) {
  build();
  tolerance_ = tolerance > 0 ? tolerance : 1e-6 * std::max(diagonal_, 1e-30);
}

PopThroughOracle::PopThroughOracle(const HapticMesh& mesh, double tolerance)
    : PopThroughOracle(mesh.arrays().positions, mesh.arrays().faces, tolerance) {}

Vec3f PopThroughOracle::corner(std::uint32_t f, int i) const {
  const std::uint32_t v = faces_[3 * f + static_cast<std::uint32_t>(i)];
  return {positions_[3 * v], positions_[3 * v + 1], positions_[3 * v + 2]};
}

void PopThroughOracle::build() {
  const std::uint32_t nf = face_count();
  unit_normals_.assign(3 * static_cast<std::size_t>(nf), 0.0);
  std::vector<std::array<float, 6>> boxes(nf);
  std::vector<std::array<float, 3>> centers(nf);
  Vec3d lo_all = Vec3d::Constant(std::numeric_limits<double>::infinity()), hi_all = -lo_all;
  for (std::uint32_t f = 0; f < nf; ++f) {
    const Vec3f a = corner(f, 0), b = corner(f, 1), c = corner(f, 2);
    const Vec3d ad = a.cast<double>();
    const Vec3d n = (b.cast<double>() - ad).cross(c.cast<double>() - ad);
    if (n.squaredNorm() > 0) {
      const Vec3d u = n.normalized();
      for (int i = 0; i < 3; ++i) unit_normals_[3 * f + static_cast<std::uint32_t>(i)] = u[i];
    }
    for (int i = 0; i < 3; ++i) {
      boxes[f][static_cast<std::size_t>(i)] = std::min({a[i], b[i], c[i]});
      boxes[f][static_cast<std::size_t>(i) + 3] = std::max({a[i], b[i], c[i]});
      centers[f][static_cast<std::size_t>(i)] =
          0.5f * (boxes[f][static_cast<std::size_t>(i)] + boxes[f][static_cast<std::size_t>(i) + 3]);
      lo_all[i] = std::min(lo_all[i], static_cast<double>(boxes[f][static_cast<std::size_t>(i)]));
      hi_all[i] = std::max(hi_all[i], static_cast<double>(boxes[f][static_cast<std::size_t>(i) + 3]));
    }
  }
  diagonal_ = nf > 0 ? (hi_all - lo_all).norm() : 0.0;
  order_.resize(nf);
  for (std::uint32_t f = 0; f < nf; ++f) order_[f] = f;
  nodes_.clear();
  if (nf == 0) return;
  nodes_.reserve(2 * static_cast<std::size_t>(nf / 2 + 1));
  struct Task {
    std::uint32_t node, begin, end;
  };
  std::vector<Task> tasks;
  nodes_.push_back({});
  tasks.push_back({0, 0, nf});
  while (!tasks.empty()) {
    const Task task = tasks.back();
    tasks.pop_back();
    Node node{};
    float clo[3], chi[3];
    for (int i = 0; i < 3; ++i) {
      node.lo[i] = clo[i] = std::numeric_limits<float>::infinity();
      node.hi[i] = chi[i] = -std::numeric_limits<float>::infinity();
    }
    for (std::uint32_t k = task.begin; k < task.end; ++k) {
      const std::uint32_t f = order_[k];
      for (int i = 0; i < 3; ++i) {
        node.lo[i] = std::min(node.lo[i], boxes[f][static_cast<std::size_t>(i)]);
        node.hi[i] = std::max(node.hi[i], boxes[f][static_cast<std::size_t>(i) + 3]);
        clo[i] = std::min(clo[i], centers[f][static_cast<std::size_t>(i)]);
        chi[i] = std::max(chi[i], centers[f][static_cast<std::size_t>(i)]);
      }
    }
    const std::uint32_t count = task.end - task.begin;
    if (count <= 4) {
      node.first = task.begin;
      node.count = count;
      nodes_[task.node] = node;
      continue;
    }
    int axis = 0;
    for (int i = 1; i < 3; ++i)
      if (chi[i] - clo[i] > chi[axis] - clo[axis]) axis = i;
    const std::uint32_t mid = task.begin + count / 2;
    std::nth_element(order_.begin() + task.begin, order_.begin() + mid, order_.begin() + task.end,
                     [&](std::uint32_t x, std::uint32_t y) {
                       const float cx = centers[x][static_cast<std::size_t>(axis)],
                                   cy = centers[y][static_cast<std::size_t>(axis)];
                       return cx != cy ? cx < cy : x < y;
                     });
    node.first = static_cast<std::uint32_t>(nodes_.size());
    node.count = 0;
    nodes_[task.node] = node;
    nodes_.push_back({});
    nodes_.push_back({});
    tasks.push_back({node.first, task.begin, mid});
    tasks.push_back({node.first + 1, mid, task.end});
  }
}

template <typename BoxTest, typename Visit>
void PopThroughOracle::traverse(BoxTest&& box_test, Visit&& visit) const {
  if (nodes_.empty()) return;
  std::uint32_t stack[96];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (!box_test(node.lo, node.hi)) continue;
    if (node.count > 0) {
      for (std::uint32_t k = 0; k < node.count; ++k) visit(order_[node.first + k]);
    } else if (top + 2 <= 96) {
      stack[top++] = node.first;
      stack[top++] = node.first + 1;
    }
  }
}

template <typename Accept>
FaceId PopThroughOracle::first_crossing(const Vec3f& p, const Vec3f& q, Accept&& accept, double* t_out) const {
  const Vec3d pd = p.cast<double>(), dd = q.cast<double>() - pd;
  FaceId best = kInvalidId;
  double best_t = std::numeric_limits<double>::infinity();
  traverse([&](const float* lo, const float* hi) { return segment_hits_box(pd, dd, lo, hi, tolerance_); },
           [&](std::uint32_t f) {
             double t = 0;
             if (classify(p, q, corner(f, 0), corner(f, 1), corner(f, 2), t) != Crossing::kFront || !accept(f)) return;
             if (t < best_t || (t == best_t && f < best)) {
               best_t = t;
               best = f;
             }
           });
  if (t_out != nullptr) *t_out = best_t;
  return best;
}

FaceId PopThroughOracle::first_front_crossing(const Vec3f& p, const Vec3f& q, double* t_out) const {
  return first_crossing(
      p, q, [](std::uint32_t) { return true; }, t_out);
}

FaceId PopThroughOracle::path_crossing(const Vec3f& p, const Vec3f& q) const {
  const Vec3d qd = q.cast<double>();
  const double behind = path_tolerance();
  return first_crossing(
      p, q, [&](std::uint32_t f) { return (qd - corner(f, 0).cast<double>()).dot(unit_normal(f)) < -behind; });
}

PopThroughCheck PopThroughOracle::check_path(const Vec3f& last_proxy, const Vec3f& hip, bool contact_reported,
                                             const Vec3f& proxy) const {
  if (!last_proxy.allFinite() || !hip.allFinite() || !proxy.allFinite() || face_count() == 0) return {};
  FaceId f = path_crossing(last_proxy, proxy);
  if (f == kInvalidId && !contact_reported) f = path_crossing(last_proxy, hip);
  if (f == kInvalidId) return {};
  return {PopThrough::kPathThroughSurface, f};
}

std::uint32_t PopThroughOracle::count_front_crossings(const Vec3f& p, const Vec3f& q) const {
  const Vec3d pd = p.cast<double>(), dd = q.cast<double>() - pd;
  std::uint32_t n = 0;
  traverse([&](const float* lo, const float* hi) { return segment_hits_box(pd, dd, lo, hi, tolerance_); },
           [&](std::uint32_t f) {
             double t = 0;
             if (classify(p, q, corner(f, 0), corner(f, 1), corner(f, 2), t) == Crossing::kFront) ++n;
           });
  return n;
}

PopThroughCheck PopThroughOracle::check(const Vec3f& last_proxy, const Vec3f& hip, bool contact_reported,
                                        const Vec3f& proxy) const {
  PopThroughCheck out;
  if (!last_proxy.allFinite() || !hip.allFinite() || !proxy.allFinite() || face_count() == 0) return out;
  if (!contact_reported) {
    const FaceId f = first_front_crossing(last_proxy, hip);
    if (f != kInvalidId) out = {PopThrough::kCrossedWithoutContact, f};
    return out;
  }

  // S: the surface the last proxy was on.
  constexpr int kMaxFaces = 64;
  std::uint32_t surface[kMaxFaces];
  int ns = faces_near(last_proxy.cast<double>(), surface, kMaxFaces);
  if (ns == 0) {
    const FaceId f = first_front_crossing(last_proxy, proxy);
    if (f == kInvalidId) return out;
    surface[ns++] = f;
  }

  const Vec3d b = proxy.cast<double>();
  const Vec3d spring = b - hip.cast<double>();
  for (int i = 0; i < ns; ++i) {
    const std::uint32_t f = surface[i];
    const Vec3d n = unit_normal(f);
    if (!((b - corner(f, 0).cast<double>()).dot(n) < -tolerance_)) return out;  // not behind this plane
    if (!(spring.dot(n) < 0)) return out;  // the force pushes out of this face's side
  }
  std::uint32_t at_proxy[kMaxFaces];
  const int ng = faces_near(b, at_proxy, kMaxFaces);
  for (int i = 0; i < ng; ++i)
    for (int k = 0; k < ns; ++k)
      if (!(unit_normal(at_proxy[i]).dot(unit_normal(surface[k])) < -0.5)) return out;  // a neighbouring slope
  return {PopThrough::kProxyOnFarSide, surface[0]};
}

int PopThroughOracle::faces_near(const Vec3d& p, std::uint32_t* out, int capacity) const {
  int n = 0;
  traverse([&](const float* lo, const float* hi) { return point_near_box(p, lo, hi, 2 * tolerance_); },
           [&](std::uint32_t f) {
             if (n < capacity && point_triangle_distance(p, corner(f, 0).cast<double>(), corner(f, 1).cast<double>(),
                                                         corner(f, 2).cast<double>()) <= tolerance_)
               out[n++] = f;
           });
  return n;
}

}  // namespace tangible
