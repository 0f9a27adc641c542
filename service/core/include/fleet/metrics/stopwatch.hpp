#pragma once
// Wall-clock and calling-thread CPU time of a step, for per-tick statistics.
// The thread clock excludes other threads of the process (DDS, the daemon's I/O).
#include <chrono>
#include <ctime>

namespace fleet {

class Stopwatch {
 public:
  Stopwatch() : wall0_(std::chrono::steady_clock::now()), cpu0_(thread_cpu_seconds()) {}
  double wall_s() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count(); }
  double cpu_s() const { return thread_cpu_seconds() - cpu0_; }

  static double thread_cpu_seconds() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  }

 private:
  std::chrono::steady_clock::time_point wall0_;
  double cpu0_;
};

}  // namespace fleet
