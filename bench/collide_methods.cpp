#include "collide_methods.h"

#include <embree3/rtcore.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "tangible/collision/closest_feature.h"
#include "tangible/collision/god_object.h"
#include "tangible/collision/hybrid_detector.h"
#include "tangible/collision/ray_triangle.h"

namespace tangible::bench {

namespace {

Vec3f corner(const HapticMesh& m, FaceId f, std::uint32_t c) { return m.position(m.face_vertex(f, c)); }

// True when segment p -> q enters the front of a face among those `for_each_face(visit)` visits.
template <typename ForEachFace>
bool front_hit_among(const HapticMesh& mesh, const Vec3f& p, const Vec3f& q, ForEachFace&& for_each_face) {
  const SegmentQuery query = make_segment_query(p, q);
  if (!query.valid) return false;
  bool found = false;
  for_each_face([&](FaceId f) {
    SegmentHit hit;
    if (!found && intersect_segment_triangle(query, corner(mesh, f, 0), corner(mesh, f, 1), corner(mesh, f, 2), hit))
      found = hit.front;
  });
  return found;
}

// The face closest to p among those `for_each_face(visit)` visits; kInvalidId if none.
template <typename ForEachFace>
FaceId closest_face_among(const HapticMesh& mesh, const Vec3f& p, Vec3d& point, ForEachFace&& for_each_face) {
  double best = std::numeric_limits<double>::infinity();
  FaceId best_face = kInvalidId;
  const Vec3d pd = p.cast<double>();
  for_each_face([&](FaceId f) {
    const TrianglePoint tp = closest_point_on_triangle(
        pd, corner(mesh, f, 0).cast<double>(), corner(mesh, f, 1).cast<double>(), corner(mesh, f, 2).cast<double>());
    if (tp.distance_squared < best) {
      best = tp.distance_squared;
      best_face = f;
      point = tp.point;
    }
  });
  return best_face;
}

MethodTick with_work(const ContactReport& r) {
  return {r.contact, r.proxy, {static_cast<int>(r.path), r.iterations, r.cells_visited, r.faces_tested}};
}

// The contact rule every baseline uses (a god-object-like proxy without connectivity):
// free space: a front face crossed by last proxy -> HIP starts contact; in contact: the
// closest point of the mesh to the HIP is the proxy while the HIP is behind that face.
template <typename FirstFrontHit, typename ClosestFace>
MethodTick proxy_tick(const HapticMesh& mesh, bool& contact, Vec3f& proxy, const Vec3f& hip,
                      FirstFrontHit&& first_front_hit, ClosestFace&& closest_face) {
  if (!contact) contact = first_front_hit(proxy, hip);
  if (contact) {
    Vec3d point;
    const FaceId f = closest_face(hip, point);
    if (f != kInvalidId && (point - hip.cast<double>()).dot(mesh.face_normal(f).cast<double>()) >= 0) {
      proxy = point.cast<float>();
      return {true, proxy, {}};
    }
    contact = false;
  }
  proxy = hip;
  return {false, proxy, {}};
}

class HybridMethod final : public CollisionMethod {
 public:
  explicit HybridMethod(const HapticModel& model) : detector_(model.mesh, model.grid) {}
  const char* name() const override { return "hybrid"; }
  void reset(const Vec3f& hip) override { detector_.reset(hip); }
  void warm(const Vec3f& predicted_hip) override { detector_.warm(predicted_hip); }
  MethodTick tick(const Vec3f& hip) override { return with_work(detector_.detect(hip)); }

 private:
  HybridDetector detector_;
};

class BruteForceMethod final : public CollisionMethod {
 public:
  explicit BruteForceMethod(const HapticModel& model) : mesh_(model.mesh) {}
  const char* name() const override { return "brute-force"; }
  void reset(const Vec3f& hip) override {
    contact_ = false;
    proxy_ = hip;
  }
  MethodTick tick(const Vec3f& hip) override {
    const auto F = mesh_.face_count();
    return proxy_tick(
        mesh_, contact_, proxy_, hip,
        [&](const Vec3f& p, const Vec3f& q) {
          return front_hit_among(mesh_, p, q, [&](auto&& visit) {
            for (FaceId f = 0; f < F; ++f) visit(f);
          });
        },
        [&](const Vec3f& p, Vec3d& point) {
          return closest_face_among(mesh_, p, point, [&](auto&& visit) {
            for (FaceId f = 0; f < F; ++f) visit(f);
          });
        });
  }

