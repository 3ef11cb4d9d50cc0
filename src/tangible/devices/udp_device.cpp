#include "tangible/devices/udp_device.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <utility>

namespace tangible {
namespace udp {

const char* to_string(DecodeError e) {
  switch (e) {
    case DecodeError::kNone: return "ok";
    case DecodeError::kBadSize: return "wrong size";
    case DecodeError::kBadVersion: return "unknown version";
    case DecodeError::kBadType: return "unknown type";
    case DecodeError::kNotFinite: return "NaN or Inf";
  }
  return "?";
}

namespace {
void put_u16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
void put_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void put_u64(std::uint8_t* p, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
std::uint16_t get_u16(const std::uint8_t* p) { return static_cast<std::uint16_t>(p[0] | (p[1] << 8)); }
std::uint32_t get_u32(const std::uint8_t* p) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(p[i]) << (8 * i);
  return v;
}
std::uint64_t get_u64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}
}  // namespace

void encode(const Packet& packet, std::array<std::uint8_t, kPacketBytes>& out) noexcept {
  std::uint8_t* p = out.data();
  p[0] = kVersion;
  p[1] = static_cast<std::uint8_t>(packet.type);
  put_u16(p + 2, packet.flags);
  put_u32(p + 4, packet.sequence);
  put_u64(p + 8, packet.timestamp_ns);
  for (int i = 0; i < 3; ++i) {
    std::uint32_t bits;
    std::memcpy(&bits, &packet.xyz[static_cast<std::size_t>(i)], 4);
    put_u32(p + 16 + 4 * i, bits);
  }
  put_u32(p + 28, packet.extra);
}

DecodeError decode(std::span<const std::uint8_t> bytes, Packet& out) noexcept {
  if (bytes.size() != kPacketBytes) return DecodeError::kBadSize;
  const std::uint8_t* p = bytes.data();
  if (p[0] != kVersion) return DecodeError::kBadVersion;
  if (p[1] != static_cast<std::uint8_t>(PacketType::kState) && p[1] != static_cast<std::uint8_t>(PacketType::kForce))
    return DecodeError::kBadType;
  out.type = static_cast<PacketType>(p[1]);
  out.flags = get_u16(p + 2);
  out.sequence = get_u32(p + 4);
  out.timestamp_ns = get_u64(p + 8);
  for (int i = 0; i < 3; ++i) {
    const std::uint32_t bits = get_u32(p + 16 + 4 * i);
    std::memcpy(&out.xyz[static_cast<std::size_t>(i)], &bits, 4);
    if (!std::isfinite(out.xyz[static_cast<std::size_t>(i)])) return DecodeError::kNotFinite;
  }
  out.extra = get_u32(p + 28);
  return DecodeError::kNone;
}

}  // namespace udp

namespace {

Status set_nonblocking(int fd, const std::string& who) {
  const int flags = fcntl(fd, F_GETFL, 0);
  if (flags < 0 || fcntl(fd, F_SETFL, flags | O_NONBLOCK) != 0) {
    return make_error(who + ": cannot make the socket non-blocking: " + std::strerror(errno));
  }
  return {};
}

// steady_clock is CLOCK_MONOTONIC on POSIX systems: the servo loop's time base.
std::uint64_t now_ns() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
          .count());
}

}  // namespace

UdpDevice::UdpDevice(UdpDeviceOptions options)
    : options_(std::move(options)), gate_(options_.hold_ticks, options_.fade_ticks) {}

UdpDevice::~UdpDevice() { close(); }

Status UdpDevice::open() {
  close();
  const std::string who = name();
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(options_.port);
  if (inet_pton(AF_INET, options_.bind_address.c_str(), &addr.sin_addr) != 1) {
    return make_error(who + ": '" + options_.bind_address + "' is not an IPv4 address");
  }
  fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd_ < 0) return make_error(who + ": cannot create a UDP socket: " + std::strerror(errno));
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    const int e = errno;
    ::close(fd_);
    fd_ = -1;
    return make_error(who + ": cannot listen on " + options_.bind_address + ":" + std::to_string(options_.port) + ": " +
                      std::strerror(e));
  }
  if (Status s = set_nonblocking(fd_, who); !s) {
    close();
    return s;
  }
  sockaddr_in bound{};
  socklen_t len = sizeof bound;
  getsockname(fd_, reinterpret_cast<sockaddr*>(&bound), &len);
  bound_port_ = ntohs(bound.sin_port);
  if (options_.port == 0) options_.port = bound_port_;
  have_sequence_ = false;
  peer_known_.store(false);
  last_ = DeviceState{};
  gate_ = udp::FadeGate(options_.hold_ticks, options_.fade_ticks);
  missed_ = 0;
  return {};
}

