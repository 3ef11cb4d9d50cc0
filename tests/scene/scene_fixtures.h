// Small scenes made in code for the scene tests: meta.ini text, photo headers, MVE folders.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "../support/test_support.h"
#include "tangible/io/scene_data.h"

namespace tangible::test {

// The 33 bytes of a PNG that stb_image's header scan accepts: signature and IHDR.
inline std::string png_header(std::uint32_t width, std::uint32_t height) {
  std::string s("\x89PNG\r\n\x1a\n", 8);
  s += std::string("\0\0\0\x0d", 4) + "IHDR";
  for (std::uint32_t v : {width, height})
    for (int shift = 24; shift >= 0; shift -= 8) s.push_back(static_cast<char>((v >> shift) & 0xFF));
  s += std::string("\x08\x02\0\0\0", 5);  // 8 bit RGB, no interlace
  s += std::string("\0\0\0\0", 4);        // CRC (not read by a header scan)
  return s;
}

inline std::string format_number(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

// A meta.ini as sfmrecon writes it.
inline std::string mve_meta(std::uint32_t id, const std::string& name, double focal, const Eigen::Matrix3d& r,
                            const Eigen::Vector3d& t, double k1 = 0.01, double k2 = -0.02, double aspect = 1,
                            double ppx = 0.5, double ppy = 0.5) {
  std::string s = "# MVE view meta data is stored in INI-file syntax.\n\n[camera]\n";
  s += "focal_length = " + format_number(focal) + "\n";
  s += "pixel_aspect = " + format_number(aspect) + "\n";
  s += "principal_point = " + format_number(ppx) + " " + format_number(ppy) + "\n";
  s += "radial_distortion = " + format_number(k1) + " " + format_number(k2) + "\n";
  s += "rotation =";
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) s += " " + format_number(r(i, j));
  s += "\ntranslation = " + format_number(t.x()) + " " + format_number(t.y()) + " " + format_number(t.z()) + "\n";
  s += "\n[view]\nid = " + std::to_string(id) + "\nname = " + name + "\n";
  return s;
}

inline Eigen::Matrix3d rotation_about(const Eigen::Vector3d& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

// Writes views/view_NNNN.mve/{meta.ini, undistorted.png} under `root`.
inline void write_mve_view(const std::filesystem::path& root, std::uint32_t folder_index, const std::string& meta,
                           std::uint32_t width = 640, std::uint32_t height = 480, bool with_image = true) {
  char name[32];
  std::snprintf(name, sizeof name, "view_%04u.mve", folder_index);
  const std::filesystem::path dir = root / "views" / name;
  std::filesystem::create_directories(dir);
  write_text_file((dir / "meta.ini").string(), meta);
  if (with_image) write_text_file((dir / "undistorted.png").string(), png_header(width, height));
}

}  // namespace tangible::test
