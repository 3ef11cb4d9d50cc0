#include "tangible/devices/dhd_device.h"

#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <type_traits>

namespace tangible {
namespace {

// From the Force Dimension SDK reference (dhdc.h): only what this file uses. Every call takes
// the device ID last (a char; -1 is the default device in the SDK's C++ default arguments).
constexpr int kDhdOn = 1;
constexpr int kDhdOff = 0;
constexpr int kDhdTimeGuard = 1;  // dhdGetPosition: nothing new was fetched, the values are the last ones
// Device types (DHD_DEVICE_*).
constexpr int kDhd3Dof = 31, kDhdOmega = 32, kDhdOmega3 = 33, kDhdOmega33 = 34, kDhdOmega331 = 35, kDhdOmega33Left = 36,
              kDhdOmega331Left = 37, kDhdFalcon = 60, kDhd6Dof = 61, kDhd6Dof500 = 62, kDhdDelta3 = 63, kDhdDelta6 = 64,
              kDhdSigma331 = 104, kDhdSigma331Left = 105, kDhdSigma33p = 106, kDhdSigma33pLeft = 107;

// What each family can do (CHAI3D's cDeltaDevice specifications): the workspace as a box of
// +-radius about the origin, peak force, and the stiffness it renders stably.
struct Spec {
  const char* family;
  float radius_mm;
  float max_force_N;
  float stiffness_N_per_mm;
};
Spec spec_for(int type) noexcept {
  switch (type) {
    case kDhd3Dof:
    case kDhd6Dof:
    case kDhd6Dof500:
    case kDhdDelta3:
    case kDhdDelta6: return {"delta", 150.0f, 20.0f, 5.0f};
    case kDhdFalcon: return {"falcon", 40.0f, 8.0f, 3.0f};
    case kDhdSigma331:
    case kDhdSigma331Left:
    case kDhdSigma33p:
    case kDhdSigma33pLeft: return {"sigma", 90.0f, 12.0f, 4.0f};
    case kDhdOmega:
    case kDhdOmega3:
    case kDhdOmega33:
    case kDhdOmega331:
    case kDhdOmega33Left:
    case kDhdOmega331Left:
    default: return {"omega", 75.0f, 12.0f, 5.0f};  // CHAI3D's default too
  }
}

// DHD (x toward the user, y right, z up) -> tangible (x right, y up, z toward the user).
Vec3f tangible_from_dhd(double x, double y, double z) noexcept {
  return Vec3f(static_cast<float>(y), static_cast<float>(z), static_cast<float>(x));
}

}  // namespace

struct DhdDevice::Api {
  int (*dhdGetDeviceCount)() = nullptr;
  int (*dhdOpen)() = nullptr;
  int (*dhdClose)(char) = nullptr;
  int (*dhdGetSystemType)(char) = nullptr;
  int (*dhdEnableForce)(unsigned char, char) = nullptr;
  int (*dhdGetPosition)(double*, double*, double*, char) = nullptr;
  int (*dhdSetForce)(double, double, double, char) = nullptr;
  unsigned int (*dhdGetButtonMask)(char) = nullptr;
  int (*dhdErrorGetLast)() = nullptr;
  const char* (*dhdErrorGetLastStr)() = nullptr;
  const char* (*dhdErrorGetStr)(int) = nullptr;
  // Optional (not in every SDK release).
  const char* (*dhdGetSystemName)(char) = nullptr;
  double (*dhdGetMaxForce)(char) = nullptr;

