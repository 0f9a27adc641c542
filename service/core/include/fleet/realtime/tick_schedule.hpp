#pragma once
// The coordinator's real-time tick clock and its budget: tick k is due at
// T_k = t0 + k dt (steady-clock seconds), a fixed grid that real-time agents lock
// their sampling to (SamplePhaseLock), so that their states arrive just before T_k.
// A tick may start up to `early_window` before T_k once every state of its period is
// in: the command then answers a state that has just arrived. The grid does not
// move with such a start, and the coordinator reports each state's wait against T_k,
// not against the start (when the reported wait followed the start, the agents'
// locks chased the start round the period). A tick that does not finish within its
// period (end > T_k + dt) is an overrun; periods that pass entirely during an overrun
// are skipped (counted as overruns, never made up in a burst).
// docs/wire-protocol.md, "Timing modes".
#include <cstdint>

namespace fleet {

struct TickTiming {
  std::uint64_t tick = 0;  ///< the tick that ran
  double scheduled = 0.0;  ///< T_k, s
  double late_s = 0.0;     ///< start - T_k (negative: started early)
  double compute_s = 0.0;  ///< end - start
  bool overran = false;    ///< end > T_k + dt
  int skipped = 0;         ///< whole periods dropped after this tick
};

class TickSchedule {
 public:
  /// dt: control period, s; early_window: how long before T_k a tick may start once
  /// every state of its period is in, s (0: never early).
  explicit TickSchedule(double dt, double early_window = 0.0);

  /// The first tick, `first_tick` (a restarted coordinator carries on the agents'
  /// numbering), is due at `now`.
  void start(double now, std::uint64_t first_tick = 0);
  /// Tick k is due from T_k on, and from T_k - early_window on when `all_states_in`.
  bool due(double now, bool all_states_in = false) const {
    return now >= next_ || (all_states_in && now >= next_ - early_);
  }
  double scheduled() const { return next_; }
  /// Moves the grid so that tick `tick` is due at `due_at` (a standby keeps the
  /// commander's numbering and phase, so that the robots' locks hold when it takes over).
  void follow(std::uint64_t tick, double due_at) {
    tick_ = tick;
    next_ = due_at;
  }
  std::uint64_t next_tick() const { return tick_; }
  /// Accounts the tick that started at `start` and ended at `end`; schedules the next.
  TickTiming finish(double start, double end);

  std::uint64_t ticks() const { return ticks_; }
  /// Ticks that overran plus periods skipped.
  std::uint64_t overruns() const { return overruns_; }
  /// On-time ticks over all periods (ticks plus skipped ones); 1 before any tick.
  double on_time_ratio() const;

 private:
  double dt_, early_;
  double next_ = 0.0;
  std::uint64_t tick_ = 0, ticks_ = 0, overruns_ = 0, periods_ = 0;
};

}  // namespace fleet
