// The EXIF orientation of a photo: MVE's exif.blob and a JPEG's own APP1, through libexif.
#include "tangible/io/exif.h"

#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../support/test_support.h"

namespace tangible {
namespace {

// An EXIF APP1 payload ("Exif\0\0", a little-endian TIFF header) whose IFD0 holds only the
// orientation tag, as the shared scene's blobs do.
std::string exif_payload(std::uint16_t orientation) {
  std::string p("Exif\0\0II*\0\x08\0\0\0", 14);
  p += std::string("\x01\x00", 2);                          // one entry
  p += std::string("\x12\x01\x03\x00\x01\x00\x00\x00", 8);  // tag 0x0112, SHORT, count 1
  p += static_cast<char>(orientation & 0xFF);
  p += static_cast<char>(orientation >> 8);
  p += std::string("\0\0\0\0\0\0", 6);  // value padding, no next IFD
  return p;
}

std::string mve_blob(const std::string& payload, std::uint64_t size) {
  std::string b("\x89MVE_BLOB\n", 10);
  for (int i = 0; i < 8; ++i) b += static_cast<char>((size >> (8 * i)) & 0xFF);
  return b + payload;
}

TEST(ExifOrientation, ReadsMveBlobs) {
  test::TempDir dir;
  for (const int o : {1, 3, 6, 8}) {
    const std::string payload = exif_payload(static_cast<std::uint16_t>(o));
    test::write_text_file(dir.file("exif.blob"), mve_blob(payload, payload.size()));
    const Expected<std::uint8_t> read = read_mve_exif_orientation(dir.file("exif.blob"));
    ASSERT_TRUE(read.has_value()) << read.error().message();
    EXPECT_EQ(*read, o);
  }
  test::write_text_file(dir.file("none.blob"), mve_blob("Exif", 4));  // no orientation: as stored
  EXPECT_EQ(*read_mve_exif_orientation(dir.file("none.blob")), 1);
}

TEST(ExifOrientation, AHostileBlobIsAnErrorNamingTheByte) {
  test::TempDir dir;
  const std::string payload = exif_payload(6);
  test::write_text_file(dir.file("big.blob"), mve_blob(payload, std::uint64_t{1} << 62));
  const Expected<std::uint8_t> big = read_mve_exif_orientation(dir.file("big.blob"));
  ASSERT_FALSE(big.has_value());
  EXPECT_EQ(big.error().message(), dir.file("big.blob") +
                                       ": byte 10: the blob says 4611686018427387904 bytes but "
                                       "the file holds 32 after its header");
  test::write_text_file(dir.file("not.blob"), "hello");
  const Expected<std::uint8_t> wrong = read_mve_exif_orientation(dir.file("not.blob"));
  ASSERT_FALSE(wrong.has_value());
  EXPECT_NE(wrong.error().message().find(": byte 0: not an MVE blob"), std::string::npos) << wrong.error().message();
}

TEST(ExifOrientation, ReadsAJpegsOwnApp1) {
  test::TempDir dir;
  const std::string payload = exif_payload(8);
  std::string jpeg("\xFF\xD8\xFF\xE1", 4);
  const std::size_t length = payload.size() + 2;
  jpeg += static_cast<char>(length >> 8);
  jpeg += static_cast<char>(length & 0xFF);
  jpeg += payload;
  jpeg += std::string("\xFF\xD9", 2);
  test::write_text_file(dir.file("photo.jpg"), jpeg);
  EXPECT_EQ(read_photo_exif_orientation(dir.file("photo.jpg")), 8);
  test::write_text_file(dir.file("photo.png"), "\x89PNG\r\n\x1a\n");
  EXPECT_EQ(read_photo_exif_orientation(dir.file("photo.png")), 1);
  EXPECT_EQ(read_photo_exif_orientation(dir.file("missing.jpg")), 1);
}

TEST(ExifOrientation, QuarterTurnsOfEachOrientation) {
  EXPECT_EQ(upright_quarter_turns(1), 0);
  EXPECT_EQ(upright_quarter_turns(6), 1);
  EXPECT_EQ(upright_quarter_turns(3), 2);
  EXPECT_EQ(upright_quarter_turns(8), 3);
  for (const int mirrored : {2, 4, 5, 7})
    EXPECT_FALSE(upright_quarter_turns(static_cast<std::uint8_t>(mirrored)).has_value());
}

}  // namespace
}  // namespace tangible
