#include "tangible/prep/cache.h"

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "../support/same_arrays.h"
#include "../support/test_support.h"
#include "tangible/mesh/generate.h"

namespace tangible {
namespace {

HapticModel small_model() {
  TriangleMesh m = make_noisy_sphere(3, 0.05f, 2);
  split_into_duplicates(m, 0.05, 2);
  return preprocess(m, {});
}

template <typename T>
bool same(std::span<const T> a, std::span<const T> b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin());
}

TEST(Cache, RoundTripsEveryArrayAndTheReport) {
  test::TempDir dir;
  const HapticModel model = small_model();
  ASSERT_TRUE(save_cache(dir.file("m.tgc"), model).ok());
  ASSERT_TRUE(is_cache_file(dir.file("m.tgc")));
  Expected<HapticModel> loaded = load_cache(dir.file("m.tgc"));
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message();
  // Every array, by the one list of them, byte for byte.
  const test::NamedBytes saved = test::named_bytes([&](auto f) { for_each_model_array(model, f); });
  EXPECT_EQ(saved.size(), 16u);  // 13 mesh arrays, 3 grid arrays
  test::expect_same_arrays(saved, test::named_bytes([&](auto f) { for_each_model_array(*loaded, f); }));
  // Every count of the report, by name.
  const auto counts = [](const PrepReport& r) {
    std::vector<std::pair<std::string, std::uint32_t>> out;
    for_each_field(r.clean, [&](const char* name, std::uint32_t v) { out.emplace_back(name, v); });
    for_each_field(r.topology, [&](const char* name, std::uint32_t v) { out.emplace_back(name, v); });
    return out;
  };
  EXPECT_EQ(counts(model.report), counts(loaded->report));
  const auto& a = model.mesh.arrays();
  const auto& b = loaded->mesh.arrays();
  EXPECT_EQ(a.bbox_min, b.bbox_min);
  EXPECT_EQ(a.median_edge_length, b.median_edge_length);
  EXPECT_EQ(a.max_vertex_valence, b.max_vertex_valence);
  EXPECT_EQ(model.grid.arrays().dims, loaded->grid.arrays().dims);
  EXPECT_EQ(model.grid.arrays().cell_size, loaded->grid.arrays().cell_size);
  EXPECT_EQ(model.report.clean.duplicate_vertices, loaded->report.clean.duplicate_vertices);
  EXPECT_EQ(model.report.topology.edges, loaded->report.topology.edges);
  EXPECT_EQ(model.report.bytes_total, loaded->report.bytes_total);
  // The loaded grid answers queries like the built one.
  GridLeaf leaf;
  ASSERT_TRUE(loaded->grid.leaf_of(loaded->mesh.position(0), leaf));
  const auto built = model.grid.faces_in_leaf(leaf), mapped = loaded->grid.faces_in_leaf(leaf);
  EXPECT_TRUE(same(built, mapped));
  EXPECT_FALSE(mapped.empty());
}

// The report is stored as "name value" lines, so it is read by name, not by position.
TEST(Cache, StoresTheReportByFieldName) {
  test::TempDir dir;
  const HapticModel model = small_model();
  ASSERT_TRUE(save_cache(dir.file("m.tgc"), model).ok());
  const std::string bytes = test::read_text_file(dir.file("m.tgc"));
  const PrepReport& r = model.report;
  for (const std::string& line :
       {"clean.duplicate_vertices " + std::to_string(r.clean.duplicate_vertices) + "\n",
        "clean.vertices_added_filling_holes " + std::to_string(r.clean.vertices_added_filling_holes) + "\n",
        "topology.components " + std::to_string(r.topology.components) + "\n",
        "grid.bound " + std::to_string(r.grid.bound) + "\n",
        std::string("grid.bound_reached ") + (r.grid.bound_reached ? "1" : "0") + "\n"})
    EXPECT_NE(bytes.find(line), std::string::npos) << line;
  Expected<HapticModel> loaded = load_cache(dir.file("m.tgc"));
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message();
  EXPECT_EQ(loaded->report.grid.mean_faces_per_nonempty_cell, r.grid.mean_faces_per_nonempty_cell);
  EXPECT_EQ(loaded->report.topology.boundary_edges, r.topology.boundary_edges);
}

TEST(Cache, RoundTripsARefinedGrid) {
  test::TempDir dir;
  // A sphere with a 40 times smaller, finer one on its surface: the top cells that hold the
  // small one exceed the bound and get refined.
  TriangleMesh m = make_noisy_sphere(3, 0.05f, 3);
  const TriangleMesh small = make_noisy_sphere(4, 0.05f, 4);
  const auto base = static_cast<std::uint32_t>(m.positions.size() / 3);
  for (std::size_t i = 0; i < small.positions.size(); ++i)
    m.positions.push_back(small.positions[i] * 0.025f + (i % 3 == 0 ? 1.0f : 0.0f));
  for (std::uint32_t v : small.faces) m.faces.push_back(base + v);
  PrepOptions options;
  options.grid.max_faces_per_cell = 16;
  const HapticModel model = preprocess(m, options);
  ASSERT_GT(model.grid.arrays().refined_cells, 0u);
  ASSERT_TRUE(save_cache(dir.file("r.tgc"), model).ok());
  Expected<HapticModel> loaded = load_cache(dir.file("r.tgc"));
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message();
  const auto& a = model.grid.arrays();
  const auto& b = loaded->grid.arrays();
  EXPECT_TRUE(same(a.slots, b.slots));
  EXPECT_TRUE(same(a.cell_faces, b.cell_faces));
  EXPECT_TRUE(same(a.sub_offsets, b.sub_offsets));
  EXPECT_EQ(a.refined_cells, b.refined_cells);
  EXPECT_EQ(a.leaf_cells, b.leaf_cells);
  EXPECT_EQ(a.max_level, b.max_level);
  EXPECT_EQ(model.report.grid.refined_cells, loaded->report.grid.refined_cells);
  EXPECT_EQ(model.report.grid.finest_cell_size, loaded->report.grid.finest_cell_size);
  EXPECT_EQ(model.grid.bytes(), loaded->grid.bytes());
}

std::string read_bytes(const std::string& path) { return test::read_text_file(path); }
void write_bytes(const std::string& path, const std::string& bytes) { test::write_text_file(path, bytes); }

TEST(Cache, RefusesTruncatedFilesWithAClearMessage) {
  test::TempDir dir;
  ASSERT_TRUE(save_cache(dir.file("m.tgc"), small_model()).ok());
  const std::string bytes = read_bytes(dir.file("m.tgc"));
  for (std::size_t len : {std::size_t{0}, std::size_t{4}, std::size_t{8}, std::size_t{100}, bytes.size() / 3,
                          bytes.size() / 2, bytes.size() - 1}) {
    write_bytes(dir.file("t.tgc"), bytes.substr(0, len));
    Expected<HapticModel> loaded = load_cache(dir.file("t.tgc"));
    ASSERT_FALSE(loaded.has_value()) << "prefix " << len;
    EXPECT_NE(loaded.error().message().find("t.tgc"), std::string::npos);
  }
  write_bytes(dir.file("t.tgc"), bytes.substr(0, bytes.size() / 2));
  EXPECT_NE(load_cache(dir.file("t.tgc")).error().message().find("truncated"), std::string::npos);
}

TEST(Cache, RefusesAnyFlippedByte) {
  test::TempDir dir;
  ASSERT_TRUE(save_cache(dir.file("m.tgc"), small_model()).ok());
  const std::string bytes = read_bytes(dir.file("m.tgc"));
  int refused = 0, tried = 0;
  for (std::size_t at = 8; at < bytes.size(); at += bytes.size() / 97 + 1) {
    std::string bad = bytes;
    bad[at] = static_cast<char>(bad[at] ^ 0x5A);
    write_bytes(dir.file("c.tgc"), bad);
    Expected<HapticModel> loaded = load_cache(dir.file("c.tgc"));
    ++tried;
    if (!loaded.has_value()) {
      ++refused;
      EXPECT_NE(loaded.error().message().find("c.tgc"), std::string::npos);
    }
  }
  // Padding bytes between sections are not covered; every byte of content is.
  EXPECT_GE(refused, tried * 9 / 10);
}

TEST(Cache, RefusesAnOtherVersionAndSaysWhatToDo) {
  test::TempDir dir;
  ASSERT_TRUE(save_cache(dir.file("m.tgc"), small_model()).ok());
  std::string bytes = read_bytes(dir.file("m.tgc"));
  const std::uint32_t old_version = 42;
  std::memcpy(bytes.data() + 8, &old_version, 4);
  write_bytes(dir.file("m.tgc"), bytes);
  Expected<HapticModel> loaded = load_cache(dir.file("m.tgc"));
  ASSERT_FALSE(loaded.has_value());
  EXPECT_NE(loaded.error().message().find("version 42"), std::string::npos) << loaded.error().message();
  EXPECT_NE(loaded.error().message().find("tangible prep"), std::string::npos);
}

// A grid frame that is not finite (a hostile file with valid checksums) is refused on load:
// the detector's clear-block map and the walk divide by the cell size and subtract the origin.
TEST(Cache, RefusesAGridFrameThatIsNotFinite) {
  test::TempDir dir;
  for (const int field : {0, 1}) {
    HapticModel m = small_model();
    UniformGrid::Arrays g = m.grid.arrays();
    if (field == 0) g.origin[1] = std::numeric_limits<float>::quiet_NaN();
    if (field == 1) g.cell_size = std::numeric_limits<float>::infinity();
    const auto original = std::make_shared<UniformGrid>(m.grid);  // keeps the arrays g points into alive
    m.grid = UniformGrid(g, original);
    ASSERT_TRUE(save_cache(dir.file("m.tgc"), m).ok());
    Expected<HapticModel> loaded = load_cache(dir.file("m.tgc"));
    ASSERT_FALSE(loaded.has_value()) << field;
    EXPECT_NE(loaded.error().message().find("grid parameters out of range"), std::string::npos)
        << loaded.error().message();
  }
}

TEST(Cache, RefusesAFileThatIsNotACache) {
  test::TempDir dir;
  test::write_text_file(dir.file("x.tgc"), "ply\nformat ascii 1.0\n");
  EXPECT_FALSE(is_cache_file(dir.file("x.tgc")));
  Expected<HapticModel> loaded = load_cache(dir.file("x.tgc"));
  ASSERT_FALSE(loaded.has_value());
  EXPECT_NE(loaded.error().message().find("not a tangible cache"), std::string::npos);
}

TEST(Cache, LoadHapticModelTakesMeshesAndCaches) {
  test::TempDir dir;
  const HapticModel model = small_model();
  ASSERT_TRUE(save_cache(dir.file("m.tgc"), model).ok());
  Expected<HapticModel> via_cache = load_haptic_model(dir.file("m.tgc"), {});
  ASSERT_TRUE(via_cache.has_value());
  EXPECT_EQ(via_cache->mesh.face_count(), model.mesh.face_count());
}

std::vector<std::byte> file_bytes(const std::string& path) {
  const std::string text = read_bytes(path);
  std::vector<std::byte> out(text.size());
  std::memcpy(out.data(), text.data(), text.size());
  return out;
}

TEST(ParseCache, EqualsLoadCacheOfTheSameFile) {
  test::TempDir dir;
  ASSERT_TRUE(save_cache(dir.file("m.tgc"), small_model()).ok());
  Expected<HapticModel> loaded = load_cache(dir.file("m.tgc"));
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message();
  Expected<HapticModel> parsed = parse_cache(file_bytes(dir.file("m.tgc")), "m.tgc");
  ASSERT_TRUE(parsed.has_value()) << parsed.error().message();
  test::expect_same_arrays(test::named_bytes([&](auto f) { for_each_model_array(*loaded, f); }),
                           test::named_bytes([&](auto f) { for_each_model_array(*parsed, f); }));
  EXPECT_EQ(loaded->mesh.arrays().bbox_max, parsed->mesh.arrays().bbox_max);
  EXPECT_EQ(loaded->mesh.arrays().max_edge_valence, parsed->mesh.arrays().max_edge_valence);
  EXPECT_EQ(loaded->grid.arrays().dims, parsed->grid.arrays().dims);
  EXPECT_EQ(loaded->report.topology.boundary_edges, parsed->report.topology.boundary_edges);
  EXPECT_EQ(loaded->report.bytes_total, parsed->report.bytes_total);
}

// A cache loaded into memory of its own (on huge pages where the kernel gives them) holds the
// same model as the mapped one, and does not read the file after the load.
TEST(Cache, LoadedOntoHugePagesIsTheSameModelAndOutlivesTheFile) {
  test::TempDir dir;
  const HapticModel model = small_model();
  ASSERT_TRUE(save_cache(dir.file("m.tgc"), model).ok());
  Expected<HapticModel> copied = load_cache(dir.file("m.tgc"), CacheMemory::kHugePages);
  ASSERT_TRUE(copied.has_value()) << copied.error().message();
  write_bytes(dir.file("m.tgc"), std::string(read_bytes(dir.file("m.tgc")).size(), '\xEE'));
  std::filesystem::remove(dir.file("m.tgc"));
  EXPECT_TRUE(same(model.mesh.arrays().positions, copied->mesh.arrays().positions));
  EXPECT_TRUE(same(model.mesh.arrays().faces, copied->mesh.arrays().faces));
  EXPECT_TRUE(same(model.mesh.arrays().face_neighbors, copied->mesh.arrays().face_neighbors));
  EXPECT_TRUE(same(model.grid.arrays().cell_faces, copied->grid.arrays().cell_faces));
  EXPECT_TRUE(same(model.grid.arrays().sub_offsets, copied->grid.arrays().sub_offsets));
  EXPECT_EQ(copied->report.bytes_total, model.report.bytes_total);
  EXPECT_FALSE(load_cache(dir.file("m.tgc"), CacheMemory::kHugePages).has_value());  // gone: a clear error
}

TEST(ParseCache, ModelOutlivesTheCallersBytes) {
  test::TempDir dir;
  const HapticModel model = small_model();
  ASSERT_TRUE(save_cache(dir.file("m.tgc"), model).ok());
  std::vector<std::byte> bytes = file_bytes(dir.file("m.tgc"));
  Expected<HapticModel> parsed = parse_cache(bytes, "m.tgc");
  ASSERT_TRUE(parsed.has_value()) << parsed.error().message();
  std::fill(bytes.begin(), bytes.end(), std::byte{0xEE});
  bytes.clear();
  bytes.shrink_to_fit();
  EXPECT_TRUE(same(model.mesh.arrays().positions, parsed->mesh.arrays().positions));
  EXPECT_TRUE(same(model.mesh.arrays().faces, parsed->mesh.arrays().faces));
  EXPECT_TRUE(same(model.grid.arrays().cell_faces, parsed->grid.arrays().cell_faces));
}

TEST(ParseCache, EveryTruncatedPrefixIsAnErrorNamingTheFile) {
  test::TempDir dir;
  ASSERT_TRUE(save_cache(dir.file("tiny.tgc"), preprocess(make_noisy_sphere(0, 0.05f, 5), {})).ok());
  const std::vector<std::byte> bytes = file_bytes(dir.file("tiny.tgc"));
  ASSERT_GT(bytes.size(), 512u);
  ASSERT_TRUE(parse_cache(bytes, "tiny.tgc").has_value());
  for (std::size_t len = 0; len < bytes.size(); ++len) {
    Expected<HapticModel> parsed = parse_cache(std::span(bytes).first(len), "tiny.tgc");
    ASSERT_FALSE(parsed.has_value()) << "prefix of " << len << " bytes";
    ASSERT_EQ(parsed.error().message().rfind("tiny.tgc: ", 0), 0u) << parsed.error().message();
  }
}

TEST(ParseCache, RefusesAFlippedSectionByteLikeLoadCache) {
  test::TempDir dir;
  ASSERT_TRUE(save_cache(dir.file("m.tgc"), small_model()).ok());
  std::vector<std::byte> bytes = file_bytes(dir.file("m.tgc"));
  bytes[bytes.size() / 2] ^= std::byte{0x5A};
  write_bytes(dir.file("c.tgc"), std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
  Expected<HapticModel> parsed = parse_cache(bytes, "c.tgc");
  Expected<HapticModel> loaded = load_cache(dir.file("c.tgc"));
  ASSERT_FALSE(parsed.has_value());
  ASSERT_FALSE(loaded.has_value());
  EXPECT_EQ(parsed.error().reason, loaded.error().reason);
  EXPECT_EQ(parsed.error().location, loaded.error().location);
}

}  // namespace
}  // namespace tangible
