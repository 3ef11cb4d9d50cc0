#include "tangible/core/types.h"

namespace tangible {

const char* to_string(PrimitiveKind kind) {
  switch (kind) {
    case PrimitiveKind::kFace: return "face";
    case PrimitiveKind::kEdge: return "edge";
    case PrimitiveKind::kVertex: return "vertex";
    case PrimitiveKind::kNone: break;
  }
  return "none";
}

}  // namespace tangible
