// The sample scene tangible makes itself (`tangible make-sample`, issue 7): a sculpture on a
// plinth with reconstruction defects of exactly known counts, orbiting cameras, an MVE writer.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "tangible/core/expected.h"
#include "tangible/core/types.h"
#include "tangible/io/image.h"
#include "tangible/io/scene_data.h"
#include "tangible/mesh/triangle_mesh.h"

namespace tangible {

struct SampleOptions {
  std::uint64_t triangles = 2'000'000;  // about this many faces in the written mesh
  std::uint64_t seed = 1;
  std::uint32_t rows = 3;                    // camera elevations, highest first
  std::uint32_t views_per_row = 12;          // cameras per elevation, evenly spaced in azimuth
  std::uint32_t width = 1024, height = 768;  // photo size in pixels
};

// What the generator put in the mesh, counted by construction, and what tangible's cleaning
// (mesh/clean.h, weld_eps 0) and topology (build_haptic_mesh) must then find, exactly.
struct SampleTruth {
  std::uint64_t seed = 0;
  std::uint32_t vertices = 0, faces = 0;  // the mesh as written

  std::uint32_t duplicate_vertices = 0;  // seam copies at bit-identical positions (beyond the first)
  std::uint32_t zero_area_faces = 0;     // exactly collinear slivers on existing edges
  std::uint32_t holes = 0;               // each the removed 1-ring of one vertex: one boundary loop
  std::uint32_t hole_faces_removed = 0;
  std::uint32_t flipped_faces = 0;  // winding reversed, no two sharing a vertex
  std::uint32_t dense_faces = 0;    // faces of the patch subdivided dense_levels times more
  std::uint32_t dense_levels = 0;
  std::uint32_t components = 0;  // edge-connected parts after welding

  // Expected after clean_mesh: the hole centres and sliver apexes become unreferenced.
  std::uint32_t unreferenced_vertices = 0;
  std::uint32_t clean_vertices = 0, clean_faces = 0;
  // Expected from build_haptic_mesh on the cleaned mesh.
  std::uint32_t boundary_edges = 0;      // the holes' loops: sum of the removed vertices' valences
  std::uint32_t inconsistent_edges = 0;  // 3 per flipped face
};

struct SampleScene {
  TriangleMesh mesh;                     // with its defects, as written
  std::vector<std::uint8_t> vertex_rgb;  // 3 bytes per vertex: albedo
  std::vector<View> views;               // registered pinhole cameras, row-major from the top row
  Vec3d object_center = Vec3d::Zero();   // what every camera looks at (world, z up)
  double object_radius = 0;              // bounding sphere of the mesh about object_center
  SampleTruth truth;
};

// Deterministic for a seed: the same options give the same bytes. World frame: z up, metres.
SampleScene make_sample_scene(const SampleOptions& options);

// The mesh file's name inside the scene folder (MVE's loader picks surface-*.ply).
inline constexpr const char* kSampleMeshFile = "surface-sample.ply";
inline constexpr const char* kSampleTruthFile = "ground_truth.json";

// Writes an MVE scene folder: DIR/views/view_NNNN.mve/{meta.ini, undistorted.png}, the mesh
// as binary little-endian PLY with colours (DIR/surface-sample.ply) and DIR/ground_truth.json.
// `render_photo` makes each view's photo (its size must be the view's). The folder is built
// whole under a temporary name beside DIR and renamed to DIR at the end; an earlier DIR is
// replaced only once the new one is complete, so a killed run leaves no partial scene.
Status write_mve_scene(const std::string& dir, const SampleScene& scene,
                       const std::function<Expected<Image>(const View&)>& render_photo);

// The text of one view's meta.ini, as MVE writes it (focal length over the larger side).
std::string mve_meta_text(const View& view);
// ground_truth.json: one JSON object with the options' seed, the counts and the cameras' count.
std::string sample_truth_json(const SampleScene& scene);

}  // namespace tangible
