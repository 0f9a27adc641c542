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

/// How long before its tick (T_k) a real-time agent aims its state to arrive, s: more
/// than this machine's wake-up jitter (p99 0.5-2 ms, `fleet_bench_dds --hop`) so that a
/// state rarely misses its tick. It costs little latency: a tick starts as soon as the
/// last state of its period is in (TickSchedule's early window).
inline constexpr double kTargetStateWait = 0.003;

/// Steps a late real-time agent takes at once to catch up with the clock (10 s): the
/// world does not wait for a slow process, its robot kept moving, and its plan says
/// how. Later than that (suspended) it resynchronises, and once at rest it takes the
/// coordinator's numbering again.
inline constexpr int kMaxCatchUpSteps = 200;

class SamplePhaseLock {
 public:
  SamplePhaseLock(double dt, double target_wait, double gain = 0.5, double max_shift_fraction = 0.25);

  /// The sample after the one taken (scheduled) at `last_sample`, s: one period on.
  double next_sample(double last_sample) const { return last_sample + dt_; }
  /// ... corrected by the wait the coordinator reported for that sample's state.
  /// `own_tick`: the tick that answered it carries the state's own tick number (the
  /// agent's numbering is the coordinator's). Then a whole period of waiting is not
  /// ambiguous: the state came a period early, and the error is taken as it is (at
  /// most `max_shift` per period) instead of modulo the period, which would see a
  /// period early as on time and keep the state waiting a period for ever.
  double next_sample(double last_sample, double wait, bool own_tick = false) const;

 private:
  double dt_, target_, gain_, max_shift_;
};

/// When a real-time agent (or a swarm process for all its agents) samples: one step
/// per period, moved by the phase lock, catching up steps that fell due while the
/// process was late. Steady-clock seconds.
class SampleClock {
 public:
  SampleClock(double dt, double target_wait) : dt_(dt), lock_(dt, target_wait) {}

  /// The first sample was taken at `now` (or the clock starts again from it).
  void start(double now);
  double next() const { return next_; }
  /// The coordinator reported `wait` for the newest sample's state: move the next one.
  void correct(double wait, bool own_tick = false) { next_ = lock_.next_sample(sampled_at_, wait, own_tick); }
  void set_target(double target_wait) { lock_ = SamplePhaseLock(dt_, target_wait); }
  /// The steps to take at `now` (0 when not due, at most kMaxCatchUpSteps); the clock
  /// moves past them, and starts again from `now` after a longer suspension.
  int take_due(double now);

 private:
  double dt_;
  SamplePhaseLock lock_;
  double sampled_at_ = 0.0, next_ = 0.0;
};

}  // namespace fleet
