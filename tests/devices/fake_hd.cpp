// A stand-in for OpenHaptics' libHD.so with just the HD API functions tangible resolves: its
// "scheduler" calls the callback every millisecond; the test sets positions and reads forces.
#include <atomic>
#include <chrono>
#include <thread>

namespace {
using Callback = unsigned int (*)(void*);
std::atomic<double> g_position[3];
std::atomic<double> g_force[3];
std::atomic<int> g_frames{0};
std::atomic<bool> g_in_frame{false}, g_force_enabled{false}, g_running{false};
Callback g_callback = nullptr;
void* g_user = nullptr;
std::thread g_scheduler;
struct ErrorInfo {
  unsigned int errorCode;
  int internalErrorCode;
  unsigned int hHD;
};
}  // namespace

extern "C" {
unsigned int hdInitDevice(const char*) { return 1; }
void hdDisableDevice(unsigned int) {}
void hdMakeCurrentDevice(unsigned int) {}
void hdBeginFrame(unsigned int) { g_in_frame = true; }
void hdEndFrame(unsigned int) {
  g_in_frame = false;
  ++g_frames;
}
void hdGetDoublev(unsigned int what, double* out) {
  if (what == 0x2050) {
    for (int i = 0; i < 3; ++i) out[i] = g_position[i].load();
  } else if (what == 0x2551) {  // usable workspace: min xyz, max xyz
    const double w[6] = {-100, -50, -40, 100, 50, 40};
    for (int i = 0; i < 6; ++i) out[i] = w[i];
  } else if (what == 0x2603) {
    *out = 2.5;
  } else if (what == 0x2602) {
    *out = 0.8;
  }
}
void hdGetIntegerv(unsigned int what, int* out) {
  if (what == 0x2000) *out = 1;
}
void hdSetDoublev(unsigned int what, const double* in) {
  if (what == 0x2700 && g_in_frame && g_force_enabled)
    for (int i = 0; i < 3; ++i) g_force[i] = in[i];
}
void hdEnable(unsigned int what) {
  if (what == 0x4000) g_force_enabled = true;
}
ErrorInfo hdGetError() { return {0, 0, 1}; }
unsigned long hdScheduleAsynchronous(Callback cb, void* user, unsigned short) {
  g_callback = cb;
  g_user = user;
  return 7;
}
void hdUnschedule(unsigned long) { g_callback = nullptr; }
void hdStartScheduler() {
  g_running = true;
  g_scheduler = std::thread([] {
    while (g_running) {
      if (g_callback != nullptr) g_callback(g_user);
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
}
void hdStopScheduler() {
  g_running = false;
  if (g_scheduler.joinable()) g_scheduler.join();
}

// For the test.
void fake_hd_set_position(double x, double y, double z) {
  g_position[0] = x;
  g_position[1] = y;
  g_position[2] = z;
}
double fake_hd_force(int i) { return g_force[i].load(); }
int fake_hd_frames() { return g_frames.load(); }
}