 private:
  const HapticMesh& mesh_;
  bool contact_ = false;
  Vec3f proxy_ = Vec3f::Zero();
};

// ActivePolygon-like (Sec. 2.3): all faces of the grid cells within the device's maximum
// travel per tick around the previous HIP are checked.
class GridScanMethod final : public CollisionMethod {
 public:
  GridScanMethod(const HapticModel& model, float max_travel)
      : mesh_(model.mesh), grid_(model.grid), radius_(max_travel) {}
  const char* name() const override { return "grid-scan"; }
  void reset(const Vec3f& hip) override {
    contact_ = false;
    proxy_ = last_hip_ = hip;
  }
  MethodTick tick(const Vec3f& hip) override {
    const Vec3f center = last_hip_;
    last_hip_ = hip;
    return proxy_tick(
        mesh_, contact_, proxy_, hip,
        [&](const Vec3f& p, const Vec3f& q) {
          return front_hit_among(mesh_, p, q, [&](auto&& visit) { for_each_face_near(center, visit); });
        },
        [&](const Vec3f& p, Vec3d& point) {
          return closest_face_among(mesh_, p, point, [&](auto&& visit) { for_each_face_near(center, visit); });
        });
  }

 private:
  // Faces of the grid leaves that overlap the cube of half-side radius_ around p: whole top
  // cells where unrefined, the overlapping sub-cells of refined ones.
  template <typename Visit>
  void for_each_face_near(const Vec3f& p, Visit&& visit) const {
    const Vec3f lo = (p - grid_.origin()).array() / grid_.cell_size() - radius_ / grid_.cell_size();
    const Vec3f hi = (p - grid_.origin()).array() / grid_.cell_size() + radius_ / grid_.cell_size();
    const auto dims = grid_.dims();
    std::int64_t a[3], b[3];
    for (int i = 0; i < 3; ++i) {
      a[i] = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor(lo[i])));
      b[i] = std::min<std::int64_t>(dims[i] - 1, static_cast<std::int64_t>(std::floor(hi[i])));
    }
    for (std::int64_t z = a[2]; z <= b[2]; ++z)
      for (std::int64_t y = a[1]; y <= b[1]; ++y)
        for (std::int64_t x = a[0]; x <= b[0]; ++x) {
          const CellCoord c{static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(y),
                            static_cast<std::uint32_t>(z)};
          const std::uint32_t level = grid_.level_of(c);
          const std::int64_t r = std::int64_t{1} << level;
          const std::int64_t cell[3] = {x, y, z};
          std::int64_t sa[3], sb[3];
          for (int i = 0; i < 3; ++i) {
            // Sub-cell range in the cell, from the same box in sub-cell units.
            sa[i] = std::clamp<std::int64_t>(
                static_cast<std::int64_t>(std::floor(lo[i] * static_cast<float>(r))) - cell[i] * r, 0, r - 1);
            sb[i] = std::clamp<std::int64_t>(
                static_cast<std::int64_t>(std::floor(hi[i] * static_cast<float>(r))) - cell[i] * r, 0, r - 1);
          }
          for (std::int64_t sz = sa[2]; sz <= sb[2]; ++sz)
            for (std::int64_t sy = sa[1]; sy <= sb[1]; ++sy)
              for (std::int64_t sx = sa[0]; sx <= sb[0]; ++sx) {
                const GridLeaf leaf{
                    c,
                    level,
                    {static_cast<std::uint32_t>(sx), static_cast<std::uint32_t>(sy), static_cast<std::uint32_t>(sz)}};
                for (FaceId f : grid_.faces_in_leaf(leaf)) visit(f);
              }
        }
  }

  const HapticMesh& mesh_;
  const UniformGrid& grid_;
  float radius_;
  bool contact_ = false;
  Vec3f proxy_ = Vec3f::Zero(), last_hip_ = Vec3f::Zero();
};

