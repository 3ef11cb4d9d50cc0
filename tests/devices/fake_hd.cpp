// A stand-in for OpenHaptics' libHD.so with just the HD API functions tangible resolves, and
// the rules of the real one the tests hold tangible to:
// - a "scheduler" thread calls the callback every millisecond (or one tick per fake_hd_step()
//   in manual mode, or not at all while stalled) and drops it when it returns HD_CALLBACK_DONE;
// - frame calls (hdBeginFrame/hdEndFrame, the current position, buttons and force, the
//   calibration calls) must come from that thread, the current values inside a frame; each
//   breach is counted and the first one described (the tests expect none);
// - a frame's force is zero unless set in it, and is what the device "receives" at its end;
//   every frame's force is logged;
// - errors the test pushes wait on HD's error stack, which hdGetError pops one at a time (oldest
//   first); warm motors push HD_WARM_MOTORS at the end of every frame that carries a force;
// - calibration: HD_CALIBRATION_NEEDS_UPDATE becomes OK on hdUpdateCalibration;
//   HD_CALIBRATION_NEEDS_MANUAL_INPUT stays until the test puts the stylus in the inkwell;
// - the life-cycle calls are logged in order (hdInitDevice ... hdDisableDevice);
// - the usable workspace is -100,-50,-40 .. 100,50,40 mm, or the six numbers (min xyz, max xyz)
//   in $TANGIBLE_FAKE_HD_WORKSPACE, so that a test can give a tangible it runs another box.
// The control functions (fake_hd_*) are for the test, which finds them with dlsym.
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string>
#include <thread>

namespace {
using Callback = unsigned int (*)(void*);
struct ErrorInfo {
  unsigned int errorCode;
  int internalErrorCode;
  unsigned int hHD;
};
constexpr unsigned int kHandle = 1;
constexpr unsigned long kSchedule = 7;
constexpr unsigned int kWarmMotors = 0x0200;
constexpr unsigned int kCalibrationOk = 0x5000, kCalibrationNeedsUpdate = 0x5001, kCalibrationNeedsManualInput = 0x5002;
constexpr int kForceLogSize = 1 << 16;

std::mutex g_mutex;             // the error stack, the log and the first breach (a fake may lock)
constexpr int kMaxErrors = 64;  // a fixed ring, so the fake allocates nothing per tick either
ErrorInfo g_errors[kMaxErrors];
int g_error_head = 0, g_error_count = 0;
std::string g_log, g_violation;
std::atomic<int> g_violations{0};

std::atomic<double> g_position[3];
std::atomic<int> g_buttons{1};
std::atomic<double> g_force[3];  // the last frame's
std::atomic<double> g_force_log[kForceLogSize][3];
double g_frame_force[3] = {};  // scheduler thread: the frame being built
std::atomic<int> g_frames{0};
std::atomic<bool> g_in_frame{false}, g_force_enabled{false};
std::atomic<unsigned int> g_calibration{kCalibrationOk};
std::atomic<int> g_calibration_updates{0};
std::atomic<bool> g_warm_motors{false};
std::atomic<unsigned int> g_init_error{0};

Callback g_callback = nullptr;
void* g_user = nullptr;
std::atomic<bool> g_scheduled{false};
std::atomic<int> g_done{0};
std::thread g_scheduler;
std::atomic<std::thread::id> g_scheduler_id{};
std::atomic<bool> g_running{false}, g_manual{false}, g_stalled{false};
std::atomic<int> g_steps{0};

void log_call(const char* name) {
  std::lock_guard<std::mutex> lock(g_mutex);
  if (!g_log.empty()) g_log += ",";
  g_log += name;
}

void violation(const char* what, const char* how) {
  std::lock_guard<std::mutex> lock(g_mutex);
  if (g_violations.fetch_add(1) == 0) g_violation = std::string(what) + " " + how;
}

// A frame call: from the scheduler thread; `in_frame`: also between hdBeginFrame and hdEndFrame.
void check(const char* what, bool in_frame) {
  if (std::this_thread::get_id() != g_scheduler_id.load()) violation(what, "called outside the scheduler thread");
  if (in_frame && !g_in_frame.load()) violation(what, "called outside a frame");
}

void push_error(unsigned int code, int internal) {
  std::lock_guard<std::mutex> lock(g_mutex);
  if (g_error_count == kMaxErrors) return;
  g_errors[(g_error_head + g_error_count++) % kMaxErrors] = {code, internal, kHandle};
}

void run_tick() {
  if (!g_scheduled.load() || g_callback == nullptr) return;
  if (g_callback(g_user) == 0) {  // HD_CALLBACK_DONE: not called again
    g_scheduled = false;
    ++g_done;
  }
}
}  // namespace

