// Per-tick collision detection of the haptic interaction point with the mesh (paper Sec. 3.3,
// Fig. 5): a grid walk finds the first contact, tracking of the active primitive keeps it.
#pragma once

#include <array>
#include <cstdint>
#include <limits>

#include "tangible/collision/active_primitive_tracker.h"
#include "tangible/core/types.h"
#include "tangible/mesh/haptic_mesh.h"
#include "tangible/spatial/clear_blocks.h"
#include "tangible/spatial/surface_cells.h"
#include "tangible/spatial/uniform_grid.h"

namespace tangible {

// How a tick's result came about.
enum class DetectPath : std::uint8_t {
  kFree = 0,          // no contact before, none now
  kEntered = 1,       // no contact before; the walk found a front face and tracking confirmed it
  kTracked = 2,       // contact before; tracking from the previous active primitive kept it
  kKept = 3,          // guard: tracking would have let go, but the motion crossed a front face
  kConstrained = 4,   // guard: the proxy held on one face: the crossed one (tracking found no
                      // collision, or one behind a surface), or the one it was on (step 6)
  kReleased = 5,      // contact before, none now
  kInvalidInput = 6,  // the HIP was NaN or Inf: no contact reported, state left as it was
};
const char* to_string(DetectPath path);

struct ContactReport {
  bool contact = false;
  PrimitiveRef primitive;  // the active primitive (kNone in free space)
  Vec3f hip = Vec3f::Zero();
  Vec3f proxy = Vec3f::Zero();             // on the active primitive in contact; the HIP in free space
  float depth = 0;                         // penetration, world units, >= 0: plane distance on a face,
                                           // |proxy - HIP| on an edge or vertex
  Vec3f normal = Vec3f::Zero();            // unit direction the spring pushes: the face normal on a
                                           // face, (proxy - HIP) / depth on an edge or a vertex
  Vec3f primitive_normal = Vec3f::Zero();  // the HapticMesh normal of the primitive
  // The proxy as a combination of mesh vertices (force shading): face corners with their
  // barycentrics, an edge's two ends, or the vertex; unused ids are kInvalidId.
  std::array<VertexId, 3> support_vertices{kInvalidId, kInvalidId, kInvalidId};
  std::array<float, 3> support_weights{};
  std::uint32_t iterations = 0;      // tracker passes this tick (all calls together)
  std::uint32_t walk_steps = 0;      // faces crossed by the straight walk before tracking
  std::uint32_t cells_visited = 0;   // grid leaves walked this tick
  std::uint32_t faces_tested = 0;    // segment-triangle tests this tick
  bool iteration_bound_hit = false;  // a tracker call stopped at its bound (max_iterations or
                                     // what was left of tick_iterations)
  bool rim_searched = false;         // guard step 4 looked for the surface above the HIP
  FaceId seed_face = kInvalidId;     // the last seed this tick tracked from, whether or not the
                                     // contact came from it; kInvalidId when none
  bool foot_seeded = false;          // seed_face is the face of the cube of the HIP's expected
                                     // foot (foot_seed_trigger_edges), not the grid seed
  bool reseated = false;             // guard step 4 moved the proxy off a rim
  // The god-object's report: the proxy already holds force shading and friction, so the
  // force is the spring to it (ForceModel adds neither again).
  bool proxy_resolved = false;
  DetectPath path = DetectPath::kFree;
};

struct DetectorOptions {
  TrackerOptions tracker;
  // true: the pop-through guard described at HybridDetector. false: the paper's Fig. 5 as
  // written (P0 = previous HIP, HIP-in-bbox test, nearest hit of either side, no side
  // preference, contact ends when tracking fails); kept to measure what the guard buys.
  bool guard = true;
  // A hit this far (in segment parameter) outside the cell being walked still counts as in
  // it: the DDA's cell bounds and the triangle test round differently.
  double cell_t_tolerance = 1e-6;
  // A front hit this far (segment parameter) before P0 or past P1 counts: P0 is often a
  // proxy lying on the surface, a rounding error either side of it, and a HIP exactly on the
  // surface counts as in (as the HIP criterion has it).
  double start_t_tolerance = 1e-9;
  // While the proxy is held on a crossed face (guard step 3, kConstrained), tracking gets
  // this many iterations per tick to find a colliding neighbour; the hold itself is kept
  // while the HIP stays behind that face's plane. Keeps a HIP pushed deep through a thin
  // part from costing two full tracker runs every tick.
  std::uint32_t constrained_iterations = 8;
  // Algorithm 1 passes per tick, all tracker calls together: each call gets what is left of
  // this (and at most TrackerOptions::max_iterations), but never fewer than
  // constrained_iterations, so the guard's own tracking still runs after a long one. A HIP
  // pushed far behind a rough surface (a closest primitive tens of edges away) is then tracked
  // over several ticks, each starting where the last stopped, instead of costing hundreds of
  // passes in one. 0: no budget (each call max_iterations).
  // Why 16: docs/experiments/2026-12-tick-budget.md.
  std::uint32_t tick_iterations = 16;
  // In contact, when the HIP is more than this many median edge lengths from the last proxy,
  // a straight walk over the faces (ActivePrimitiveTracker::walk_toward) moves the tracker's
  // start toward the HIP first: a fast slide then costs a few face steps instead of many
  // neighbourhood passes. <= 0 turns it off (and with seed_trigger_edges <= 0 too, Algorithm 1
  // runs from the active primitive, as Fig. 5). A tenth of an edge: nearly every contact tick
  // walks, a slow slide too. A walk that stays on its face costs nothing the tracker does not
  // read anyway, and one face step (a neighbour id, then its corners) is a shorter chain of
  // loads than Algorithm 1's way onto the next face (an edge's faces through its CSR list,
  // then their corners). Why 0.1: docs/experiments/2026-12-walk-from-a-tenth-of-an-edge.md.
  float walk_trigger_edges = 0.1f;
  // In contact, when the HIP moved more than this many median edge lengths across the surface
  // since the last tick (the motion less its part along the side normal: a push straight into
  // the surface, a strike, leaves the active primitive the best start and seeds nothing),
  // tracking starts from a grid seed instead of walking every face in between: the first face
  // a grid walk from the HIP out along the side normal meets from behind (the surface right
  // above the HIP), within the last tick's depth plus seed_reach times the motion (at most
  // seed_max_edges median edges: a HIP deeper than that is not seeded), and turned
  // less than acos(seed_min_normal_dot) from the side the proxy is on; then a straight walk
  // and Algorithm 1 from it. The walk from the seed covers only how far the HIP's foot lies
  // from the seed, not the whole motion, so it does not grow with the mesh's resolution. No
  // such face, or no collision from it: the straight walk from the active primitive, as
  // above. 12: a grid leaf costs a chain of dependent loads (slot, face list, faces, corners)
  // where a face step costs one, so a short move walks; chosen so, not swept
  // (docs/experiments/2026-12-grid-seed.md). <= 0 turns seeding off.
  float seed_trigger_edges = 12.0f;
  // In contact, when the HIP moved more than this many median edge lengths across the surface
  // (as above) since the last tick, a cheaper seed is tried before the one above: the HIP's
  // expected foot (the HIP moved out along the side normal by the last tick's depth: where
  // the proxy lands if the surface goes on as it did) is looked up in SurfaceCells, cubes of
  // foot_cell_edges median edges that each keep one face, and that face, if it is turned less
  // than acos(seed_min_normal_dot) from the side the proxy is on, starts the straight walk and
  // Algorithm 1. One hash probe instead of a walk over every face the motion crossed (a face
  // step each, a memory latency each when the caches are cold), so a slow slide on a fine mesh
  // costs about what it does on a coarse one. An empty cube, a face turned away, or no
  // collision from it: the seed above, then the straight walk, as without it. <= 0 turns it
  // off. The cubes come from the model (built in preprocessing, kept in the cache:
  // HapticModel::surface_cells) when their size is the one asked; otherwise the detector
  // builds its own at construction, which costs time and memory on a large mesh.
  // Why 4 (picked, not swept): docs/experiments/2026-12-foot-seed-cubes.md.
  float foot_seed_trigger_edges = 4.0f;
  // The edge of SurfaceCells' cubes, in median edge lengths (<= 0: no cubes, no foot seed).
  // A foot deeper than seed_max_edges is not looked up, as for the seed below.
  float foot_cell_edges = kSurfaceCellEdges;
  // Cubes looked up for the foot seed: the expected foot's, and when it is empty (or its face
  // turned away) the next ones together (one memory latency for all): one cube farther out
  // along the side normal, one nearer the HIP, two out, ... (1 to SurfaceCells::kMaxBatch + 1).
  // More than one finds the surface where it bent away from the expected foot within the tick.
  // Why 9: docs/experiments/2026-12-foot-seed-probes.md.
  std::uint32_t foot_seed_probes = 9;
  // The cubes after the expected foot's are looked up only after a move across the surface of
  // more than this many median edges: 12, the grid seed's trigger, where the alternative is a
  // walk through the grid. On shorter moves (a slow slide; the part of a strike across the
  // surface) the batch costs more than it saves (docs/experiments/2026-12-foot-seed-probes.md).
  float foot_probe_trigger_edges = 12.0f;
  float seed_reach = 0.5f;
  float seed_max_edges = 64.0f;
  // A seed's face must not be turned more than acos(this) from the side the proxy is on. 0: any
  // face on the side's half of the sphere, so the back of a thin wall lying along the surface
  // (turned about 180 degrees) is never a start, and a surface that turned up to 90 degrees
  // within a fast slide is. Why 0: docs/experiments/2026-12-seeds-within-90-degrees.md.
  float seed_min_normal_dot = 0.0f;
  // Guard step 5: a front face crossed this many median edge lengths or less before the end of
  // the path P0 -> new proxy is the surface the proxy lies on, not one it went behind (and
  // one as close before P0 is the surface P0 lies on).
  float end_tolerance_edges = 1e-4f;
};

// The hybrid detector of Fig. 5. State: previous HIP, previous proxy, contact flag, active
// primitive, and the normal of the side the proxy is on.
//   No contact before: the segment P0 -> P1 (clipped to the grid's box) is walked cell by
//   cell in order; the faces of each cell are tested (watertight, ray_triangle.h) and the
//   walk stops at the first cell that has a hit lying inside that cell; the hit nearest P0
//   is the start primitive; then Algorithm 1 decides (a hit is not a collision, Fig. 7).
//   Contact before: Algorithm 1 from the previous active primitive, or, after a move of more
//   than walk_trigger_edges, from the face a straight walk toward the HIP reaches, or, after
//   a move across the surface of more than foot_seed_trigger_edges or seed_trigger_edges,
//   from a seed next to the HIP first (the walk and the seeds only move the start; Algorithm 1
//   still decides; if it finds no collision from a seed it runs from the next, then from where
//   the straight walk ends, and then once more from the previous active primitive, before the
//   guard is asked).
//   A seed is not on a path along the surface from the last proxy; like the straight walk's
//   end on a fast slide over a ridge, the proxy can land on a face the chord from the last
//   proxy passes behind.
//
// The pop-through guard (on by default), in the spirit of god-object / proxy methods (Zilles
// and Salisbury 1995; Ruspini et al. 1997): the proxy, not the HIP, is what may never pass
// through the surface.
//  1. The walk runs from the last PROXY to the HIP (in free space the proxy is the HIP), is
//     not limited to an HIP inside the box (a fast strike may end beyond the mesh), and only
//     FRONT hits (direction . normal < 0) start a contact: a segment leaving through a back
//     face is leaving the solid, so the Fig. 7 case (crossing an open sheet from its back to
//     its front, both ends outside) gives no collision, and a back hit cannot hide a front
//     face behind it in the same tick.
//  2. Tracking prefers the side the proxy is on: with the normal of the last active
//     primitive (or of the entered face) as reference, candidates turned by more than
//     acos(min_normal_dot) are left out of A. Thin walls, knife ridges and folded sheets
//     share vertices between the two sides; without this the nearest feature can jump to
//     the back side and push the HIP through.
//  3. When tracking would end a contact, or finds no collision after a front crossing, the
//     segment last proxy -> HIP is walked for a front crossing before contact may end. If
//     one is found, contact continues from that face (tracking from it, or, if tracking
//     still finds no collision, constrained to it: proxy = closest point of that triangle to
//     the HIP). This keeps contact when the HIP ended beyond a thin part, in local minima of
//     imperfect meshes, and on strikes faster than a wall's thickness. While held so,
//     the hold lasts as long as the HIP stays behind that face's plane and a short tracking
//     (constrained_iterations) finds no colliding neighbour.
//  4. Rims: when tracking holds the proxy on a rim (HapticMesh::on_rim: a boundary or
//     non-manifold edge, or a vertex on one; the paper's rule that keeps a cursor from
//     falling into a hole), a short segment from the HIP along the side
//     normal (as long as |proxy - HIP|) is walked for the surface above the HIP, hit from
//     behind. If tracking from that face finds a closer collision and the straight path
//     from the proxy to the new proxy crosses no front face, the proxy moves there: a slide
//     over a hole carries on on its far side instead of hanging on the near rim. A search
//     that found nothing closer is not repeated while the HIP, the rim primitive, the depth
//     and the side stay exactly the same (a HIP held still).
//  5. The contact that step 1 or 3 starts from a crossed face is kept only if the straight
//     path from P0 (the last proxy) to the proxy tracking found crosses no front face before
//     it ends there; otherwise the proxy is held on the crossed face (as in step 3), at its
//     point closest to the HIP, or, if the path to that point is blocked too, where P0 -> HIP
//     crosses it (the first front crossing: nothing lies in front of it). Tracking
//     from the crossed face can reach, through the vertices and edges that thin parts and
//     knife ridges share, a primitive behind another sheet (or behind the surface the proxy
//     was on), whose spring would push the HIP on through it.
//  6. In contact, when step 3's crossing carries the proxy onto a sheet turned past
//     min_normal_dot from the side it was on and behind that side's plane (a fold: two sheets
//     of a reconstruction that cross or touch), the proxy is held on the face it was on,
//     closest to the HIP, instead (the far wall of a narrow groove lies in front of the near
//     one, so a slide into a groove is unchanged).
// Hence a front crossing by the motion last proxy -> HIP never leaves contact unreported.
// In free space, a motion whose box lies where the grid has no face at all (ClearBlocks: a
// coarse bit map, conservative by half a cell) crosses nothing and is not walked; every grid
// walk goes through the map's clear blocks in one step each.
// Per tick: one SurfaceCells probe, one grid seed (a grid walk), three straight walks of at
// most max_walk_steps faces, at most 6 tracker calls of tick_iterations passes in all (plus
// constrained_iterations for each call after the budget is spent; without a budget,
// max_iterations each) and 3 grid walks more; each grid walk is bounded by the cells its
// segment crosses (dims summed at most) with at most max_faces_per_cell tests per cell;
// nothing grows with the face count. detect() is noexcept and allocates nothing (the
// tracker's visited list is sized at construction; neighbourhoods are read straight from the
// CSR arrays); no virtual calls, no std::function. One detector per servo thread.
class HybridDetector {
 public:
  // `mesh` and `grid` (built over the same positions and faces) must outlive the detector.
  // `surface_cells`, when given, are the mesh's own (HapticModel::surface_cells); the detector
  // shares them (no copy) when they have the cube size the options ask for, and builds its
  // own otherwise (only when the foot seed is on).
  HybridDetector(const HapticMesh& mesh, const UniformGrid& grid, const DetectorOptions& options = {},
                 const SurfaceCells* surface_cells = nullptr);

