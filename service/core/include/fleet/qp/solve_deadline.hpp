#pragma once
// When a tick's QP work has to stop (real time: the safety filter's share of the
// control period). A default deadline never passes and reads no clock, so in-process
// and lockstep runs do exactly the work they did without one.
#include <chrono>
#include <limits>

namespace fleet {

/// A monotonic clock in seconds. Tests pass one that counts its calls, so that what a
/// deadline cuts is the same on every run.
using SolveClock = double (*)();

inline double steady_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

class SolveDeadline {
 public:
  SolveDeadline() = default;
  /// `budget_s` seconds from now on `clock`; a budget <= 0 (or not finite) is none.
  static SolveDeadline after(double budget_s, SolveClock clock = steady_seconds) {
    SolveDeadline d;
    if (budget_s > 0.0 && budget_s < std::numeric_limits<double>::infinity()) {
      d.clock_ = clock != nullptr ? clock : steady_seconds;
      d.at_ = d.clock_() + budget_s;
    }
    return d;
  }
  bool set() const { return clock_ != nullptr; }
  bool passed() const { return set() && clock_() >= at_; }
  /// Seconds left (<= 0 once passed; infinite when none).
  double remaining() const { return set() ? at_ - clock_() : std::numeric_limits<double>::infinity(); }

 private:
  SolveClock clock_ = nullptr;
  double at_ = std::numeric_limits<double>::infinity();
};

}  // namespace fleet