  std::string last_error() const {
    const char* s = dhdErrorGetLastStr();
    return s != nullptr && *s != '\0' ? s : "no reason given";
  }
};

DhdDevice::DhdDevice(DhdOptions options) : options_(std::move(options)) {}

DhdDevice::~DhdDevice() { close(); }

std::string DhdDevice::library_path() const {
  if (!options_.library.empty()) return options_.library;
  const char* env = std::getenv("TANGIBLE_DHD_LIBRARY");
  return env != nullptr && *env != '\0' ? env : "libdhd.so";
}

Status DhdDevice::open() {
  close();
  const std::string who = "dhd";
  const std::string path = library_path();
  // Kept loaded for the life of the process (RTLD_NODELETE, never dlclose'd), as libHD is:
  // the SDK runs its own USB thread.
  if (library_ == nullptr) library_ = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
  if (library_ == nullptr) {
    const char* why = dlerror();
    return make_error(who + ": " + path + " not found (" + (why ? why : "dlopen failed") +
                      "): install the Force Dimension SDK and put its lib folder on LD_LIBRARY_PATH, or set "
                      "TANGIBLE_DHD_LIBRARY to the library's path");
  }
  auto api = std::make_unique<Api>();
  std::string missing;
  const auto resolve = [&](auto& fn, const char* symbol, bool required) {
    void* p = dlsym(library_, symbol);
    if (p == nullptr && required) {
      if (!missing.empty()) missing += ", ";
      missing += symbol;
    }
    fn = reinterpret_cast<std::remove_reference_t<decltype(fn)>>(p);
  };
  resolve(api->dhdGetDeviceCount, "dhdGetDeviceCount", true);
  resolve(api->dhdOpen, "dhdOpen", true);
  resolve(api->dhdClose, "dhdClose", true);
  resolve(api->dhdGetSystemType, "dhdGetSystemType", true);
  resolve(api->dhdEnableForce, "dhdEnableForce", true);
  resolve(api->dhdGetPosition, "dhdGetPosition", true);
  resolve(api->dhdSetForce, "dhdSetForce", true);
  resolve(api->dhdGetButtonMask, "dhdGetButtonMask", true);
  resolve(api->dhdErrorGetLast, "dhdErrorGetLast", true);
  resolve(api->dhdErrorGetLastStr, "dhdErrorGetLastStr", true);
  resolve(api->dhdErrorGetStr, "dhdErrorGetStr", true);
  resolve(api->dhdGetSystemName, "dhdGetSystemName", false);
  resolve(api->dhdGetMaxForce, "dhdGetMaxForce", false);
  if (!missing.empty()) return make_error(who + ": " + path + " lacks the DHD API functions " + missing);

  const int count = api->dhdGetDeviceCount();
  if (count < 1) {
    return make_error(who + ": no Force Dimension device found (dhdGetDeviceCount: " + std::to_string(count) +
                      (count < 0 ? ", " + api->last_error() : std::string()) +
                      "): is it connected over USB and switched on, and may this user open it (the SDK's udev "
                      "rules)?");
  }
  const int id = api->dhdOpen();
  if (id < 0) return make_error(who + ": cannot open the Force Dimension device (" + api->last_error() + ")");
  id_ = static_cast<char>(id);
  system_type_ = api->dhdGetSystemType(id_);
  const Spec spec = spec_for(system_type_);
  const char* name = api->dhdGetSystemName != nullptr ? api->dhdGetSystemName(id_) : nullptr;
  model_ = name != nullptr && *name != '\0' ? name : spec.family;

  limits_ = DeviceLimits{};
  limits_.workspace_min_mm = Vec3f::Constant(-spec.radius_mm);
  limits_.workspace_max_mm = Vec3f::Constant(spec.radius_mm);
  limits_.reports_workspace = true;
  limits_.max_force_N = spec.max_force_N;
  if (api->dhdGetMaxForce != nullptr) {  // negative: the SDK sets no limit of its own
    const double sdk_limit = api->dhdGetMaxForce(id_);
    if (sdk_limit > 0) limits_.max_force_N = std::min(limits_.max_force_N, static_cast<float>(sdk_limit));
  }
  limits_.max_stiffness_N_per_mm = spec.stiffness_N_per_mm;

  last_position_mm_ = Vec3f::Zero();
  last_buttons_ = 0;
  has_position_ = false;
  errors_in_a_row_ = 0;
  failed_.store(false);
  last_error_.store(0);
  if (api->dhdSetForce(0.0, 0.0, 0.0, id_) < 0 || api->dhdEnableForce(static_cast<unsigned char>(kDhdOn), id_) < 0) {
    const std::string why = api->last_error();
    api->dhdClose(id_);
    return make_error(who + ": cannot enable forces on the " + model_ + " (" + why + ")");
  }
  api_ = std::move(api);
  open_ = true;
  return {};
}

void DhdDevice::close() noexcept {
  if (open_ && api_) {
    api_->dhdSetForce(0.0, 0.0, 0.0, id_);
    api_->dhdEnableForce(static_cast<unsigned char>(kDhdOff), id_);
    api_->dhdClose(id_);
  }
  open_ = false;
  api_.reset();
}

void DhdDevice::count_error() noexcept {
  errors_.fetch_add(1, std::memory_order_relaxed);
  last_error_.store(api_->dhdErrorGetLast(), std::memory_order_relaxed);
  if (++errors_in_a_row_ >= kFailAfterErrors && !failed()) {
    api_->dhdSetForce(0.0, 0.0, 0.0, id_);  // best effort: the link may be gone
    failed_.store(true, std::memory_order_release);
  }
}

void DhdDevice::read(DeviceState& out) noexcept {
  out.fresh = false;
  if (!open_ || failed()) {
    out.valid = false;
    missed_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  double x = 0, y = 0, z = 0;
  const int r = api_->dhdGetPosition(&x, &y, &z, id_);
  if (r < 0) {
    count_error();
  } else {
    errors_in_a_row_ = 0;
    last_position_mm_ = 1000.0f * tangible_from_dhd(x, y, z);
    last_buttons_ = api_->dhdGetButtonMask(id_);
    has_position_ = true;
    out.fresh = r != kDhdTimeGuard;
  }
  out.position_mm = last_position_mm_;
  out.buttons = last_buttons_;
  out.valid = has_position_ && !failed();
  (out.fresh ? readings_ : missed_).fetch_add(1, std::memory_order_relaxed);
}

void DhdDevice::write(const DeviceCommand& command) noexcept {
  if (!open_ || failed()) return;
  const Vec3f& f = command.force_N;  // tangible -> DHD: x <- z, y <- x, z <- y
  if (api_->dhdSetForce(f.z(), f.x(), f.y(), id_) < 0) {
    count_error();
  } else {
    forces_sent_.fetch_add(1, std::memory_order_relaxed);
  }
}

DeviceStats DhdDevice::stats() const noexcept {
  DeviceStats s;
  s.readings = readings_.load(std::memory_order_relaxed);
  s.missed_ticks = missed_.load(std::memory_order_relaxed);
  s.bad_packets = errors_.load(std::memory_order_relaxed);
  s.silent = failed();
  s.silent_episodes = failed() ? 1 : 0;
  return s;
}

std::string DhdDevice::condition() const {
  if (!failed()) return open_ ? std::string() : "not open";
  const int code = last_error_.load(std::memory_order_relaxed);
  const char* why = api_ ? api_->dhdErrorGetStr(code) : nullptr;
  return "the " + model_ + " stopped answering (" + (why != nullptr ? why : "error " + std::to_string(code)) +
         "): forces are off; check the USB cable and power, then start again";
}

}  // namespace tangible
