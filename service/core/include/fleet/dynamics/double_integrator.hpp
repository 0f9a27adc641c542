#pragma once
// Double-integrator agent: p_dot = v, v_dot = u, with u held constant over a
// control period (zero-order hold), so the discrete update below is exact.
#include <cmath>

#include "fleet/geometry/vec2.hpp"

namespace fleet {

struct AgentState {
  Vec2 position{0.0, 0.0};  ///< m, world frame
  Vec2 velocity{0.0, 0.0};  ///< m/s, world frame
};

/// State after `dt` seconds under constant acceleration `u` (m/s^2).
inline AgentState integrate(const AgentState& s, const Vec2& u, double dt) {
  return {s.position + s.velocity * dt + 0.5 * dt * dt * u, s.velocity + dt * u};
}

/// The acceleration nearest to `u` that an agent at velocity `v` may apply for `dt`
/// without exceeding its limits: |u| <= alpha and |v + u dt| <= v_max (the two-disc
/// projection). An agent already faster than v_max gets the acceleration that slows
/// it fastest towards v_max. What an agent executes whatever it is commanded.
Vec2 within_limits(const Vec2& v, const Vec2& u, double alpha, double v_max, double dt);

/// Acceleration within `alpha` that brakes towards rest: full braking along -v, or
/// exactly -v/dt when that already stops the agent within one period.
inline Vec2 braking_acceleration(const Vec2& v, double alpha, double dt) {
  const double speed = v.norm();
  if (speed <= 0.0) return Vec2::Zero();
  if (speed <= alpha * dt) return -v / dt;
  if (!std::isfinite(speed)) {  // |v| overflowed (v near the largest double): scale first
    const Vec2 d = v / v.cwiseAbs().maxCoeff();
    return -alpha * d / d.norm();
  }
  return -alpha * v / speed;
}

}  // namespace fleet
