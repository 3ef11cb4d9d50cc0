#include "tangible/io/scene_data.h"

namespace tangible {

const char* to_string(CameraModel model) {
  switch (model) {
    case CameraModel::kSimplePinhole: return "SIMPLE_PINHOLE";
    case CameraModel::kPinhole: return "PINHOLE";
    case CameraModel::kSimpleRadial: return "SIMPLE_RADIAL";
    case CameraModel::kRadial: return "RADIAL";
    case CameraModel::kOpenCv: return "OPENCV";
  }
  return "?";
}

const char* to_string(SceneFormat format) { return format == SceneFormat::kMve ? "mve" : "colmap"; }

}  // namespace tangible
