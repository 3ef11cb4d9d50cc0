#include "tangible/scene/view_prefetcher.h"

namespace tangible {

ViewPrefetcher::ViewPrefetcher(SceneSession& session) : session_(session), thread_([this] { run(); }) {}

ViewPrefetcher::~ViewPrefetcher() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    waiting_.clear();
  }
  wake_.notify_all();
  thread_.join();
}

void ViewPrefetcher::want(const std::vector<std::uint32_t>& views) {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    waiting_.assign(views.begin(), views.end());
  }
  wake_.notify_all();
}

void ViewPrefetcher::wait_idle() {
  std::unique_lock<std::mutex> lock(mutex_);
  idle_.wait(lock, [this] { return waiting_.empty() && !busy_; });
}

void ViewPrefetcher::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return stop_ || !waiting_.empty(); });
    if (stop_) return;
    const std::uint32_t view = waiting_.front();
    waiting_.pop_front();
    busy_ = true;
    lock.unlock();
    try {
      (void)session_.select_view(view);  // an error is the caller's own select_view's to report
    } catch (...) {
      // Out of memory while building ahead: the view is built again when it is selected.
    }
    lock.lock();
    busy_ = false;
    if (waiting_.empty()) idle_.notify_all();
  }
}

}  // namespace tangible
