// A stand-in for Force Dimension's libdhd.so with just the DHD functions tangible resolves: one
// omega.3 whose stylus follows a script (or a position the test sets), and a record of every
// force sent. The script presses along DHD's -x (away from the user) over one second: from
// x = +4 mm to x = -4 mm, y = z = 0, starting at dhdOpen. Errors are per thread, as in the SDK.
// The control functions (fake_dhd_*) are for the test, which finds them with dlsym.
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>

namespace {
constexpr int kErrorNone = 0, kErrorCom = 2, kErrorNoDeviceFound = 5, kErrorNotOpen = 13;
const char* error_text(int e) {
  switch (e) {
    case kErrorNone: return "no error";
    case kErrorCom: return "communication error between the host and the device";
    case kErrorNoDeviceFound: return "no device found";
    case kErrorNotOpen: return "the device is not open";
    default: return "undocumented error";
  }
}
thread_local int t_error = kErrorNone;

std::atomic<int> g_device_count{1};
std::atomic<int> g_system_type{33};  // DHD_DEVICE_OMEGA3
std::atomic<double> g_max_force{-1.0};
std::atomic<bool> g_open{false}, g_force_enabled{false}, g_scripted{true};
std::atomic<double> g_position[3];
std::atomic<unsigned int> g_buttons{0};
std::atomic<std::int64_t> g_opened_ns{0};
std::atomic<double> g_force[3];
std::atomic<double> g_max_force_sent{0.0};
std::atomic<int> g_forces{0}, g_nonzero_forces{0}, g_positions{0}, g_opens{0}, g_closes{0};
std::atomic<int> g_fail_after{-1};  // calls that still succeed before every call fails (-1: never)

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

bool link_up() {
  int left = g_fail_after.load();
  if (left < 0) return true;
  while (left > 0 && !g_fail_after.compare_exchange_weak(left, left - 1)) {}
  if (left > 0) return true;
  t_error = kErrorCom;
  return false;
}
}  // namespace

extern "C" {
int dhdGetDeviceCount() {
  if (g_device_count.load() <= 0) t_error = kErrorNoDeviceFound;
  return g_device_count.load();
}
int dhdOpen() {
  if (g_device_count.load() <= 0) {
    t_error = kErrorNoDeviceFound;
    return -1;
  }
  g_open = true;
  g_opened_ns = now_ns();
  ++g_opens;
  return 0;
}
int dhdClose(char) {
  g_open = false;
  ++g_closes;
  return 0;
}
int dhdGetSystemType(char) { return g_system_type.load(); }
const char* dhdGetSystemName(char) { return g_system_type.load() == 60 ? "falcon" : "omega.3"; }
int dhdEnableForce(unsigned char on, char) {
  if (!g_open.load()) {
    t_error = kErrorNotOpen;
    return -1;
  }
  g_force_enabled = on != 0;
  return 0;
}
double dhdGetMaxForce(char) { return g_max_force.load(); }
int dhdGetPosition(double* x, double* y, double* z, char) {
  if (!g_open.load()) {
    t_error = kErrorNotOpen;
    return -1;
  }
  if (!link_up()) return -1;
  ++g_positions;
  if (g_scripted.load()) {
    const double t = std::fmin(1.0, static_cast<double>(now_ns() - g_opened_ns.load()) * 1e-9);
    *x = 0.004 - 0.008 * t;
    *y = 0.0;
    *z = 0.0;
  } else {
    *x = g_position[0].load();
    *y = g_position[1].load();
    *z = g_position[2].load();
  }
  return 0;
}
unsigned int dhdGetButtonMask(char) { return g_buttons.load(); }
int dhdSetForce(double fx, double fy, double fz, char) {
  if (!g_open.load()) {
    t_error = kErrorNotOpen;
    return -1;
  }
  if (!link_up()) return -1;
  const double f[3] = {fx, fy, fz};
  for (int i = 0; i < 3; ++i) g_force[i] = g_force_enabled.load() ? f[i] : 0.0;
  const double n = std::sqrt(fx * fx + fy * fy + fz * fz);
  if (n > g_max_force_sent.load()) g_max_force_sent = n;
  ++g_forces;
  if (n > 0.0) ++g_nonzero_forces;
  return 0;
}
int dhdErrorGetLast() { return t_error; }
const char* dhdErrorGetLastStr() { return error_text(t_error); }
const char* dhdErrorGetStr(int e) { return error_text(e); }

// For the test.
void fake_dhd_reset() {
  g_device_count = 1;
  g_system_type = 33;
  g_max_force = -1.0;
  g_open = false;
  g_force_enabled = false;
  g_scripted = true;
  g_buttons = 0;
  g_max_force_sent = 0.0;
  g_forces = 0;
  g_nonzero_forces = 0;
  g_positions = 0;
  g_opens = 0;
  g_closes = 0;
  g_fail_after = -1;
  for (int i = 0; i < 3; ++i) {
    g_position[i] = 0.0;
    g_force[i] = 0.0;
  }
}
void fake_dhd_set_device_count(int n) { g_device_count = n; }
void fake_dhd_set_system_type(int type) { g_system_type = type; }
void fake_dhd_set_max_force(double f) { g_max_force = f; }
// A fixed position in metres (DHD frame) instead of the script.
void fake_dhd_set_position(double x, double y, double z) {
  g_scripted = false;
  g_position[0] = x;
  g_position[1] = y;
  g_position[2] = z;
}
void fake_dhd_set_buttons(unsigned int mask) { g_buttons = mask; }
// The next n position or force calls succeed, then every one fails (the USB link is gone).
void fake_dhd_fail_after(int n) { g_fail_after = n; }
double fake_dhd_force(int i) { return g_force[i].load(); }
double fake_dhd_max_force_sent() { return g_max_force_sent.load(); }
int fake_dhd_forces() { return g_forces.load(); }
int fake_dhd_nonzero_forces() { return g_nonzero_forces.load(); }
int fake_dhd_positions() { return g_positions.load(); }
int fake_dhd_is_open() { return g_open.load() ? 1 : 0; }
int fake_dhd_force_enabled() { return g_force_enabled.load() ? 1 : 0; }
int fake_dhd_opens() { return g_opens.load(); }
int fake_dhd_closes() { return g_closes.load(); }
}
