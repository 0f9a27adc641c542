#pragma once
// A real-time agent's sampling clock, locked to the coordinator's fixed tick grid.
// Each command reports how long the state it answers waited at the coordinator before
// the tick (AgentCommand.state_wait). When the answer to the newest state arrives
// (before the next sample is due), the agent moves that next sample by `gain` times
// the wait's error against `target_wait`, taken modulo the period (a state that
// waited almost a period had just missed a tick: it moves a little earlier, not most
// of a period later), at most `max_shift` per period. On a fixed grid the error then
// obeys e' = (1 - gain) e: it settles within a few periods, and a command answers a
// state that has just arrived instead of one that waited most of a period.
// The correction must use the newest state's wait: one period older (applied a period
// late) the loop overshoots and wraps round the period. Steady-clock seconds.
namespace fleet {

/// The wait a real-time agent aims its states at, s: enough to absorb this machine's
/// wake-up jitter (about a millisecond) so that a state rarely misses its tick.
inline constexpr double kTargetStateWait = 0.002;

/// Steps a late real-time agent takes at once to catch up with the clock (the world
/// does not wait for a slow process); later than that (suspended), it resynchronises.
inline constexpr int kMaxCatchUpSteps = 20;

/// How many steps are due at `now` for a sample scheduled at `next` (>= 1 when due).
inline int steps_due(double now, double next, double dt) {
  if (now < next) return 0;
  const double late = (now - next) / dt;
  return late >= kMaxCatchUpSteps ? kMaxCatchUpSteps + 1 : 1 + static_cast<int>(late);
}

class SamplePhaseLock {
 public:
  SamplePhaseLock(double dt, double target_wait, double gain = 0.5, double max_shift_fraction = 0.25);

  /// The sample after the one taken (scheduled) at `last_sample`, s: one period on.
  double next_sample(double last_sample) const { return last_sample + dt_; }
  /// ... corrected by the wait the coordinator reported for that sample's state.
  double next_sample(double last_sample, double wait) const;

 private:
  double dt_, target_, gain_, max_shift_;
};

}  // namespace fleet