// One Embree device and scene over the mesh's triangles (copied into Embree's buffers).
struct EmbreeScene {
  // `front_only`: intersect_front() is available (a context filter that rejects back faces).
  explicit EmbreeScene(const HapticMesh& mesh, bool front_only = false) : mesh_(mesh) {
    device = rtcNewDevice("threads=1");
    scene = rtcNewScene(device);
    if (front_only) rtcSetSceneFlags(scene, RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
    rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
    RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                                 3 * sizeof(float), mesh.vertex_count()));
    std::copy(mesh.arrays().positions.begin(), mesh.arrays().positions.end(), vertices);
    auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                   3 * sizeof(unsigned), mesh.face_count()));
    std::copy(mesh.arrays().faces.begin(), mesh.arrays().faces.end(), indices);
    rtcSetGeometryPointQueryFunction(geometry, &EmbreeScene::closest_point_callback);
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(scene, geometry);
    rtcReleaseGeometry(geometry);
    rtcCommitScene(scene);
  }
  ~EmbreeScene() {
    rtcReleaseScene(scene);
    rtcReleaseDevice(device);
  }

  struct ClosestResult {
    const HapticMesh* mesh;
    FaceId face;
    Vec3d point;
  };

  static bool closest_point_callback(RTCPointQueryFunctionArguments* args) {
    auto* result = static_cast<ClosestResult*>(args->userPtr);
    const HapticMesh& m = *result->mesh;
    const FaceId f = args->primID;
    const Vec3d p(args->query->x, args->query->y, args->query->z);
    const TrianglePoint tp = closest_point_on_triangle(p, corner(m, f, 0).cast<double>(),
                                                       corner(m, f, 1).cast<double>(), corner(m, f, 2).cast<double>());
    const double d = std::sqrt(tp.distance_squared);
    if (d < args->query->radius) {
      args->query->radius = static_cast<float>(d);
      result->face = f;
      result->point = tp.point;
      return true;
    }
    return false;
  }

  static void reject_back_faces(const RTCFilterFunctionNArguments* args) {
    for (unsigned i = 0; i < args->N; ++i) {
      const float dot = RTCHitN_Ng_x(args->hit, args->N, i) * RTCRayN_dir_x(args->ray, args->N, i) +
                        RTCHitN_Ng_y(args->hit, args->N, i) * RTCRayN_dir_y(args->ray, args->N, i) +
                        RTCHitN_Ng_z(args->hit, args->N, i) * RTCRayN_dir_z(args->ray, args->N, i);
      if (!(dot < 0)) args->valid[i] = 0;
    }
  }

  // Nearest hit (either side, or only front faces: a scene made front_only) of origin + t dir
  // for t in [tnear, tfar].
  bool intersect(const Vec3f& origin, const Vec3f& dir, float tnear, float tfar, RTCRayHit& rh,
                 bool front = false) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    if (front) context.filter = &EmbreeScene::reject_back_faces;
    rh = {};
    rh.ray.org_x = origin.x();
    rh.ray.org_y = origin.y();
    rh.ray.org_z = origin.z();
    rh.ray.dir_x = dir.x();
    rh.ray.dir_y = dir.y();
    rh.ray.dir_z = dir.z();
    rh.ray.tnear = tnear;
    rh.ray.tfar = tfar;
    rh.ray.mask = ~0u;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene, &context, &rh);
    return rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
  }

  FaceId closest(const Vec3f& p, float radius, Vec3d& point) const {
    RTCPointQueryContext context;
    rtcInitPointQueryContext(&context);
    RTCPointQuery query{};
    query.x = p.x();
    query.y = p.y();
    query.z = p.z();
    query.radius = radius;
    ClosestResult result{&mesh_, kInvalidId, Vec3d::Zero()};
    rtcPointQuery(scene, &query, &context, nullptr, &result);
    point = result.point;
    return result.face;
  }

  const HapticMesh& mesh_;
  RTCDevice device;
  RTCScene scene;
};

// Embree (the strong modern baseline): rtcIntersect1 for first contact, rtcPointQuery for
// the closest point each tick in contact (radius: the distance from the HIP to the last
// proxy, within which the surface it touched must lie).
class EmbreeMethod final : public CollisionMethod {
 public:
  explicit EmbreeMethod(const HapticModel& model) : mesh_(model.mesh), scene_(model.mesh) {}
  const char* name() const override { return "embree"; }
  void reset(const Vec3f& hip) override {
    contact_ = false;
    proxy_ = hip;
  }
  void warm(const Vec3f& predicted_hip) override {
    const bool contact = contact_;
    const Vec3f proxy = proxy_;
    [[maybe_unused]] const MethodTick thrown_away = tick(predicted_hip);
    contact_ = contact;
    proxy_ = proxy;
  }
  MethodTick tick(const Vec3f& hip) override {
    const float radius = (hip - proxy_).norm() * 1.001f + 1e-6f;
    return proxy_tick(
        mesh_, contact_, proxy_, hip,
        [&](const Vec3f& p, const Vec3f& q) {
          const Vec3f d = q - p;
          RTCRayHit rh;
          if (!(d.squaredNorm() > 0) || !scene_.intersect(p, d, 0.0f, 1.0f, rh)) return false;
          return rh.hit.Ng_x * d.x() + rh.hit.Ng_y * d.y() + rh.hit.Ng_z * d.z() < 0;  // front face
        },
        [&](const Vec3f& p, Vec3d& point) { return scene_.closest(p, radius, point); });
  }

 private:
  const HapticMesh& mesh_;
  EmbreeScene scene_;
  bool contact_ = false;
  Vec3f proxy_ = Vec3f::Zero();
};

