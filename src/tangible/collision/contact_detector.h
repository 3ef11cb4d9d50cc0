// The collision response a servo tick uses: the god-object proxy (the default), or the
// paper's hybrid detector (Fig. 5, Algorithm 1) for comparison.
#pragma once

#include <cstdint>
#include <optional>

#include "tangible/collision/god_object.h"
#include "tangible/collision/hybrid_detector.h"

namespace tangible {

enum class CollisionResponse : std::uint8_t {
  kGodObject = 0,  // the proxy only moves along checked segments (god_object.h)
  kPaper = 1,      // Fig. 5 and Algorithm 1 as written (hybrid_detector.h): it can pop through
};
const char* to_string(CollisionResponse response);

struct CollisionOptions {
  CollisionResponse response = CollisionResponse::kGodObject;
  GodObjectOptions god_object;
};

// One of the two, chosen at construction; a branch per call, no virtual dispatch. The same
// contract as each: detect() is noexcept and allocates nothing. One per servo thread.
class ContactDetector {
 public:
  ContactDetector(const HapticMesh& mesh, const UniformGrid& grid, const CollisionOptions& options = {});

  void reset(const Vec3f& hip) noexcept { god_ ? god_->reset(hip) : paper_->reset(hip); }
  ContactReport detect(const Vec3f& hip) noexcept { return god_ ? god_->detect(hip) : paper_->detect(hip); }
  void warm(const Vec3f& predicted_hip) noexcept { god_ ? god_->warm(predicted_hip) : paper_->warm(predicted_hip); }
  bool in_contact() const { return god_ ? god_->in_contact() : paper_->in_contact(); }
  Vec3f proxy() const { return god_ ? god_->proxy() : paper_->proxy(); }
  Vec3f last_hip() const { return god_ ? god_->last_hip() : paper_->last_hip(); }
  CollisionResponse response() const { return god_ ? CollisionResponse::kGodObject : CollisionResponse::kPaper; }

 private:
  std::optional<GodObject> god_;
  std::optional<HybridDetector> paper_;
};

}  // namespace tangible
