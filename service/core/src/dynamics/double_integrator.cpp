#include "fleet/dynamics/double_integrator.hpp"

#include <algorithm>
#include <cmath>

#include "fleet/geometry/disc_projection.hpp"

namespace fleet {

Vec2 within_limits(const Vec2& v, const Vec2& u, double alpha, double v_max, double dt) {
  alpha = std::max(alpha, 0.0);
  v_max = std::max(v_max, 0.0);
  const Vec2 command = is_finite(u) ? u : Vec2::Zero();
  const double speed = v.norm();
  // Admissible up to rounding: unchanged, so that exact commands stay bit-exact.
  constexpr double kRounding = 1e-9;
  if (command.norm() <= alpha * (1.0 + kRounding) && (v + command * dt).norm() <= v_max * (1.0 + kRounding))
    return command;
  if (speed <= v_max) {
    // 0 is in both discs (|v| <= v_max), so the intersection is never empty.
    Vec2 w = project_two_discs(command, alpha, -v / dt, v_max / dt);
    // Rounding at the circles' crossing: do not leave v_max by even an ulp.
    if ((v + w * dt).norm() > v_max) w *= 1.0 - 1e-12;
    return w;
  }
  // Over the limit (never by our own integration): slow down as fast as allowed.
  const double excess = (speed - v_max) / dt;
  return -std::min(alpha, excess) * v / speed;
}

}  // namespace fleet
