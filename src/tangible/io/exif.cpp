#include "tangible/io/exif.h"

#include <libexif/exif-data.h>

#include <cstring>
#include <limits>

#include "tangible/core/file_io.h"

namespace tangible {
namespace {

constexpr char kMveBlobSignature[10] = {'\x89', 'M', 'V', 'E', '_', 'B', 'L', 'O', 'B', '\n'};

}  // namespace

std::uint8_t exif_orientation_of(std::span<const std::byte> data) {
  if (data.empty() || data.size() > std::numeric_limits<unsigned int>::max()) return 1;
  ExifData* exif = exif_data_new_from_data(reinterpret_cast<const unsigned char*>(data.data()),
                                           static_cast<unsigned int>(data.size()));
  if (exif == nullptr) return 1;
  std::uint8_t orientation = 1;
  if (ExifEntry* entry = exif_content_get_entry(exif->ifd[EXIF_IFD_0], EXIF_TAG_ORIENTATION);
      entry != nullptr && entry->format == EXIF_FORMAT_SHORT && entry->components >= 1 && entry->data != nullptr) {
    const ExifShort value = exif_get_short(entry->data, exif_data_get_byte_order(exif));
    if (value >= 1 && value <= 8) orientation = static_cast<std::uint8_t>(value);
  }
  exif_data_unref(exif);
  return orientation;
}

Expected<std::uint8_t> read_mve_exif_orientation(const std::string& path) {
  Expected<MappedFile> file = MappedFile::open(path);
  if (!file) return file.error();
  const std::span<const std::byte> bytes = file->bytes();
  if (bytes.size() < sizeof kMveBlobSignature + 8 ||
      std::memcmp(bytes.data(), kMveBlobSignature, sizeof kMveBlobSignature) != 0)
    return Error{path, "byte 0", "not an MVE blob (expected the signature \\x89MVE_BLOB\\n and a size)"};
  std::uint64_t size = 0;
  std::memcpy(&size, bytes.data() + sizeof kMveBlobSignature, 8);  // little-endian, as MVE writes it
  const std::uint64_t payload_at = sizeof kMveBlobSignature + 8;
  if (size > bytes.size() - payload_at)
    return Error{path, "byte " + std::to_string(sizeof kMveBlobSignature),
                 "the blob says " + std::to_string(size) + " bytes but the file holds " +
                     std::to_string(bytes.size() - payload_at) + " after its header"};
  return exif_orientation_of(bytes.subspan(payload_at, size));
}

std::uint8_t read_photo_exif_orientation(const std::string& path) {
  Expected<MappedFile> file = MappedFile::open(path);
  if (!file) return 1;
  const std::span<const std::byte> bytes = file->bytes();
  // Only a JPEG carries EXIF where libexif looks (APP1 after SOI).
  if (bytes.size() < 4 || bytes[0] != std::byte{0xFF} || bytes[1] != std::byte{0xD8}) return 1;
  return exif_orientation_of(bytes);
}

std::optional<int> upright_quarter_turns(std::uint8_t orientation) {
  switch (orientation) {
    case 1: return 0;
    case 6: return 1;
    case 3: return 2;
    case 8: return 3;
    default: return std::nullopt;
  }
}

}  // namespace tangible
