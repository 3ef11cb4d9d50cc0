// The EXIF orientation of a photo (TIFF tag 0x0112), read with Debian's libexif: 1 is the
// layout as stored; 3, 6 and 8 say the stored image must be turned 180, 90 clockwise or 90
// counter-clockwise to look upright (phones write 6 for a portrait photo); 2, 4, 5 and 7 are
// mirrored. MVE ignores the tag, so its cameras and images keep the stored layout.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "tangible/core/expected.h"

namespace tangible {

// From EXIF data (an APP1 payload starting "Exif\0\0", or a whole JPEG): 1 when it holds no
// valid orientation.
std::uint8_t exif_orientation_of(std::span<const std::byte> data);

// From MVE's exif.blob beside a view: the signature "\x89MVE_BLOB\n", a little-endian uint64
// byte count, then the EXIF payload. An error names the file and the byte offset.
Expected<std::uint8_t> read_mve_exif_orientation(const std::string& path);

// From a photo file's own EXIF (COLMAP's photos): 1 when it has none.
std::uint8_t read_photo_exif_orientation(const std::string& path);

// Quarter turns clockwise that make the stored image upright (0 to 3); none for a mirrored
// orientation.
std::optional<int> upright_quarter_turns(std::uint8_t orientation);

}  // namespace tangible
