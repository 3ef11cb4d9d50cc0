#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../support/test_support.h"
#include "tangible/io/mesh_file.h"

namespace tangible {
namespace {

// ---- an independent PLY encoder for the tests: elements described by their header lines ----

enum class Fmt { kAscii, kLittle, kBig };

const char* format_name(Fmt f) {
  return f == Fmt::kAscii ? "ascii" : f == Fmt::kLittle ? "binary_little_endian" : "binary_big_endian";
}

struct El {
  std::string name;
  std::vector<std::string> props;         // "float x", "list uchar int vertex_indices"
  std::vector<std::vector<double>> rows;  // values in property order; a list is its count then its items
  std::int64_t declared = -1;             // the count written in the header; -1: rows.size()
};

template <typename T>
void put_binary(std::string& out, Fmt f, double v) {
  const T value = static_cast<T>(v);
  char b[sizeof(T)];
  std::memcpy(b, &value, sizeof(T));
  if (f == Fmt::kBig) std::reverse(b, b + sizeof(T));
  out.append(b, sizeof(T));
}

void put_value(std::string& out, Fmt f, const std::string& type, double v) {
  if (f == Fmt::kAscii) {
    char buf[64];
    if (type == "float" || type == "float32" || type == "double" || type == "float64")
      std::snprintf(buf, sizeof buf, "%.9g ", v);
    else
      std::snprintf(buf, sizeof buf, "%lld ", static_cast<long long>(v));
    out += buf;
    return;
  }
  if (type == "char" || type == "int8") return put_binary<std::int8_t>(out, f, v);
  if (type == "uchar" || type == "uint8") return put_binary<std::uint8_t>(out, f, v);
  if (type == "short" || type == "int16") return put_binary<std::int16_t>(out, f, v);
  if (type == "ushort" || type == "uint16") return put_binary<std::uint16_t>(out, f, v);
  if (type == "int" || type == "int32") return put_binary<std::int32_t>(out, f, v);
  if (type == "uint" || type == "uint32") return put_binary<std::uint32_t>(out, f, v);
  if (type == "float" || type == "float32") return put_binary<float>(out, f, v);
  if (type == "double" || type == "float64") return put_binary<double>(out, f, v);
  ADD_FAILURE() << "test encoder: unknown type " << type;
}

std::vector<std::string> split(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

std::string make_ply(Fmt f, const std::vector<El>& elements, const std::string& extra_header = "") {
  std::string s = std::string("ply\nformat ") + format_name(f) + " 1.0\n" + extra_header;
  for (const El& e : elements) {
    s += "element " + e.name + " " +
         std::to_string(e.declared >= 0 ? e.declared : static_cast<std::int64_t>(e.rows.size())) + "\n";
    for (const std::string& p : e.props) s += "property " + p + "\n";
  }
  s += "end_header\n";
  for (const El& e : elements) {
    for (const auto& row : e.rows) {
      std::size_t k = 0;
      for (const std::string& p : e.props) {
        const auto words = split(p);
        if (words[0] == "list") {
          const double count = row.at(k++);
          put_value(s, f, words[1], count);
          for (int i = 0; i < static_cast<int>(count); ++i) put_value(s, f, words[2], row.at(k++));
        } else {
          put_value(s, f, words[0], row.at(k++));
        }
      }
      if (f == Fmt::kAscii) s.back() = '\n';
    }
  }
  return s;
}

// The square fixture: four vertices, two triangles.
El square_vertices(std::vector<std::string> props = {"float x", "float y", "float z"}) {
  return {"vertex", std::move(props), {{0, 0, 0}, {1, 0, 0}, {1, 1, 0.5}, {0, 1, -2.25}}};
}
El square_faces(const std::string& decl = "list uchar int vertex_indices") {
  return {"face", {decl}, {{3, 0, 1, 2}, {3, 0, 2, 3}}};
}
const std::vector<float> kSquarePositions = {0, 0, 0, 1, 0, 0, 1, 1, 0.5f, 0, 1, -2.25f};
const std::vector<std::uint32_t> kSquareFaces = {0, 1, 2, 0, 2, 3};

constexpr Fmt kAllFormats[] = {Fmt::kAscii, Fmt::kLittle, Fmt::kBig};

std::span<const std::byte> as_bytes(const std::string& s) {
  return {reinterpret_cast<const std::byte*>(s.data()), s.size()};
}

Expected<TriangleMesh> parse(const std::string& s) { return parse_ply(as_bytes(s), "m.ply"); }

std::string error_of(const std::string& s) {
  auto r = parse(s);
  return r ? std::string("(no error)") : r.error().message();
}

std::size_t data_start(const std::string& s) { return s.find("end_header\n") + 11; }

// ---- reading ----

TEST(ParsePly, ReadsSquareInEveryFormat) {
  for (Fmt f : kAllFormats) {
    SCOPED_TRACE(format_name(f));
    auto mesh = parse(make_ply(f, {square_vertices(), square_faces()}));
    ASSERT_TRUE(mesh) << mesh.error().message();
    EXPECT_EQ(mesh->positions, kSquarePositions);
    EXPECT_EQ(mesh->faces, kSquareFaces);
  }
}

TEST(ParsePly, ReadsCoordinatesOfEveryScalarTypeAndAlias) {
  const char* types[] = {"char", "uchar", "short", "ushort", "int",   "uint",   "float",   "double",
                         "int8", "uint8", "int16", "uint16", "int32", "uint32", "float32", "float64"};
  for (Fmt f : kAllFormats) {
    for (const char* t : types) {
      SCOPED_TRACE(std::string(format_name(f)) + " " + t);
      const std::string T(t);
      El v{"vertex", {T + " x", T + " y", T + " z"}, {{0, 0, 0}, {1, 0, 0}, {1, 1, 5}, {0, 1, 2}}};
      auto mesh = parse(make_ply(f, {v, square_faces()}));
      ASSERT_TRUE(mesh) << mesh.error().message();
      EXPECT_EQ(mesh->positions, (std::vector<float>{0, 0, 0, 1, 0, 0, 1, 1, 5, 0, 1, 2}));
      EXPECT_EQ(mesh->faces, kSquareFaces);
    }
  }
}

TEST(ParsePly, ReadsPropertiesInAnyOrderAndSkipsTheOthers) {
  for (Fmt f : kAllFormats) {
    SCOPED_TRACE(format_name(f));
    El v{"vertex",
         {"uchar red", "float z", "double confidence", "float nx", "float x", "short junk", "float y"},
         {{255, 0, 0.25, 1, 0, -7, 0}, {1, 0, 1, 1, 1, 3, 0}, {2, 0.5, 2, 1, 1, 4, 1}, {3, -2.25, 3, 1, 0, 5, 1}}};
    auto mesh = parse(make_ply(f, {v, square_faces()}));
    ASSERT_TRUE(mesh) << mesh.error().message();
    EXPECT_EQ(mesh->positions, kSquarePositions);
  }
}

TEST(ParsePly, ReadsEveryIndexAndCountType) {
  const char* index_types[] = {"int", "uint", "uchar", "ushort", "char", "short", "int32", "uint8"};
  const char* count_types[] = {"uchar", "ushort", "uint", "int", "char"};
  for (Fmt f : kAllFormats) {
    for (const char* it : index_types) {
      for (const char* ct : count_types) {
        SCOPED_TRACE(std::string(format_name(f)) + " list " + ct + " " + it);
        auto mesh = parse(
            make_ply(f, {square_vertices(), square_faces(std::string("list ") + ct + " " + it + " vertex_indices")}));
        ASSERT_TRUE(mesh) << mesh.error().message();
        EXPECT_EQ(mesh->faces, kSquareFaces);
      }
    }
  }
}

TEST(ParsePly, AcceptsVertexIndexAsTheListName) {
  for (Fmt f : kAllFormats) {
    auto mesh = parse(make_ply(f, {square_vertices(), square_faces("list uchar uint vertex_index")}));
    ASSERT_TRUE(mesh) << mesh.error().message();
    EXPECT_EQ(mesh->faces, kSquareFaces);
  }
}

TEST(ParsePly, FansQuadsAndPentagons) {
  El v{"vertex", {"float x", "float y", "float z"}, {{0, 0, 0}, {1, 0, 0}, {2, 1, 0}, {1, 2, 0}, {0, 1, 0}, {5, 5, 5}}};
  // A triangle last, after the polygons, checks the output grows where polygons add triangles.
  const std::vector<std::vector<double>> faces = {{4, 0, 1, 2, 3}, {5, 0, 1, 2, 3, 4}, {3, 5, 4, 3}};
  const std::vector<std::uint32_t> expected = {0, 1, 2, 0, 2, 3, 0, 1, 2, 0, 2, 3, 0, 3, 4, 5, 4, 3};
  for (Fmt f : kAllFormats) {
    for (const char* decl : {"list uchar int vertex_indices", "list ushort ushort vertex_indices"}) {
      SCOPED_TRACE(std::string(format_name(f)) + " " + decl);
      auto mesh = parse(make_ply(f, {v, El{"face", {decl}, faces}}));
      ASSERT_TRUE(mesh) << mesh.error().message();
      EXPECT_EQ(mesh->faces, expected);
    }
  }
}

TEST(ParsePly, SkipsOtherElementsBeforeAndAfter) {
  El material{"material", {"float shine", "list uint float weights", "uchar id"}, {{0.5, 2, 1, 2, 7}, {1, 0, 3}}};
  El edge{
      "edge", {"int vertex1", "int vertex2", "list uchar uchar tags"}, {{0, 1, 1, 9}, {1, 2, 0}, {2, 3, 3, 1, 2, 3}}};
  El fixed{"range_grid", {"uchar num_pts", "int index"}, {{1, 0}, {0, 0}}};
  El face{"face",
          {"uchar flags", "list uchar int vertex_indices", "list uchar float texcoord"},
          {{1, 3, 0, 1, 2, 2, 0.5, 0.5}, {0, 3, 0, 2, 3, 0}}};
  for (Fmt f : kAllFormats) {
    SCOPED_TRACE(format_name(f));
    auto mesh = parse(make_ply(f, {material, fixed, square_vertices(), edge, face, fixed}));
    ASSERT_TRUE(mesh) << mesh.error().message();
    EXPECT_EQ(mesh->positions, kSquarePositions);
    EXPECT_EQ(mesh->faces, kSquareFaces);
  }
}

TEST(ParsePly, ReadsFacesDeclaredBeforeVertices) {
  for (Fmt f : kAllFormats) {
    SCOPED_TRACE(format_name(f));
    auto mesh = parse(make_ply(f, {square_faces(), square_vertices()}));
    ASSERT_TRUE(mesh) << mesh.error().message();
    EXPECT_EQ(mesh->positions, kSquarePositions);
    EXPECT_EQ(mesh->faces, kSquareFaces);
  }
}

TEST(ParsePly, ReadsTheMveHeaderLayout) {
  // The exact header libmve writes for an FSSR surface (surface-L3-clean.ply).
  const std::string header =
      "ply\nformat binary_little_endian 1.0\ncomment Export generated by libmve\nelement vertex 4\nproperty float x\n"
      "property float y\nproperty float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
      "property float confidence\nproperty float value\nelement face 2\nproperty list uchar int "
      "vertex_indices\nend_header\n";
  std::string s = header;
  for (std::size_t v = 0; v < 4; ++v) {
    put_binary<float>(s, Fmt::kLittle, kSquarePositions[3 * v]);
    put_binary<float>(s, Fmt::kLittle, kSquarePositions[3 * v + 1]);
    put_binary<float>(s, Fmt::kLittle, kSquarePositions[3 * v + 2]);
    s += "\x10\x20\x30";
    put_binary<float>(s, Fmt::kLittle, 0.75);
    put_binary<float>(s, Fmt::kLittle, 0.01);
  }
  for (std::size_t t = 0; t < 2; ++t) {
    s += '\x03';
    for (std::size_t k = 0; k < 3; ++k) put_binary<std::int32_t>(s, Fmt::kLittle, kSquareFaces[3 * t + k]);
  }
  auto mesh = parse(s);
  ASSERT_TRUE(mesh) << mesh.error().message();
  EXPECT_EQ(mesh->positions, kSquarePositions);
  EXPECT_EQ(mesh->faces, kSquareFaces);
}

TEST(ParsePly, IgnoresCommentAndObjInfoLines) {
  for (Fmt f : kAllFormats) {
    std::string s = make_ply(f, {square_vertices(), square_faces()}, "comment made by hand\nobj_info scanner 7\n\n");
    // A comment between two property lines too.
    s.insert(s.find("property float y"), "comment between properties\n");
    auto mesh = parse(s);
    ASSERT_TRUE(mesh) << mesh.error().message();
    EXPECT_EQ(mesh->positions, kSquarePositions);
  }
}

TEST(ParsePly, AcceptsCrlfLineEnds) {
  for (Fmt f : kAllFormats) {
    SCOPED_TRACE(format_name(f));
    const std::string lf = make_ply(f, {square_vertices(), square_faces()});
    // The header always; the data too when it is text.
    const std::size_t header_end = f == Fmt::kAscii ? lf.size() : data_start(lf);
    std::string crlf;
    for (std::size_t i = 0; i < lf.size(); ++i) {
      if (i < header_end && lf[i] == '\n') crlf += '\r';
      crlf += lf[i];
    }
    auto mesh = parse(crlf);
    ASSERT_TRUE(mesh) << mesh.error().message();
    EXPECT_EQ(mesh->positions, kSquarePositions);
    EXPECT_EQ(mesh->faces, kSquareFaces);
  }
}

// A seeded random polygon soup: the three formats and both binary paths must agree with the fan
// computed here.
TEST(ParsePly, FormatsAndPathsAgreeOnRandomPolygonSoup) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<float> coord(-100.0f, 100.0f);
  El v{"vertex", {"float x", "float y", "float z"}, {}};
  std::vector<float> positions;
  for (int i = 0; i < 300; ++i) {
    std::vector<double> row;
    for (int k = 0; k < 3; ++k) {
      positions.push_back(coord(rng));
      row.push_back(positions.back());
    }
    v.rows.push_back(row);
  }
  El fast{"face", {"list uchar int vertex_indices"}, {}};
  std::vector<std::uint32_t> expected;
  for (int i = 0; i < 400; ++i) {
    const int n = i % 7 == 0 ? 3 + static_cast<int>(rng() % 6) : 3;
    std::vector<double> row{static_cast<double>(n)};
    std::vector<std::uint32_t> corners;
    for (int k = 0; k < n; ++k) {
      corners.push_back(static_cast<std::uint32_t>(rng() % 300));
      row.push_back(corners.back());
    }
    for (int k = 2; k < n; ++k) expected.insert(expected.end(), {corners[0], corners[k - 1], corners[k]});
    fast.rows.push_back(row);
  }
  El general = fast;
  general.props = {"list uint uint vertex_indices"};
  for (Fmt f : kAllFormats) {
    for (const El& faces : {fast, general}) {
      SCOPED_TRACE(std::string(format_name(f)) + " " + faces.props[0]);
      auto mesh = parse(make_ply(f, {v, faces}));
      ASSERT_TRUE(mesh) << mesh.error().message();
      // Ascii goes through "%.9g", which round-trips float exactly.
      EXPECT_EQ(mesh->positions, positions);
      EXPECT_EQ(mesh->faces, expected);
    }
  }
}

// ---- writing ----

TEST(WritePly, RoundTripsThroughReadPly) {
  test::TempDir dir;
  TriangleMesh mesh;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> coord(-1e3f, 1e3f);
  for (int i = 0; i < 3 * 500; ++i) mesh.positions.push_back(coord(rng));
  for (int i = 0; i < 3 * 900; ++i) mesh.faces.push_back(static_cast<std::uint32_t>(rng() % 500));
  const std::string path = dir.file("out.ply");
  ASSERT_TRUE(write_ply(path, mesh).ok());
  const std::string bytes = test::read_text_file(path);
  EXPECT_EQ(bytes.rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
  EXPECT_NE(bytes.find("property list uchar uint vertex_indices\nend_header\n"), std::string::npos);
  auto back = read_ply(path);
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_EQ(back->positions, mesh.positions);
  EXPECT_EQ(back->faces, mesh.faces);
}

TEST(WritePly, RefusesOutOfRangeIndexAndEmptyMesh) {
  test::TempDir dir;
  TriangleMesh mesh{{0, 0, 0, 1, 0, 0, 0, 1, 0}, {0, 1, 3}};
  Status bad = write_ply(dir.file("bad.ply"), mesh);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message(), dir.file("bad.ply") + ": cannot write face 0: it references vertex 3 of 3");
  EXPECT_FALSE(std::filesystem::exists(dir.file("bad.ply")));
  Status empty = write_ply(dir.file("empty.ply"), TriangleMesh{});
  ASSERT_FALSE(empty.ok());
  EXPECT_NE(empty.error().reason.find("empty mesh"), std::string::npos);
}

// ---- bad input: one line naming the file, the place and the reason ----

TEST(ParsePlyErrors, TruncatedBinaryDataNamesTheRecord) {
  // A quad last, so the cut file still passes the size check and fails inside the record.
  El faces{"face", {"list uchar int vertex_indices"}, {{3, 0, 1, 2}, {4, 0, 1, 2, 3}}};
  std::string s = make_ply(Fmt::kLittle, {square_vertices(), faces});
  s.pop_back();
  const std::size_t last_face = data_start(s) + 4 * 12 + 13;
  EXPECT_EQ(error_of(s), "m.ply: byte " + std::to_string(last_face + 1) +
                             ": premature end of file in face 1 (the header declares 2 faces)");
}

TEST(ParsePlyErrors, CountLargerThanTheFileIsCaughtBeforeAllocating) {
  El v = square_vertices();
  v.declared = 1000000;
  const std::string s = make_ply(Fmt::kLittle, {v, square_faces()});
  EXPECT_EQ(error_of(s), "m.ply: line 3: the header declares 1000000 vertices (at least 12 bytes each) but only " +
                             std::to_string(s.size() - data_start(s)) +
                             " bytes follow: the file is truncated or the count is wrong");
  // Counts that would need terabytes fail the same way, in every format.
  for (Fmt f : kAllFormats) {
    El faces = square_faces();
    faces.declared = 4000000000;
    const std::string t = make_ply(f, {square_vertices(), faces});
    EXPECT_NE(error_of(t).find("m.ply: line 7: the header declares 4000000000 faces (at least "), std::string::npos)
        << error_of(t);
  }
}

TEST(ParsePlyErrors, AsciiCountNeedsTwoBytesPerValue) {
  El v = square_vertices();
  v.declared = 9;  // 9 vertices of 3 values need 54 bytes; the data has fewer
  const std::string s = make_ply(Fmt::kAscii, {v, square_faces()});
  EXPECT_EQ(error_of(s), "m.ply: line 3: the header declares 9 vertices (at least 6 bytes each) but only " +
                             std::to_string(s.size() - data_start(s)) +
                             " bytes follow: the file is truncated or the count is wrong");
}

TEST(ParsePlyErrors, IndexOutOfRangeNamesFaceAndVertex) {
  El faces{"face", {"list uchar int vertex_indices"}, {{3, 0, 1, 2}, {3, 0, 7, 3}}};
  const std::string le = make_ply(Fmt::kLittle, {square_vertices(), faces});
  EXPECT_EQ(error_of(le), "m.ply: byte " + std::to_string(data_start(le) + 48 + 13) +
                              ": face 1 references vertex 7 but the file declares 4 vertices");
  const std::string be = make_ply(Fmt::kBig, {square_vertices(), faces});
  EXPECT_EQ(error_of(be), "m.ply: byte " + std::to_string(data_start(be) + 48 + 13) +
                              ": face 1 references vertex 7 but the file declares 4 vertices");
  EXPECT_EQ(error_of(make_ply(Fmt::kAscii, {square_vertices(), faces})),
            "m.ply: line 15: face 1 references vertex 7 but the file declares 4 vertices");
  // In a polygon on the fast path too.
  El quad{"face", {"list uchar int vertex_indices"}, {{4, 0, 1, 2, 4}}};
  const std::string q = make_ply(Fmt::kLittle, {square_vertices(), quad});
  EXPECT_EQ(error_of(q), "m.ply: byte " + std::to_string(data_start(q) + 48) +
                             ": face 0 references vertex 4 but the file declares 4 vertices");
}

TEST(ParsePlyErrors, NegativeIndexIsOutOfRange) {
  El faces{"face", {"list uchar int vertex_indices"}, {{3, 0, -1, 2}}};
  for (Fmt f : kAllFormats) {
    const std::string s = make_ply(f, {square_vertices(), faces});
    EXPECT_NE(error_of(s).find(": face 0 references vertex -1 but the file declares 4 vertices"), std::string::npos)
        << error_of(s);
  }
}

TEST(ParsePlyErrors, NegativeElementCount) {
  std::string s = make_ply(Fmt::kAscii, {square_vertices(), square_faces()});
  s.replace(s.find("element vertex 4"), 16, "element vertex -5");
  EXPECT_EQ(error_of(s), "m.ply: line 3: element 'vertex' has a negative count (-5)");
}

TEST(ParsePlyErrors, NegativeListCount) {
  // A long polygon last keeps the file within the header's size bound.
  El faces{"face", {"list char int vertex_indices"}, {{3, 0, 1, 2}, {-1}, {8, 0, 1, 2, 3, 0, 1, 2, 3}}};
  const std::string s = make_ply(Fmt::kBig, {square_vertices(), faces});
  EXPECT_EQ(error_of(s), "m.ply: byte " + std::to_string(data_start(s) + 48 + 13) +
                             ": face 1 has a negative count (-1) for list 'vertex_indices'");
}

TEST(ParsePlyErrors, NanAndInfCoordinates) {
  El v = square_vertices();
  v.rows[2][1] = std::numeric_limits<double>::quiet_NaN();
  const std::string le = make_ply(Fmt::kLittle, {v, square_faces()});
  EXPECT_EQ(error_of(le).rfind(
                "m.ply: byte " + std::to_string(data_start(le) + 24) + ": vertex 2 has a non-finite coordinate (", 0),
            0u)
      << error_of(le);
  const std::string be = make_ply(Fmt::kBig, {v, square_faces()});
  EXPECT_EQ(error_of(be).rfind(
                "m.ply: byte " + std::to_string(data_start(be) + 24) + ": vertex 2 has a non-finite coordinate (", 0),
            0u)
      << error_of(be);
  v.rows[2][1] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(error_of(make_ply(Fmt::kAscii, {v, square_faces()})),
            "m.ply: line 12: vertex 2 has a non-finite coordinate (1.000000, inf, 0.500000)");
  // A double too large for float is infinite once read.
  El d = square_vertices({"double x", "double y", "double z"});
  d.rows[0][0] = 1e300;
  EXPECT_NE(error_of(make_ply(Fmt::kLittle, {d, square_faces()})).find("vertex 0 has a non-finite coordinate (inf"),
            std::string::npos);
}

TEST(ParsePlyErrors, UnknownFormat) {
  std::string s = make_ply(Fmt::kLittle, {square_vertices(), square_faces()});
  s.replace(s.find("binary_little_endian"), 20, "binary_middle_endian");
  EXPECT_EQ(error_of(s),
            "m.ply: line 2: unknown PLY format 'binary_middle_endian' (expected ascii, binary_little_endian or "
            "binary_big_endian)");
}

TEST(ParsePlyErrors, UnknownPropertyType) {
  EXPECT_EQ(error_of(make_ply(Fmt::kAscii, {square_vertices({"float16 x", "float y", "float z"}), square_faces()})),
            "m.ply: line 4: unknown property type 'float16'");
  EXPECT_EQ(error_of(make_ply(Fmt::kAscii, {square_vertices(), square_faces("list byte int vertex_indices")})),
            "m.ply: line 8: unknown property type 'byte'");
}

TEST(ParsePlyErrors, MissingCoordinate) {
  El v{"vertex", {"float x", "float y", "float w"}, {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}};
  EXPECT_EQ(error_of(make_ply(Fmt::kLittle, {v, square_faces()})),
            "m.ply: line 3: element 'vertex' has no property 'z'");
}

TEST(ParsePlyErrors, FloatListCountType) {
  EXPECT_EQ(error_of(make_ply(Fmt::kLittle, {square_vertices(), square_faces("list float int vertex_indices")})),
            "m.ply: line 8: list 'vertex_indices' has count type float; a list count must be an integer type");
  EXPECT_EQ(error_of(make_ply(Fmt::kLittle, {square_vertices(), square_faces("list uchar double vertex_indices")})),
            "m.ply: line 7: face property 'vertex_indices' has item type double; vertex indices must be integers");
}

TEST(ParsePlyErrors, EmptyMesh) {
  El no_vertices{"vertex", {"float x", "float y", "float z"}, {}};
  EXPECT_EQ(error_of(make_ply(Fmt::kLittle, {no_vertices, square_faces()})),
            "m.ply: line 3: empty mesh: the header declares 0 vertices");
  El no_faces{"face", {"list uchar int vertex_indices"}, {}};
  EXPECT_EQ(error_of(make_ply(Fmt::kAscii, {square_vertices(), no_faces})),
            "m.ply: line 7: empty mesh: the header declares 0 faces");
  EXPECT_EQ(error_of(make_ply(Fmt::kAscii, {square_vertices()})),
            "m.ply: line 7: empty mesh: the header declares no 'face' element (a point cloud, not a surface)");
}

TEST(ParsePlyErrors, BadMagic) {
  std::string s = make_ply(Fmt::kLittle, {square_vertices(), square_faces()});
  s[2] = 'x';
  EXPECT_EQ(error_of(s), "m.ply: line 1: not a PLY file: it does not begin with the line \"ply\"");
  EXPECT_EQ(error_of(""), "m.ply: line 1: not a PLY file: it does not begin with the line \"ply\"");
}

TEST(ParsePlyErrors, HeaderWithoutEndHeader) {
  std::string s = make_ply(Fmt::kLittle, {square_vertices(), square_faces()});
  EXPECT_EQ(error_of(s.substr(0, s.find("end_header"))),
            "m.ply: line 9: the header has no end_header line (the file is truncated or not a PLY file)");
  s.replace(s.find("end_header"), 10, "end_heade_");
  EXPECT_EQ(error_of(s), "m.ply: line 9: unknown header line starting with 'end_heade_'");
}

TEST(ParsePlyErrors, AbsurdPolygonCount) {
  El faces{"face", {"list uint int vertex_indices"}, {{3, 0, 1, 2}}};
  std::string s = make_ply(Fmt::kLittle, {square_vertices(), faces});
  const std::uint32_t absurd = (1u << 20) + 1;
  std::memcpy(&s[data_start(s) + 48], &absurd, 4);
  EXPECT_EQ(error_of(s),
            "m.ply: byte " + std::to_string(data_start(s) + 48) +
                ": face 0 declares 1048577 vertices, more than the 1048576 a polygon may have (a corrupt count?)");
}

TEST(ParsePlyErrors, FaceWithFewerThanThreeVertices) {
  El faces{"face", {"list uchar int vertex_indices"}, {{3, 0, 1, 2}, {2, 0, 1}, {6, 0, 1, 2, 3, 0, 1}}};
  const std::string le = make_ply(Fmt::kLittle, {square_vertices(), faces});
  EXPECT_EQ(error_of(le), "m.ply: byte " + std::to_string(data_start(le) + 48 + 13) +
                              ": face 1 has 2 vertices; a face needs at least 3");
  EXPECT_EQ(error_of(make_ply(Fmt::kAscii, {square_vertices(), faces})),
            "m.ply: line 15: face 1 has 2 vertices; a face needs at least 3");
}

TEST(ParsePlyErrors, AsciiBadValueAndWrongValueCount) {
  std::string s = make_ply(Fmt::kAscii, {square_vertices(), square_faces()});
  std::string bad = s;
  bad.replace(bad.find("1 0 0\n"), 5, "1 abc 0");
  EXPECT_EQ(error_of(bad), "m.ply: line 11: vertex 1: 'abc' is not a valid float value for property 'y'");
  std::string big = s;
  big.replace(big.find("3 0 1 2\n"), 7, "3 0 1 256");
  big.replace(big.find("list uchar int"), 14, "list uchar uchar");
  EXPECT_EQ(error_of(big), "m.ply: line 14: face 0: '256' is not a valid uchar value for property 'vertex_indices'");
  std::string extra = s;
  extra.replace(extra.find("1 0 0\n"), 5, "1 0 0 9");
  EXPECT_EQ(error_of(extra), "m.ply: line 11: vertex 1 has more values than the 3 properties the header declares");
  std::string fewer = s;
  fewer.replace(fewer.find("1 0 0\n"), 5, "1 0");
  EXPECT_EQ(error_of(fewer), "m.ply: line 11: vertex 1 ends before the values of property 'z'");
  EXPECT_EQ(error_of(s + "0 0 0\n"),
            "m.ply: line 16: data after the last element (do the header's counts match the data?)");
}

// Every prefix of a valid file is an error, never a partial mesh or a crash (run under ASan in CI).
void expect_every_prefix_fails(const std::string& s) {
  ASSERT_TRUE(parse(s)) << parse(s).error().message();
  for (std::size_t n = 0; n < s.size(); ++n) {
    const std::string prefix = s.substr(0, n);
    auto r = parse(prefix);
    EXPECT_FALSE(r) << "prefix of " << n << " of " << s.size() << " bytes was accepted";
    if (!r) {
      EXPECT_EQ(r.error().path, "m.ply");
      EXPECT_FALSE(r.error().location.empty());
    }
  }
}

TEST(ParsePlyErrors, EveryTruncatedBinaryPrefixIsAnError) {
  El faces{"face", {"list uchar int vertex_indices"}, {{3, 0, 1, 2}, {4, 0, 1, 2, 3}, {3, 0, 2, 3}}};
  El edge{"edge", {"int a", "list uchar float w"}, {{1, 2, 0.5, 0.25}}};
  El v{"vertex",
       {"float x", "float y", "float z", "uchar red"},
       {{0, 0, 0, 1}, {1, 0, 0, 2}, {1, 1, 0.5, 3}, {0, 1, -2.25, 4}}};
  expect_every_prefix_fails(make_ply(Fmt::kLittle, {v, faces, edge}));
  expect_every_prefix_fails(make_ply(Fmt::kBig, {square_vertices(), faces}));
}

TEST(ParsePlyErrors, EveryTruncatedAsciiPrefixIsAnError) {
  El faces{"face", {"list uchar int vertex_indices"}, {{3, 0, 1, 2}, {4, 0, 1, 2, 3}, {3, 0, 2, 3}}};
  expect_every_prefix_fails(make_ply(Fmt::kAscii, {square_vertices(), faces}));
}

// Random byte changes: the reader may accept or reject, but what it accepts is a valid mesh.
TEST(ParsePlyErrors, MutatedFilesNeverYieldInvalidMeshes) {
  El faces{"face", {"list uchar int vertex_indices"}, {{3, 0, 1, 2}, {4, 0, 1, 2, 3}, {3, 0, 2, 3}}};
  std::mt19937 rng(1234);
  for (Fmt f : kAllFormats) {
    const std::string valid = make_ply(f, {square_vertices(), faces});
    for (int trial = 0; trial < 1500; ++trial) {
      std::string s = valid;
      const int changes = 1 + static_cast<int>(rng() % 3);
      for (int k = 0; k < changes; ++k) s[rng() % s.size()] = static_cast<char>(rng() % 256);
      auto r = parse(s);
      if (!r) continue;
      ASSERT_GT(r->vertex_count(), 0u);
      ASSERT_GT(r->face_count(), 0u);
      for (float p : r->positions) ASSERT_TRUE(std::isfinite(p));
      for (std::uint32_t i : r->faces) ASSERT_LT(i, r->vertex_count());
    }
  }
}

TEST(ReadPly, MissingFileNamesThePath) {
  auto r = read_ply("/nonexistent/folder/mesh.ply");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message().rfind("/nonexistent/folder/mesh.ply: cannot open", 0), 0u);
}

// ---- the real reconstruction ----

TEST(ReadPlyShared, MonstreeCleanMeshMatchesItsReadme) {
  TANGIBLE_REQUIRE_SHARED("monstree/surface-L3-clean.ply");
  auto mesh = read_ply((test::shared_data() / "monstree/surface-L3-clean.ply").string());
  ASSERT_TRUE(mesh) << mesh.error().message();
  EXPECT_EQ(mesh->vertex_count(), 209289u);
  EXPECT_EQ(mesh->face_count(), 412332u);
  Vec3f lo = mesh->position(0);
  Vec3f hi = lo;
  for (VertexId v = 0; v < mesh->vertex_count(); ++v) {
    lo = lo.cwiseMin(mesh->position(v));
    hi = hi.cwiseMax(mesh->position(v));
  }
  const float tol = 1e-4f;
  EXPECT_NEAR(lo.x(), -4.42983f, tol);
  EXPECT_NEAR(lo.y(), -7.90856f, tol);
  EXPECT_NEAR(lo.z(), 5.23082f, tol);
  EXPECT_NEAR(hi.x(), 7.32632f, tol);
  EXPECT_NEAR(hi.y(), 3.52209f, tol);
  EXPECT_NEAR(hi.z(), 14.57905f, tol);
}

TEST(ReadPlyShared, MonstreeRawMeshCounts) {
  TANGIBLE_REQUIRE_SHARED("monstree/surface-L3.ply");
  auto mesh = read_mesh((test::shared_data() / "monstree/surface-L3.ply").string());
  ASSERT_TRUE(mesh) << mesh.error().message();
  EXPECT_EQ(mesh->vertex_count(), 337616u);
  EXPECT_EQ(mesh->face_count(), 673263u);
}

}  // namespace
}  // namespace tangible