// The god-object on the grid (the default response).
class GodObjectMethod final : public CollisionMethod {
 public:
  explicit GodObjectMethod(const HapticModel& model) : god_(model.mesh, model.grid) {}
  const char* name() const override { return "god-object"; }
  void reset(const Vec3f& hip) override { god_.reset(hip); }
  void warm(const Vec3f& predicted_hip) override { god_.warm(predicted_hip); }
  MethodTick tick(const Vec3f& hip) override {
    const ContactReport r = god_.detect(hip);
    return with_work(r);
  }

 private:
  GodObject god_;
};

// The same god-object step with each of its segment queries asked of Embree (rtcIntersect1,
// back faces filtered out): what the grid walk is measured against.
class GodObjectEmbreeMethod final : public CollisionMethod {
 public:
  explicit GodObjectEmbreeMethod(const HapticModel& model) : god_(model.mesh, model.grid), scene_(model.mesh, true) {}
  const char* name() const override { return "god-object-embree"; }
  void reset(const Vec3f& hip) override { god_.reset(hip); }
  void warm(const Vec3f& predicted_hip) override { god_.warm_with(predicted_hip, first_hit()); }
  MethodTick tick(const Vec3f& hip) override {
    const ContactReport r = god_.detect_with(hip, first_hit());
    return with_work(r);
  }

 private:
  // The first front face a segment enters, asked of Embree.
  struct FrontHit {
    const EmbreeScene* scene;
    bool operator()(const Vec3d& p, const Vec3d& q, ProxyHit& hit, ContactReport&) const {
      const Vec3f origin = p.cast<float>(), dir = (q - p).cast<float>();
      RTCRayHit rh;
      if (!(dir.squaredNorm() > 0) || !scene->intersect(origin, dir, 0.0f, 1.0f, rh, true)) return false;
      hit.face = rh.hit.primID;
      hit.t = rh.ray.tfar;
      hit.barycentric = Vec3d(1.0 - rh.hit.u - rh.hit.v, rh.hit.u, rh.hit.v);
      return true;
    }
  };
  FrontHit first_hit() const { return {&scene_}; }

  GodObject god_;
  EmbreeScene scene_;
};

class EmptyTickMethod final : public CollisionMethod {
 public:
  const char* name() const override { return "empty-tick"; }
  void reset(const Vec3f&) override {}
  MethodTick tick(const Vec3f& hip) override { return {false, hip, {}}; }
};

}  // namespace

std::unique_ptr<CollisionMethod> make_empty_tick_method() { return std::make_unique<EmptyTickMethod>(); }
std::unique_ptr<CollisionMethod> make_hybrid_method(const HapticModel& model) {
  return std::make_unique<HybridMethod>(model);
}
std::unique_ptr<CollisionMethod> make_brute_force_method(const HapticModel& model) {
  return std::make_unique<BruteForceMethod>(model);
}
std::unique_ptr<CollisionMethod> make_embree_method(const HapticModel& model) {
  return std::make_unique<EmbreeMethod>(model);
}
std::unique_ptr<CollisionMethod> make_god_object_method(const HapticModel& model) {
  return std::make_unique<GodObjectMethod>(model);
}
std::unique_ptr<CollisionMethod> make_god_object_embree_method(const HapticModel& model) {
  return std::make_unique<GodObjectEmbreeMethod>(model);
}
std::unique_ptr<CollisionMethod> make_grid_scan_method(const HapticModel& model, float max_travel) {
  return std::make_unique<GridScanMethod>(model, max_travel);
}

struct EmbreeRayCaster::Impl {
  explicit Impl(const HapticModel& model) : scene(model.mesh) {}
  EmbreeScene scene;
};
EmbreeRayCaster::EmbreeRayCaster(const HapticModel& model) : impl_(std::make_unique<Impl>(model)) {}
EmbreeRayCaster::~EmbreeRayCaster() = default;
bool EmbreeRayCaster::cast(const Vec3f& origin, const Vec3f& direction, float max_t, float& t_hit,
                           Vec3f& normal) const {
  RTCRayHit rh;
  if (!impl_->scene.intersect(origin, direction, 0.0f, max_t, rh)) return false;
  t_hit = rh.ray.tfar;
  normal = Vec3f(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z).normalized();
  return true;
}
bool EmbreeRayCaster::behind_closest_face(const Vec3f& p) const {
  Vec3d point;
  const FaceId f = impl_->scene.closest(p, std::numeric_limits<float>::infinity(), point);
  if (f == kInvalidId) return false;
  const HapticMesh& m = impl_->scene.mesh_;
  const Vec3d a = corner(m, f, 0).cast<double>();
  const Vec3d n = (corner(m, f, 1).cast<double>() - a).cross(corner(m, f, 2).cast<double>() - a);
  return (point - p.cast<double>()).dot(n) >= 0;
}

}  // namespace tangible::bench