  // Starts in free space with the HIP at `hip` (the next detect() walks from there).
  void reset(const Vec3f& hip) noexcept;

  // One tick: the HIP in world coordinates. The first call after construction acts as reset.
  ContactReport detect(const Vec3f& hip) noexcept;

  // A tick at `predicted_hip` whose result is thrown away: the detector is left exactly as it
  // was (only the caches change). The servo loop runs it in the spin before a deadline, with
  // the HIP extrapolated from the last two, so that the lines the real tick reads (the active
  // primitive, its neighbourhood, the faces on the way) are in the caches when the device's
  // position comes: at 1 kHz, with the renderer streaming through memory, every one of them
  // is a cold load otherwise (docs/experiments/2026-12-warm-up-in-the-spin.md). Same bounds
  // as detect(); allocation-free.
  void warm(const Vec3f& predicted_hip) noexcept;

  bool in_contact() const { return in_contact_; }
  PrimitiveRef active_primitive() const { return active_; }
  Vec3f proxy() const { return proxy_; }
  Vec3f last_hip() const { return last_hip_; }
  const DetectorOptions& options() const { return options_; }
  const HapticMesh& mesh() const { return *mesh_; }
  const SurfaceCells& surface_cells() const { return surface_cells_; }

 private:
  struct Entry {
    FaceId face = kInvalidId;
    double t = 0;
  };
  enum class Side : std::uint8_t { kAny, kFront, kBack };
  bool walk(const Vec3f& p0, const Vec3f& p1, Side side, double t_min, double t_max, Entry& out,
            ContactReport& report) const noexcept;
  FaceId grid_seed(const Vec3f& hip, ContactReport& report) const noexcept;
  FaceId foot_seed(const Vec3f& hip, bool far) const noexcept;  // far: more cubes (foot_probe_trigger_edges)
  bool faces_the_side(FaceId f) const noexcept;                 // a seed's normal test (seed_min_normal_dot)
  bool track_from_seed(FaceId seed, bool at_foot, const Vec3f& hip, ContactReport& report,
                       std::uint32_t max_iterations) noexcept;
  bool path_blocked(const Vec3f& from, const Vec3f& to, ContactReport& report) const noexcept;
  void reseat_from_rim(const Vec3f& hip, ContactReport& report) noexcept;
  // Algorithm 1 from `start` within the tick's budget (and `max_iterations` when > 0).
  bool track_into(PrimitiveRef start, const Vec3f& hip, const Vec3f* reference, ContactReport& report,
                  std::uint32_t max_iterations = 0) noexcept;
  bool track_contact(const Vec3f& hip, ContactReport& report, std::uint32_t max_iterations) noexcept;
  bool behind_face(FaceId f, const Vec3f& p) const noexcept;
  // The proxy on `face` closest to the HIP, or to `at` (a point on the face) when given.
  void constrain_to_face(FaceId face, const Vec3f& hip, ContactReport& report,
                         const Vec3f* at = nullptr) const noexcept;
  bool enter(const Vec3f& p0, const Vec3f& hip, ContactReport& report) noexcept;
  bool hold_on_old_side(const Vec3f& hip, ContactReport& report) noexcept;
  ContactReport finish(ContactReport report) noexcept;

