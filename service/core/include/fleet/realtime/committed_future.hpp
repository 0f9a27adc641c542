#pragma once
// Committed futures: what a real-time robot will do if it never hears from the
// coordinator again. A robot always follows one plan: from its anchor step on, an
// acceleration u through step `last`, then braking to rest (braking_acceleration),
// every step within its own limits (within_limits). It takes a new plan only at that
// plan's anchor step, and only when its state there is the one the plan was computed
// for (docs/math.md, "Real time: committed futures"). So what it does from any state
// on is one deterministic trajectory per plan it may still take, each ending at rest,
// and the coordinator can check a new plan against every one of them.
// Ticks are the coordinator's tick numbers (tick t is time t dt); world frame, SI units.
#include <cstdint>
#include <vector>

#include "fleet/dynamics/double_integrator.hpp"
#include "fleet/geometry/aabb.hpp"
#include "fleet/geometry/wall_map.hpp"

namespace fleet {

struct Plan {
  std::uint64_t id = 0;      ///< the coordinator tick that issued it (0: none yet)
  std::uint64_t anchor = 0;  ///< the first step it drives
  Vec2 u{0.0, 0.0};          ///< m/s^2, applied (within the limits) on steps anchor .. last
  std::uint64_t last = 0;    ///< the last step with u; from last + 1 on the robot brakes
  /// No plan: the robot brakes (a robot that never held a command).
  static Plan none() { return {0, 1, Vec2::Zero(), 0}; }
  bool drives(std::uint64_t t) const { return last >= anchor && t >= anchor && t <= last; }
};

struct RobotLimits {
  double max_accel = 1.0;  ///< alpha, m/s^2
  double max_speed = 0.5;  ///< v_max, m/s
  double dt = 0.05;        ///< s
};

/// The acceleration a robot at velocity v applies on step t under plan p.
Vec2 plan_acceleration(const Plan& p, std::uint64_t t, const Vec2& v, const RobotLimits& l);

/// How close two states must be for a robot to take a plan computed for the other (m, m/s):
/// the robot and the coordinator integrate with the same code, so equal up to rounding.
inline constexpr double kPlanStateTolerance = 1e-9;
bool same_state(const AgentState& a, const AgentState& b);

/// A robot's trajectory from state `s` at tick `start` under plan `p`, to rest.
class Future {
 public:
  Future() = default;
  Future(std::uint64_t start, const AgentState& s, const Plan& p, const RobotLimits& l, double radius);

  std::uint64_t start() const { return start_; }
  /// The first tick from which it is at rest for good.
  std::uint64_t rest() const { return start_ + states_.size() - 1; }
  /// Its state at tick t >= start (the rest state after rest()).
  const AgentState& at(std::uint64_t t) const;
  /// The acceleration it applies over [t, t + 1) (zero at rest).
  Vec2 acceleration(std::uint64_t t) const;
  double radius() const { return radius_; }
  /// Every point its disc covers, between ticks too (its positions grown by its radius
  /// and by the most an arc leaves its chord, |w| dt^2 / 8), m.
  const Aabb& bounds() const { return bounds_; }
  const Plan& plan() const { return plan_; }

 private:
  std::uint64_t start_ = 0;
  std::vector<AgentState> states_;  ///< ticks start .. rest
  std::vector<Vec2> accel_;         ///< steps start .. rest - 1
  double radius_ = 0.0;
  Aabb bounds_;
  Plan plan_;
};

/// The least gap ||p_a - p_b|| - r_a - r_b over every instant both futures cover (from
/// the later start on, between ticks too: on each step the relative motion is a
/// parabola, and its least distance is found exactly, up to rounding), m. Where the
/// bounds are disjoint, their distance (> 0), which is all a certificate needs.
double least_gap(const Future& a, const Future& b, double dt);
/// The least clearance of a future from the walls (wall distance - r, the same way), m,
/// or at most `range` (no wall within `range` of its path: `range`).
double least_wall_gap(const Future& f, const WallMap& walls, double dt, double range = 1.0);
/// A future whose least gap `next` (m) is negative is admissible only for a robot
/// already inside (its current plan's gap `now` < 0) that goes no deeper than that plan,
/// up to what the bound between ticks can add (|w| dt^2 / 8, |w| <= 2 alpha): a robot
/// outside the invariant (a joiner, a frozen robot) can get out, and nothing more.
inline bool no_deeper(double next, double now, double dt) { return now < 0.0 && next >= now - 0.25 * dt * dt; }

}  // namespace fleet
