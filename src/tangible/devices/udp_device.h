// A haptic device on the other end of a UDP socket (loopback by default), speaking the
// protocol of udp_protocol.h: how any real device's SDK plugs in through a small bridge.
#pragma once

#include <netinet/in.h>
#include <sys/socket.h>

#include <atomic>
#include <cstdint>
#include <string>

#include "tangible/devices/device.h"
#include "tangible/devices/udp_protocol.h"

namespace tangible {

struct UdpDeviceOptions {
  std::string bind_address = "127.0.0.1";                // loopback: only programs on this machine
  std::uint16_t port = udp::kDefaultPort;                // 0: any free port (see UdpDevice::port())
  DeviceLimits limits = DeviceLimits::geomagic_touch();  // the bridged device's, told by the user
  std::uint32_t hold_ticks = 1;                          // a tick without a packet holds the last force this long
  std::uint32_t fade_ticks = 20;                         // then fades it to zero over this many ticks
  std::uint32_t silence_ticks = 100;                     // this many ticks without a packet: the device is silent
};

// tangible's side. read() drains every datagram that arrived since the last tick (non-blocking)
// and keeps the newest state by sequence number; older ones are counted late, gaps lost, bad
// ones bad. write() answers the address of the newest state with one force packet, through the
// FadeGate: a missed tick holds the last force one tick, then fades it to zero.
class UdpDevice final : public Device {
 public:
  explicit UdpDevice(UdpDeviceOptions options = {});
  ~UdpDevice() override;

  std::string name() const override { return "udp:" + std::to_string(options_.port); }
  Status open() override;
  void close() noexcept override;
  bool is_open() const noexcept override { return fd_ >= 0; }
  DeviceLimits limits() const override { return options_.limits; }
  void read(DeviceState& out) noexcept override;
  void write(const DeviceCommand& command) noexcept override;
  DeviceStats stats() const noexcept override;
  std::string network_protocol() const override { return "udp"; }
  std::string no_state_hint() const override;

  std::uint16_t port() const noexcept { return bound_port_; }  // after open()
  bool peer_known() const noexcept { return peer_known_.load(std::memory_order_acquire); }

 private:
  UdpDeviceOptions options_;
  int fd_ = -1;
  std::uint16_t bound_port_ = 0;
  sockaddr_storage peer_{};
  socklen_t peer_len_ = 0;
  std::atomic<bool> peer_known_{false};
  bool have_sequence_ = false;
  std::uint32_t last_sequence_ = 0;
  std::uint32_t force_sequence_ = 0;
  bool fresh_ = false;
  std::uint32_t missed_ = 0;
  DeviceState last_;
  udp::FadeGate gate_;
  std::atomic<std::uint64_t> readings_{0}, missed_ticks_{0}, lost_{0}, late_{0}, bad_{0}, silent_episodes_{0};
  std::atomic<bool> silent_{false};
};

// The device's side, for bridge programs (tangible-device-sim) and tests: sends states to
// tangible at host:port and receives forces, applying the same hold-then-fade rule.
class UdpDeviceEndpoint {
 public:
  UdpDeviceEndpoint() = default;
  ~UdpDeviceEndpoint();
  UdpDeviceEndpoint(UdpDeviceEndpoint&& other) noexcept;
  UdpDeviceEndpoint& operator=(UdpDeviceEndpoint&& other) noexcept;
  UdpDeviceEndpoint(const UdpDeviceEndpoint&) = delete;
  UdpDeviceEndpoint& operator=(const UdpDeviceEndpoint&) = delete;

  static Expected<UdpDeviceEndpoint> connect(const std::string& host, std::uint16_t port, std::uint32_t hold_ticks = 1,
                                             std::uint32_t fade_ticks = 20);

  // Sends one state packet (next sequence number, timestamp now). false if the send failed.
  bool send_state(const Vec3f& position_mm, std::uint32_t buttons) noexcept;
  // Skips a sequence number without sending (to simulate a lost packet).
  void skip_sequence() noexcept { ++sequence_; }
  // Once per tick: drains the force packets that arrived, returns the force to render through
  // the FadeGate; `fresh` (may be null) says whether a new one arrived.
  Vec3f receive_force(bool* fresh = nullptr) noexcept;

  std::uint64_t sent() const noexcept { return sent_; }
  std::uint64_t forces_received() const noexcept { return received_; }
  std::uint64_t forces_lost() const noexcept { return lost_; }
  std::uint32_t last_echo() const noexcept { return last_echo_; }

 private:
  int fd_ = -1;
  std::uint32_t sequence_ = 0;
  bool have_sequence_ = false;
  std::uint32_t last_force_sequence_ = 0;
  std::uint32_t last_echo_ = 0;
  std::uint64_t sent_ = 0, received_ = 0, lost_ = 0;
  udp::FadeGate gate_;
};

}  // namespace tangible
