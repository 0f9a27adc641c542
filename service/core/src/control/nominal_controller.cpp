#include "fleet/control/nominal_controller.hpp"

#include <algorithm>
#include <cmath>

namespace fleet {

void WaypointTracker::set_path(std::vector<Vec2> waypoints) {
  path_ = std::move(waypoints);
  // The first waypoint is where the agent already is.
  index_ = path_.size() > 1 ? 1 : 0;
}

const Vec2& WaypointTracker::update(const Vec2& position, double switch_radius) {
  while (!at_last() && (path_[index_] - position).norm() <= switch_radius) ++index_;
  return path_[index_];
}

Vec2 clamp_norm(const Vec2& u, double alpha) {
  const double n = u.norm();
  if (n <= alpha) return u;
  if (std::isfinite(n)) return u * (alpha / n);
  // |u| overflowed, or u is infinite (a gain times a velocity near the largest double):
  // u * (alpha / inf) would be NaN where u is infinite. Keep its direction, found
  // without squaring the huge parts; a NaN has none (found by tests/fuzz/fuzz_controller.cpp).
  if (u.hasNaN()) return Vec2::Zero();
  const Vec2 d = u.array().isInf().any()
                     ? Vec2(std::isinf(u.x()) ? std::copysign(1.0, u.x()) : 0.0,
                            std::isinf(u.y()) ? std::copysign(1.0, u.y()) : 0.0)
                     : Vec2(u / u.cwiseAbs().maxCoeff());
  return d * (alpha / d.norm());
}

Vec2 desired_velocity(const AgentState& s, const Vec2& target, bool stop_there,
                      const AgentLimits& limits, const NominalControllerParams& p) {
  const Vec2 to = target - s.position;
  const double d = to.norm();
  // Cruise just inside the speed barrier's discrete-time limit (docs/math.md), so
  // that cruising never violates the speed row and needs no QP solve.
  double speed = std::sqrt(std::max(0.0, limits.max_speed * limits.max_speed -
                                             std::pow(limits.max_accel * p.control_period, 2)));
  if (stop_there) {
    // Fastest speed from which a comfortable brake still stops at the target,
    // blended into a linear approach so that it settles without overshoot.
    const double a_brake = p.braking_fraction * limits.max_accel;
    speed = std::min({speed, std::sqrt(2.0 * a_brake * d), p.position_gain * d});
  }
  return d > 1e-9 ? Vec2(to * (speed / d)) : Vec2::Zero();
}

Vec2 nominal_acceleration(const AgentState& s, const Vec2& target, bool stop_there,
                          const AgentLimits& limits, const NominalControllerParams& p) {
  const Vec2 v_des = desired_velocity(s, target, stop_there, limits, p);
  return clamp_norm(p.velocity_gain * (v_des - s.velocity), limits.max_accel);
}

}  // namespace fleet