void UdpDevice::close() noexcept {
  if (fd_ < 0) return;
  if (peer_known()) {  // a last zero force, so the bridge does not wait for its fade
    udp::Packet packet;
    packet.type = udp::PacketType::kForce;
    packet.sequence = ++force_sequence_;
    packet.timestamp_ns = now_ns();
    packet.extra = last_sequence_;
    std::array<std::uint8_t, udp::kPacketBytes> bytes;
    udp::encode(packet, bytes);
    ::sendto(fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&peer_), peer_len_);
  }
  ::close(fd_);
  fd_ = -1;
}

void UdpDevice::read(DeviceState& out) noexcept {
  fresh_ = false;
  if (fd_ >= 0) {
    std::array<std::uint8_t, 64> buffer;
    while (true) {
      sockaddr_storage from{};
      socklen_t from_len = sizeof from;
      const ssize_t n = ::recvfrom(fd_, buffer.data(), buffer.size(), 0, reinterpret_cast<sockaddr*>(&from), &from_len);
      if (n < 0) break;  // EAGAIN: drained (or an error: treated as nothing received)
      udp::Packet packet;
      if (udp::decode(std::span<const std::uint8_t>(buffer.data(), static_cast<std::size_t>(n)), packet) !=
              udp::DecodeError::kNone ||
          packet.type != udp::PacketType::kState) {
        bad_.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      if (have_sequence_ && !udp::sequence_after(packet.sequence, last_sequence_)) {
        late_.fetch_add(1, std::memory_order_relaxed);  // older than one already used
        continue;
      }
      if (have_sequence_ && packet.sequence - last_sequence_ > 1)
        lost_.fetch_add(packet.sequence - last_sequence_ - 1, std::memory_order_relaxed);
      have_sequence_ = true;
      last_sequence_ = packet.sequence;
      last_.position_mm = Vec3f(packet.xyz[0], packet.xyz[1], packet.xyz[2]);
      last_.buttons = packet.extra;
      last_.valid = true;
      std::memcpy(&peer_, &from, sizeof from);
      peer_len_ = from_len;
      fresh_ = true;
    }
  }
  if (fresh_) {
    missed_ = 0;
    readings_.fetch_add(1, std::memory_order_relaxed);
    if (!peer_known_.load(std::memory_order_relaxed)) peer_known_.store(true, std::memory_order_release);
    silent_.store(false, std::memory_order_relaxed);
  } else {
    ++missed_;
    missed_ticks_.fetch_add(1, std::memory_order_relaxed);
    if (missed_ == options_.silence_ticks && last_.valid) {
      silent_.store(true, std::memory_order_relaxed);
      silent_episodes_.fetch_add(1, std::memory_order_relaxed);
    }
  }
  out = last_;
  out.fresh = fresh_;
}

void UdpDevice::write(const DeviceCommand& command) noexcept {
  const std::array<float, 3> wanted{command.force_N.x(), command.force_N.y(), command.force_N.z()};
  const std::array<float, 3> force = gate_.apply(fresh_, wanted);
  if (fd_ < 0 || !peer_known_.load(std::memory_order_relaxed)) return;
  udp::Packet packet;
  packet.type = udp::PacketType::kForce;
  packet.sequence = ++force_sequence_;
  packet.timestamp_ns = now_ns();
  packet.xyz = force;
  packet.extra = last_sequence_;
  std::array<std::uint8_t, udp::kPacketBytes> bytes;
  udp::encode(packet, bytes);
  ::sendto(fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&peer_), peer_len_);
}

