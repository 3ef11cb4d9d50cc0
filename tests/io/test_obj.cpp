#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../support/test_support.h"
#include "tangible/io/mesh_file.h"

namespace tangible {
namespace {

std::span<const std::byte> as_bytes(const std::string& s) {
  return {reinterpret_cast<const std::byte*>(s.data()), s.size()};
}

Expected<TriangleMesh> parse(const std::string& s) { return parse_obj(as_bytes(s), "m.obj"); }

std::string error_of(const std::string& s) {
  auto r = parse(s);
  return r ? std::string("(no error)") : r.error().message();
}

const std::string kSquareVertices = "v 0 0 0\nv 1 0 0\nv 1 1 0.5\nv 0 1 -2.25\n";
const std::vector<float> kSquarePositions = {0, 0, 0, 1, 0, 0, 1, 1, 0.5f, 0, 1, -2.25f};
const std::vector<std::uint32_t> kSquareFaces = {0, 1, 2, 0, 2, 3};

TEST(ParseObj, ReadsVerticesAndTriangles) {
  auto mesh = parse(kSquareVertices + "f 1 2 3\nf 1 3 4\n");
  ASSERT_TRUE(mesh) << mesh.error().message();
  EXPECT_EQ(mesh->positions, kSquarePositions);
  EXPECT_EQ(mesh->faces, kSquareFaces);
}

TEST(ParseObj, AcceptsEveryCornerForm) {
  const char* faces[] = {"f 1 2 3\nf 1 3 4\n", "f 1/1 2/2 3/3\nf 1/4 3/5 4/6\n",
                         "f 1/1/1 2/2/2 3/3/3\nf 1/1/1 3/3/3 4/4/4\n", "f 1//1 2//2 3//3\nf 1//1 3//3 4//4\n"};
  for (const char* f : faces) {
    SCOPED_TRACE(f);
    auto mesh = parse(kSquareVertices + "vt 0 0\nvn 0 0 1\n" + f);
    ASSERT_TRUE(mesh) << mesh.error().message();
    EXPECT_EQ(mesh->faces, kSquareFaces);
  }
}

TEST(ParseObj, ResolvesNegativeIndicesAgainstVerticesSoFar) {
  // -1 is the last vertex defined above the face line.
  auto mesh = parse("v 0 0 0\nv 1 0 0\nv 1 1 0\nf -3 -2 -1\nv 0 1 0\nf -4/1 -2//3 -1\n");
  ASSERT_TRUE(mesh) << mesh.error().message();
  EXPECT_EQ(mesh->faces, (std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3}));
}

TEST(ParseObj, FansQuadsAndPentagons) {
  auto mesh = parse("v 0 0 0\nv 1 0 0\nv 2 1 0\nv 1 2 0\nv 0 1 0\nf 1 2 3 4\nf 1 2 3 4 5\n");
  ASSERT_TRUE(mesh) << mesh.error().message();
  EXPECT_EQ(mesh->faces, (std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3, 0, 1, 2, 0, 2, 3, 0, 3, 4}));
}

TEST(ParseObj, IgnoresOtherLinesCommentsAndExtraValues) {
  const std::string text =
      "# exported\nmtllib a.mtl\no thing\ng group\ns off\nusemtl stone\n"
      "v 0 0 0 1.0\nv 1 0 0 0.5 0.5 0.5\n\tv  1 1 0.5\nv 0 1 -2.25\nvn 0 0 1\nvt 0.5 0.5\nvp 0.1\nl 1 2\np 3\n"
      "f 1 2 3 # a comment\nf 1 3 4\n";
  auto mesh = parse(text);
  ASSERT_TRUE(mesh) << mesh.error().message();
  EXPECT_EQ(mesh->positions, kSquarePositions);
  EXPECT_EQ(mesh->faces, kSquareFaces);
}

TEST(ParseObj, AcceptsCrlfAndNoFinalLineEnd) {
  auto mesh = parse("v 0 0 0\r\nv 1 0 0\r\nv 1 1 0.5\r\nv 0 1 -2.25\r\nf 1 2 3\r\nf 1 3 4");
  ASSERT_TRUE(mesh) << mesh.error().message();
  EXPECT_EQ(mesh->positions, kSquarePositions);
  EXPECT_EQ(mesh->faces, kSquareFaces);
}