  const HapticMesh* mesh_;
  const UniformGrid* grid_;
  DetectorOptions options_;
  ActivePrimitiveTracker tracker_;
  ClearBlocks clear_;           // built at construction from the grid
  SurfaceCells surface_cells_;  // when foot_seed_trigger_edges > 0: shared with the model, or built
  bool started_ = false;
  bool in_contact_ = false;
  PrimitiveRef active_;
  Vec3f proxy_ = Vec3f::Zero();
  Vec3f last_hip_ = Vec3f::Zero();
  Vec3f side_normal_ = Vec3f::Zero();  // normal of the side the proxy is on (contact only)
  FaceId held_face_ = kInvalidId;      // the face the proxy is held on (kConstrained), else invalid
  std::uint32_t iterations_used_ = 0;  // Algorithm 1 passes so far this tick (tick_iterations)
  // The last rim search (guard step 4) that found no closer surface; exact equality only.
  struct RimSearch {
    Vec3f hip = Vec3f::Constant(std::numeric_limits<float>::quiet_NaN());  // NaN: matches nothing
    Vec3f side = Vec3f::Zero();
    PrimitiveRef primitive;
    float depth = 0;
    bool operator==(const RimSearch& o) const {
      return hip == o.hip && side == o.side && primitive == o.primitive && depth == o.depth;
    }
  };
  RimSearch last_rim_miss_;

  // Everything detect() changes, for warm() to put back.
  struct TickState {
    bool started, in_contact;
    PrimitiveRef active;
    Vec3f proxy, last_hip, side_normal;
    FaceId held_face;
    RimSearch last_rim_miss;
  };
};

}  // namespace tangible
