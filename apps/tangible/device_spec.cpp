#include "device_spec.h"

#include <iostream>

#include "tangible/devices/dhd_device.h"
#include "tangible/devices/mouse_device.h"
#include "tangible/devices/openhaptics_device.h"
#include "tangible/devices/sim_device.h"
#include "tangible/devices/udp_device.h"
#include "tangible/io/csv.h"

namespace tangible::cli {

Expected<std::unique_ptr<Device>> make_device(const std::string& spec, const DeviceMapping& mapping, DeviceUse use,
                                              bool writes_trace) {
  if (spec == "mouse") {
    if (use == DeviceUse::kHeadless) return make_error("--device mouse needs the viewer's window (tangible view)");
    return std::unique_ptr<Device>(std::make_unique<MouseDevice>());
  }
  if (spec.rfind("sim:", 0) == 0) {
    const std::string path = spec.substr(4);
    Expected<Trajectory> t = read_trajectory_csv(path);
    if (!t) return t.error();
    for (const std::string& w : trajectory_warnings(*t, path, writes_trace))
      std::cerr << "tangible: warning: " << w << "\n";
    SimDeviceOptions options;
    options.script = std::move(*t);
    if (options.script.frame == TrajectoryFrame::kWorld) {  // world units: through the view's mapping
      for (Vec3f& p : options.script.points) p = mapping.device_from_world(p);
      options.script.frame = TrajectoryFrame::kDevice;
    }
    return std::unique_ptr<Device>(std::make_unique<SimDevice>(std::move(options)));
  }
  if (spec.rfind("udp:", 0) == 0) {
    const std::string port = spec.substr(4);
    unsigned long value = 0;
    std::size_t used = 0;
    try {
      value = std::stoul(port, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != port.size() || port.empty() || value == 0 || value > 65535) {
      return make_error("--device " + spec + ": the port must be a number from 1 to 65535");
    }
    UdpDeviceOptions options;
    options.port = static_cast<std::uint16_t>(value);
    return std::unique_ptr<Device>(std::make_unique<UdpDevice>(options));
  }
  if (spec == "openhaptics") return std::unique_ptr<Device>(std::make_unique<OpenHapticsDevice>());
  if (spec == "dhd") return std::unique_ptr<Device>(std::make_unique<DhdDevice>());
  return make_error("--device " + spec + std::string(": expected ") + (use == DeviceUse::kWindow ? "mouse, " : "") +
                    "sim:TRAJECTORY.csv, udp:PORT, openhaptics or dhd");
}

}  // namespace tangible::cli