TEST(ParseObjErrors, IndexOutOfRangeNamesTheLine) {
  EXPECT_EQ(error_of(kSquareVertices + "f 1 2 3\nf 1 3 5\n"),
            "m.obj: line 6: face 1 references vertex 5 but only 4 vertices are defined above it");
  EXPECT_EQ(error_of(kSquareVertices + "f 1 2 -5\n"),
            "m.obj: line 5: face 0 references vertex -5 but only 4 vertices are defined above it");
  // A vertex defined below the face does not count.
  EXPECT_EQ(error_of("v 0 0 0\nv 1 0 0\nf 1 2 3\nv 0 1 0\n"),
            "m.obj: line 3: face 0 references vertex 3 but only 2 vertices are defined above it");
}

TEST(ParseObjErrors, IndexZero) {
  EXPECT_EQ(error_of(kSquareVertices + "f 0 1 2\n"),
            "m.obj: line 5: face 0 references vertex 0; OBJ indices start at 1");
}

TEST(ParseObjErrors, FaceWithFewerThanThreeVertices) {
  EXPECT_EQ(error_of(kSquareVertices + "f 1 2 3\nf 1 2\n"),
            "m.obj: line 6: face 1 has 2 vertices; a face needs at least 3");
}

TEST(ParseObjErrors, BadNumbers) {
  EXPECT_EQ(error_of("v 0 0 0\nv 1 x 0\n"), "m.obj: line 2: 'x' is not a number");
  EXPECT_EQ(error_of("v 0 0\n"), "m.obj: line 1: a 'v' line needs three coordinates");
  EXPECT_EQ(error_of(kSquareVertices + "f 1 2 3a\n"), "m.obj: line 5: face 0: '3a' is not a vertex reference");
  EXPECT_EQ(error_of(kSquareVertices + "f 1 2 /3\n"), "m.obj: line 5: face 0: '/3' is not a vertex reference");
}

TEST(ParseObjErrors, NonFiniteCoordinate) {
  EXPECT_EQ(error_of("v 0 0 0\nv nan 0 0\n"), "m.obj: line 2: vertex 1 has a non-finite coordinate");
  EXPECT_EQ(error_of("v 0 0 1e39\n"), "m.obj: line 1: '1e39' is not a number");
}

TEST(ParseObjErrors, EmptyMesh) {
  EXPECT_EQ(error_of(""), "m.obj: line 1: empty mesh: the file has no 'v' lines");
  EXPECT_EQ(error_of(kSquareVertices),
            "m.obj: line 4: empty mesh: the file has no 'f' lines (a point cloud, not a surface)");
}

// ---- files and format detection ----

TEST(ReadMesh, PicksPlyByMagicAndObjByExtension) {
  test::TempDir dir;
  TriangleMesh square{kSquarePositions, kSquareFaces};
  // PLY content under a misleading name is still PLY.
  ASSERT_TRUE(write_ply(dir.file("really-ply.obj"), square).ok());
  auto ply = read_mesh(dir.file("really-ply.obj"));
  ASSERT_TRUE(ply) << ply.error().message();
  EXPECT_EQ(ply->faces, kSquareFaces);

  test::write_text_file(dir.file("square.OBJ"), kSquareVertices + "f 1 2 3\nf 1 3 4\n");
  auto obj = read_mesh(dir.file("square.OBJ"));
  ASSERT_TRUE(obj) << obj.error().message();
  EXPECT_EQ(obj->positions, kSquarePositions);
  auto direct = read_obj(dir.file("square.OBJ"));
  ASSERT_TRUE(direct) << direct.error().message();
  EXPECT_EQ(direct->faces, kSquareFaces);
}

TEST(ReadMesh, UnknownFormatNamesTheFile) {
  test::TempDir dir;
  test::write_text_file(dir.file("mesh.stl"), "solid x\n");
  auto r = read_mesh(dir.file("mesh.stl"));
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message(),
            dir.file("mesh.stl") +
                ": unknown mesh format: the file does not begin with \"ply\" and its name does not end in .obj");
  auto missing = read_mesh(dir.file("none.ply"));
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().message().rfind(dir.file("none.ply") + ": cannot open", 0), 0u);
}

TEST(ReadMesh, ObjErrorsCarryThePath) {
  test::TempDir dir;
  test::write_text_file(dir.file("bad.obj"), "v 0 0 0\nf 1 2 3\n");
  auto r = read_obj(dir.file("bad.obj"));
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message(),
            dir.file("bad.obj") + ": line 2: face 0 references vertex 2 but only 1 vertices are defined above it");
}

}  // namespace
}  // namespace tangible
