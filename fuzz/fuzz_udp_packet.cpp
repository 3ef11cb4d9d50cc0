// libFuzzer target: the UDP device packet decoder (devices/udp_protocol.h). A decoded packet
// is finite and encodes back to the bytes it came from.
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "fuzz_check.h"
#include "tangible/devices/udp_protocol.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tangible;
  udp::Packet packet;
  const udp::DecodeError e = udp::decode({data, size}, packet);
  TANGIBLE_FUZZ_CHECK(udp::to_string(e) != nullptr);
  if (e != udp::DecodeError::kNone) return 0;
  TANGIBLE_FUZZ_CHECK(size == udp::kPacketBytes);
  for (const float x : packet.xyz) TANGIBLE_FUZZ_CHECK(std::isfinite(x));
  std::array<std::uint8_t, udp::kPacketBytes> again{};
  udp::encode(packet, again);
  TANGIBLE_FUZZ_CHECK(std::memcmp(again.data(), data, udp::kPacketBytes) == 0);
  return 0;
}
