#pragma once
// Where an agent can be when the coordinator has not heard from it for a while.
// A real-time agent drives the commands it holds for at most `drive_time` after the
// state it was last seen in (their validity, CommandValidity), then brakes on its
// own at full authority to rest (SimulatedAgent). Its distance from where it was
// seen is at most the path length of the fastest such motion: accelerate at alpha
// (up to v_max) for drive_time, then brake at alpha. That distance grows with the
// age of the state and stops growing once the agent must be at rest. The agent steps
// with a zero-order hold of period dt: its last braking step, at less than alpha,
// may carry it up to alpha dt^2 / 8 further than braking in continuous time, and it
// is at rest at the end of that step.
// docs/math.md, "Unheard agents". SI units: m, s, m/s, m/s^2.
namespace fleet {

struct TravelLimits {
  double max_accel = 1.0;  ///< alpha, m/s^2 (> 0)
  double max_speed = 0.5;  ///< v_max, m/s
  double dt = 0.05;        ///< the agent's control period, s
};

/// Largest distance from the last seen position `age` s after the state, for an agent
/// seen at `speed` m/s that may drive for `drive_time` s and then brakes.
double possible_travel(double speed, double age, double drive_time, const TravelLimits& limits);

/// The age after which it must be at rest (possible_travel no longer grows), s.
double must_have_stopped_after(double speed, double drive_time, const TravelLimits& limits);

}  // namespace fleet