extern "C" {
unsigned int hdInitDevice(const char*) {
  log_call("hdInitDevice");
  if (const unsigned int e = g_init_error.load(); e != 0) {
    push_error(e, 0);
    return 0xFFFFFFFFu;
  }
  return kHandle;
}
void hdDisableDevice(unsigned int) {
  log_call("hdDisableDevice");
  if (g_running.load()) violation("hdDisableDevice", "called while the scheduler runs");
}
void hdMakeCurrentDevice(unsigned int) {}
void hdBeginFrame(unsigned int) {
  check("hdBeginFrame", false);
  if (g_in_frame.exchange(true)) violation("hdBeginFrame", "called inside a frame");
  for (double& f : g_frame_force) f = 0.0;
}
void hdEndFrame(unsigned int) {
  check("hdEndFrame", false);
  if (!g_in_frame.exchange(false)) violation("hdEndFrame", "called without hdBeginFrame");
  const bool enabled = g_force_enabled.load();
  const int frame = g_frames.load();
  bool any = false;
  for (int i = 0; i < 3; ++i) {
    const double f = enabled ? g_frame_force[i] : 0.0;
    g_force[i] = f;
    g_force_log[frame % kForceLogSize][i] = f;
    any = any || f != 0.0;
  }
  g_frames = frame + 1;
  if (any && g_warm_motors.load()) push_error(kWarmMotors, 0);  // hot motors refuse a force
}
void hdGetDoublev(unsigned int what, double* out) {
  if (what == 0x2050) {  // HD_CURRENT_POSITION
    check("hdGetDoublev(HD_CURRENT_POSITION)", true);
    for (int i = 0; i < 3; ++i) out[i] = g_position[i].load();
  } else if (what == 0x2551) {  // HD_USABLE_WORKSPACE_DIMENSIONS: min xyz, max xyz
    double w[6] = {-100, -50, -40, 100, 50, 40};
    if (const char* env = std::getenv("TANGIBLE_FAKE_HD_WORKSPACE"); env != nullptr && *env != '\0') {
      double v[6];
      if (std::sscanf(env, "%lf,%lf,%lf,%lf,%lf,%lf", &v[0], &v[1], &v[2], &v[3], &v[4], &v[5]) == 6)
        std::memcpy(w, v, sizeof w);
    }
    for (int i = 0; i < 6; ++i) out[i] = w[i];
  } else if (what == 0x2603) {  // HD_NOMINAL_MAX_FORCE
    *out = 2.5;
  } else if (what == 0x2604) {  // HD_NOMINAL_MAX_CONTINUOUS_FORCE
    *out = 0.9;
  } else if (what == 0x2602) {  // HD_NOMINAL_MAX_STIFFNESS
    *out = 0.8;
  }
}
void hdGetIntegerv(unsigned int what, int* out) {
  if (what == 0x2000) {  // HD_CURRENT_BUTTONS
    check("hdGetIntegerv(HD_CURRENT_BUTTONS)", true);
    *out = g_buttons.load();
  } else if (what == 0x2555) {  // HD_CALIBRATION_STYLE: the Touch's inkwell
    *out = 1 << 2;
  }
}
void hdSetDoublev(unsigned int what, const double* in) {
  if (what == 0x2700) {  // HD_CURRENT_FORCE
    check("hdSetDoublev(HD_CURRENT_FORCE)", true);
    for (int i = 0; i < 3; ++i) g_frame_force[i] = in[i];
  }
}
void hdEnable(unsigned int what) {
  log_call("hdEnable");
  if (what == 0x4000) g_force_enabled = true;
}
ErrorInfo hdGetError() {
  std::lock_guard<std::mutex> lock(g_mutex);
  if (g_error_count == 0) return {0, 0, kHandle};
  const ErrorInfo e = g_errors[g_error_head];
  g_error_head = (g_error_head + 1) % kMaxErrors;
  --g_error_count;
  return e;
}
unsigned int hdCheckCalibration() {
  check("hdCheckCalibration", false);
  return g_calibration.load();
}
void hdUpdateCalibration(unsigned int) {
  check("hdUpdateCalibration", false);
  ++g_calibration_updates;
  unsigned int expected = kCalibrationNeedsUpdate;
  g_calibration.compare_exchange_strong(expected, kCalibrationOk);
}
unsigned long hdScheduleAsynchronous(Callback cb, void* user, unsigned short) {
  log_call("hdScheduleAsynchronous");
  g_callback = cb;
  g_user = user;
  g_scheduled = true;
  return kSchedule;
}
void hdUnschedule(unsigned long handle) {
  log_call("hdUnschedule");
  if (handle != kSchedule || !g_scheduled.load()) violation("hdUnschedule", "of a callback no longer scheduled");
  g_scheduled = false;
}
void hdStartScheduler() {
  log_call("hdStartScheduler");
  g_running = true;
  g_scheduler = std::thread([] {
    g_scheduler_id = std::this_thread::get_id();
    while (g_running.load()) {
      if (g_stalled.load()) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      } else if (g_manual.load()) {
        if (g_steps.load() > 0) {
          run_tick();
          --g_steps;
        } else {
          std::this_thread::sleep_for(std::chrono::microseconds(50));
        }
      } else {
        run_tick();
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
    }
    g_scheduler_id = std::thread::id{};
  });
}
void hdStopScheduler() {
  log_call("hdStopScheduler");
  g_running = false;
  if (g_scheduler.joinable()) g_scheduler.join();
}

// For the test.
void fake_hd_reset() {  // with the scheduler stopped
  std::lock_guard<std::mutex> lock(g_mutex);
  g_error_head = g_error_count = 0;
  g_log.clear();
  g_violation.clear();
  g_violations = 0;
  for (int i = 0; i < 3; ++i) {
    g_position[i] = 0.0;
    g_force[i] = 0.0;
  }
  for (auto& frame : g_force_log)
    for (auto& f : frame) f = 0.0;
  g_buttons = 1;
  g_frames = 0;
  g_force_enabled = false;
  g_calibration = kCalibrationOk;
  g_calibration_updates = 0;
  g_warm_motors = false;
  g_init_error = 0;
  g_done = 0;
  g_manual = false;
  g_stalled = false;
  g_steps = 0;
}
void fake_hd_set_position(double x, double y, double z) {
  g_position[0] = x;
  g_position[1] = y;
  g_position[2] = z;
}
double fake_hd_force(int i) { return g_force[i].load(); }
// The force sent in frame `frame` (0 = the first).
double fake_hd_force_at(int frame, int i) { return g_force_log[frame % kForceLogSize][i].load(); }
int fake_hd_frames() { return g_frames.load(); }
// Manual mode: the scheduler runs one tick per step instead of one per millisecond.
void fake_hd_set_manual(int on) { g_manual = on != 0; }
// Runs n ticks on the scheduler thread (manual mode); returns when they are done (0) or after
// a second (the number still to run).
int fake_hd_step(int n) {
  g_steps += n;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(1);
  while (g_steps.load() > 0 && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::microseconds(20));
  return g_steps.load();
}
void fake_hd_set_stalled(int on) { g_stalled = on != 0; }
void fake_hd_push_error(unsigned int code, int internal) { push_error(code, internal); }
int fake_hd_pending_errors() {
  std::lock_guard<std::mutex> lock(g_mutex);
  return g_error_count;
}
void fake_hd_set_warm_motors(int on) { g_warm_motors = on != 0; }
void fake_hd_set_init_error(unsigned int code) { g_init_error = code; }
void fake_hd_set_calibration(unsigned int state) { g_calibration = state; }
unsigned int fake_hd_calibration() { return g_calibration.load(); }
// The stylus goes into the inkwell: a device waiting for manual input can now be updated.
void fake_hd_inkwell() {
  unsigned int expected = kCalibrationNeedsManualInput;
  g_calibration.compare_exchange_strong(expected, kCalibrationNeedsUpdate);
}
int fake_hd_calibration_updates() { return g_calibration_updates.load(); }
int fake_hd_callbacks_done() { return g_done.load(); }
int fake_hd_violations() { return g_violations.load(); }
// Copies the first breach (or the call log) into out; returns its length.
int fake_hd_violation(char* out, int size) {
  std::lock_guard<std::mutex> lock(g_mutex);
  return std::snprintf(out, static_cast<std::size_t>(size), "%s", g_violation.c_str());
}
int fake_hd_log(char* out, int size) {
  std::lock_guard<std::mutex> lock(g_mutex);
  return std::snprintf(out, static_cast<std::size_t>(size), "%s", g_log.c_str());
}
}
