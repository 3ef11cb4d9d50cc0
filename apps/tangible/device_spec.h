// The --device option of `run` and `view`: "mouse" (the viewer only), "sim:TRAJECTORY.csv",
// "udp:PORT", "openhaptics" or "dhd" (a Force Dimension device), made into a Device.
#pragma once

#include <memory>
#include <string>

#include "tangible/core/expected.h"
#include "tangible/devices/device.h"
#include "tangible/haptics/device_mapping.h"

namespace tangible::cli {

enum class DeviceUse { kHeadless, kWindow };

// A world-frame trajectory (header t_ms,x,y,z) goes through `mapping` into device mm; its
// warnings (times in seconds, a trace over 1 GB when `writes_trace`) go to stderr.
Expected<std::unique_ptr<Device>> make_device(const std::string& spec, const DeviceMapping& mapping, DeviceUse use,
                                              bool writes_trace = false);

}  // namespace tangible::cli
