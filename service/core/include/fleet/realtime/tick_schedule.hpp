#pragma once
// The coordinator's real-time tick clock and its budget: tick k is due at
// T_k = t0 + k dt (steady-clock seconds), a fixed grid that real-time agents lock
// their sampling to (SamplePhaseLock), so that a command answers a state that has just
// arrived. (Starting a tick early once every state is in was tried: it made the tick
// time depend on the agents' phases, and their locks chased it round the period.) A tick that does not finish within its period (end > T_k + dt)
// is an overrun; periods that pass entirely during an overrun are skipped (counted as
// overruns, never made up in a burst). docs/wire-protocol.md, "Timing modes".
#include <cstdint>

namespace fleet {

struct TickTiming {
  std::uint64_t tick = 0;  ///< the tick that ran
  double scheduled = 0.0;  ///< T_k, s
  double late_s = 0.0;     ///< start - T_k
  double compute_s = 0.0;  ///< end - start
  bool overran = false;    ///< end > T_k + dt
  int skipped = 0;         ///< whole periods dropped after this tick
};

class TickSchedule {
 public:
  /// dt: control period, s.
  explicit TickSchedule(double dt);

  void start(double now);
  /// Tick k is due from T_k on.
  bool due(double now) const { return now >= next_; }
  double scheduled() const { return next_; }
  std::uint64_t next_tick() const { return tick_; }
  /// Accounts the tick that started at `start` and ended at `end`; schedules the next.
  TickTiming finish(double start, double end);

  std::uint64_t ticks() const { return ticks_; }
  /// Ticks that overran plus periods skipped.
  std::uint64_t overruns() const { return overruns_; }
  /// On-time ticks over all periods (ticks plus skipped ones); 1 before any tick.
  double on_time_ratio() const;

 private:
  double dt_;
  double next_ = 0.0;
  std::uint64_t tick_ = 0, ticks_ = 0, overruns_ = 0, periods_ = 0;
};

}  // namespace fleet
