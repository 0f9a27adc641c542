#include "fleet/realtime/participant_lease.hpp"

#include <algorithm>
#include <chrono>

namespace fleet {

StopWatcher::StopWatcher(double period) : period_(period), thread_([this] { watch(); }) {}

StopWatcher::~StopWatcher() {
  {
    std::lock_guard<std::mutex> lock(m_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

double StopWatcher::take() {
  std::lock_guard<std::mutex> lock(m_);
  const double longest = longest_;
  longest_ = 0.0;
  return longest;
}

void StopWatcher::watch() {
  using Clock = std::chrono::steady_clock;
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(period_));
  std::unique_lock<std::mutex> lock(m_);
  while (!stop_) {
    const Clock::time_point due = Clock::now() + period;
    if (cv_.wait_until(lock, due, [this] { return stop_; })) break;
    const double late = std::chrono::duration<double>(Clock::now() - due).count();
    longest_ = std::max(longest_, late);
  }
}

}  // namespace fleet
