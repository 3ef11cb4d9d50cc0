// Builds a SceneSession's views on a thread of its own, so that the views a user may switch
// to next (the walkthrough's neighbours) are ready when they do: with --haptics view and a
// relief, a view's model takes a noticeable part of a second to build the first time.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <thread>
#include <vector>

#include "tangible/scene/scene_session.h"

namespace tangible {

class ViewPrefetcher {
 public:
  // `session` must outlive the prefetcher; its select_view() runs on the prefetcher's thread
  // beside the caller's own calls (which SceneSession allows); the caller may not call
  // set_box() or set_haptics() while the prefetcher exists.
  explicit ViewPrefetcher(SceneSession& session);
  // Finishes the build under way, drops the views still waiting.
  ~ViewPrefetcher();
  ViewPrefetcher(const ViewPrefetcher&) = delete;
  ViewPrefetcher& operator=(const ViewPrefetcher&) = delete;

  // The views still waiting become these, built in this order (a view already built costs
  // nothing); an error building one is left for the caller's own select_view() to report.
  void want(const std::vector<std::uint32_t>& views);
  // Blocks until no view is waiting or being built.
  void wait_idle();

 private:
  void run();
  SceneSession& session_;
  std::mutex mutex_;
  std::condition_variable wake_, idle_;
  std::deque<std::uint32_t> waiting_;
  bool busy_ = false, stop_ = false;
  std::thread thread_;  // last: starts once the rest is ready
};

}  // namespace tangible
