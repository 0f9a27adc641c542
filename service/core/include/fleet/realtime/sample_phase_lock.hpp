#pragma once
// A real-time agent's sampling clock, locked to the coordinator's ticks. Each command
// reports how long the state it answers waited at the coordinator before the tick
// (AgentCommand.state_wait); the agent moves its next sample by `gain` times the
// difference to `target_wait`, at most `max_shift` (s) per period. With ticks on a
// fixed period the wait then obeys w' = w - gain (w - target_wait): it settles at the
// target for 0 < gain < 2, and a command answers a state that has just arrived
// instead of one that waited most of a period. Steady-clock seconds.
namespace fleet {

class SamplePhaseLock {
 public:
  SamplePhaseLock(double dt, double target_wait, double gain = 0.5, double max_shift_fraction = 0.25);

  /// The wait reported by the newest command (one per period counts).
  void observe_wait(double wait);
  /// When to sample next, given the last sample time; uses up the observed wait.
  double next_sample(double last_sample);

 private:
  double dt_, target_, gain_, max_shift_;
  double correction_ = 0.0;
};

}  // namespace fleet