DeviceStats UdpDevice::stats() const noexcept {
  DeviceStats s;
  s.readings = readings_.load(std::memory_order_relaxed);
  s.missed_ticks = missed_ticks_.load(std::memory_order_relaxed);
  s.lost_packets = lost_.load(std::memory_order_relaxed);
  s.late_packets = late_.load(std::memory_order_relaxed);
  s.bad_packets = bad_.load(std::memory_order_relaxed);
  s.silent_episodes = silent_episodes_.load(std::memory_order_relaxed);
  s.silent = silent_.load(std::memory_order_relaxed);
  return s;
}

std::string UdpDevice::no_state_hint() const {
  const std::string port = std::to_string(bound_port_);
  return "is the bridge (or tangible-device-sim --port " + port + ") running and sending to " + options_.bind_address +
         ":" + port + "?";
}

UdpDeviceEndpoint::~UdpDeviceEndpoint() {
  if (fd_ >= 0) ::close(fd_);
}

UdpDeviceEndpoint::UdpDeviceEndpoint(UdpDeviceEndpoint&& o) noexcept { *this = std::move(o); }

UdpDeviceEndpoint& UdpDeviceEndpoint::operator=(UdpDeviceEndpoint&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(o.fd_, -1);
    sequence_ = o.sequence_;
    have_sequence_ = o.have_sequence_;
    last_force_sequence_ = o.last_force_sequence_;
    last_echo_ = o.last_echo_;
    sent_ = o.sent_;
    received_ = o.received_;
    lost_ = o.lost_;
    gate_ = o.gate_;
  }
  return *this;
}

Expected<UdpDeviceEndpoint> UdpDeviceEndpoint::connect(const std::string& host, std::uint16_t port,
                                                       std::uint32_t hold_ticks, std::uint32_t fade_ticks) {
  const std::string who = "udp " + host + ":" + std::to_string(port);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(port);
  if (inet_pton(AF_INET, host.c_str(), &addr.sin_addr) != 1) {
    return make_error(who + ": '" + host + "' is not an IPv4 address");
  }
  UdpDeviceEndpoint e;
  e.fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (e.fd_ < 0) return make_error(who + ": cannot create a UDP socket: " + std::strerror(errno));
  if (::connect(e.fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    return make_error(who + ": cannot connect: " + std::strerror(errno));
  }
  if (Status s = set_nonblocking(e.fd_, who); !s) return s.error();
  e.gate_ = udp::FadeGate(hold_ticks, fade_ticks);
  return e;
}

bool UdpDeviceEndpoint::send_state(const Vec3f& position_mm, std::uint32_t buttons) noexcept {
  udp::Packet packet;
  packet.type = udp::PacketType::kState;
  packet.sequence = ++sequence_;
  packet.timestamp_ns = now_ns();
  packet.xyz = {position_mm.x(), position_mm.y(), position_mm.z()};
  packet.extra = buttons;
  std::array<std::uint8_t, udp::kPacketBytes> bytes;
  udp::encode(packet, bytes);
  const bool ok = ::send(fd_, bytes.data(), bytes.size(), 0) == static_cast<ssize_t>(bytes.size());
  if (ok) ++sent_;
  return ok;
}

Vec3f UdpDeviceEndpoint::receive_force(bool* fresh_out) noexcept {
  bool fresh = false;
  std::array<float, 3> latest{};
  std::array<std::uint8_t, 64> buffer;
  while (true) {
    const ssize_t n = ::recv(fd_, buffer.data(), buffer.size(), 0);
    if (n < 0) break;  // drained; ECONNREFUSED (nobody listening yet) also ends here
    udp::Packet packet;
    if (udp::decode(std::span<const std::uint8_t>(buffer.data(), static_cast<std::size_t>(n)), packet) !=
            udp::DecodeError::kNone ||
        packet.type != udp::PacketType::kForce)
      continue;
    if (have_sequence_ && !udp::sequence_after(packet.sequence, last_force_sequence_)) continue;
    if (have_sequence_ && packet.sequence - last_force_sequence_ > 1)
      lost_ += packet.sequence - last_force_sequence_ - 1;
    have_sequence_ = true;
    last_force_sequence_ = packet.sequence;
    last_echo_ = packet.extra;
    latest = packet.xyz;
    fresh = true;
    ++received_;
  }
  if (fresh_out != nullptr) *fresh_out = fresh;
  const std::array<float, 3> f = gate_.apply(fresh, latest);
  return {f[0], f[1], f[2]};
}

}  // namespace tangible
