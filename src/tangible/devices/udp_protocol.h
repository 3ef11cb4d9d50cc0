// The little UDP protocol between tangible and a device bridge (docs/udp-protocol.md): one
// 32-byte little-endian datagram per tick each way, with version byte, sequence and timestamp.
#pragma once

#include <array>
#include <cstdint>
#include <span>

namespace tangible::udp {

inline constexpr std::uint8_t kVersion = 1;
inline constexpr std::size_t kPacketBytes = 32;
inline constexpr std::uint16_t kDefaultPort = 47811;

enum class PacketType : std::uint8_t {
  kState = 1,  // device -> tangible: position (mm), buttons
  kForce = 2,  // tangible -> device: force (N), the state sequence it answers
};

// Layout (offsets in bytes, all little-endian):
//   0 u8 version (1)   1 u8 type   2 u16 flags (0)   4 u32 sequence   8 u64 timestamp_ns
//  16 f32 x  20 f32 y  24 f32 z (state: position mm; force: force N)
//  28 u32 extra (state: button bits; force: sequence of the last state received)
struct Packet {
  PacketType type = PacketType::kState;
  std::uint16_t flags = 0;
  std::uint32_t sequence = 0;
  std::uint64_t timestamp_ns = 0;  // the sender's monotonic clock
  std::array<float, 3> xyz{};
  std::uint32_t extra = 0;
};

enum class DecodeError : std::uint8_t { kNone = 0, kBadSize, kBadVersion, kBadType, kNotFinite };
const char* to_string(DecodeError e);

void encode(const Packet& packet, std::array<std::uint8_t, kPacketBytes>& out) noexcept;
DecodeError decode(std::span<const std::uint8_t> bytes, Packet& out) noexcept;

// true when sequence `a` is after `b` (wrap-around safe: serial number arithmetic, RFC 1982).
inline bool sequence_after(std::uint32_t a, std::uint32_t b) noexcept { return static_cast<std::int32_t>(a - b) > 0; }

// The hold-then-fade rule both ends apply to what they receive: on a tick without a fresh
// packet the last value is held for `hold_ticks`, then faded linearly to zero over
// `fade_ticks`; when packets come back the gain climbs back at the same rate.
class FadeGate {
 public:
  FadeGate(std::uint32_t hold_ticks = 1, std::uint32_t fade_ticks = 20) : hold_(hold_ticks), fade_(fade_ticks) {}
  // Call once per tick: `fresh` says whether `value` is new this tick. Returns what to use.
  std::array<float, 3> apply(bool fresh, const std::array<float, 3>& value) noexcept {
    const float step = fade_ > 0 ? 1.0f / static_cast<float>(fade_) : 1.0f;
    if (fresh) {
      missed_ = 0;
      held_ = value;
      gain_ = gain_ + step < 1.0f ? gain_ + step : 1.0f;
      if (!started_) gain_ = 1.0f;  // nothing to fade back from at the very start
      started_ = true;
    } else {
      ++missed_;
      if (missed_ > hold_) {
        const float faded = 1.0f - static_cast<float>(missed_ - hold_) * step;
        gain_ = faded < gain_ ? (faded > 0.0f ? faded : 0.0f) : gain_;
      }
    }
    return {held_[0] * gain_, held_[1] * gain_, held_[2] * gain_};
  }
  std::uint32_t missed() const noexcept { return missed_; }
  float gain() const noexcept { return gain_; }

 private:
  std::uint32_t hold_, fade_;
  std::uint32_t missed_ = 0;
  float gain_ = 0.0f;
  bool started_ = false;
  std::array<float, 3> held_{};
};

}  // namespace tangible::udp
