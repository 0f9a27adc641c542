#include "fleet/realtime/committed_future.hpp"

#include <algorithm>
#include <cmath>

#include "fleet/geometry/segment.hpp"

namespace fleet {

namespace {
/// Below this speed a braking robot is at rest: its last braking step holds -v/dt, and
/// what rounding leaves of v is orders of magnitude below this.
constexpr double kRestSpeed = 1e-9;
/// A plan's future is cut here (braking from v_max at alpha takes v_max / (alpha dt)
/// steps; a plan drives at most a few dozen): a bound, never reached by sane limits.
constexpr std::size_t kMaxFutureSteps = 4096;
}  // namespace

Vec2 plan_acceleration(const Plan& p, std::uint64_t t, const Vec2& v, const RobotLimits& l) {
  const Vec2 wanted = p.drives(t) ? p.u : braking_acceleration(v, l.max_accel, l.dt);
  return within_limits(v, wanted, l.max_accel, l.max_speed, l.dt);
}

bool same_state(const AgentState& a, const AgentState& b) {
  return (a.position - b.position).cwiseAbs().maxCoeff() <= kPlanStateTolerance &&
         (a.velocity - b.velocity).cwiseAbs().maxCoeff() <= kPlanStateTolerance;
}

Future::Future(std::uint64_t start, const AgentState& s, const Plan& p, const RobotLimits& l, double radius)
    : start_(start), radius_(radius), plan_(p) {
  AgentState x = s;
  states_.push_back(x);
  Aabb box{x.position, x.position};
  double w_max = 0.0;
  for (std::uint64_t t = start; states_.size() < kMaxFutureSteps; ++t) {
    // At rest with nothing left to drive: it stays.
    const bool drives_later = p.last >= p.anchor && p.last >= t && !p.u.isZero();
    if (x.velocity.norm() <= kRestSpeed && !drives_later) break;
    const Vec2 w = plan_acceleration(p, t, x.velocity, l);
    x = integrate(x, w, l.dt);
    accel_.push_back(w);
    states_.push_back(x);
    box = box.merged({x.position, x.position});
    w_max = std::max(w_max, w.norm());
  }
  // Between ticks the robot leaves the chord by at most |w| dt^2 / 8: the box holds the
  // whole swept disc, so that disjoint boxes prove a positive gap at every instant.
  bounds_ = box.expanded(radius + w_max * l.dt * l.dt / 8.0);
}

const AgentState& Future::at(std::uint64_t t) const {
  if (t <= start_) return states_.front();
  const std::uint64_t k = t - start_;
  return k < states_.size() ? states_[k] : states_.back();
}

Vec2 Future::acceleration(std::uint64_t t) const {
  if (t < start_) return Vec2::Zero();
  const std::uint64_t k = t - start_;
  return k < accel_.size() ? accel_[k] : Vec2::Zero();
}

double least_gap(const Future& a, const Future& b, double dt) {
  // Disjoint boxes: apart at every instant, by at least the boxes' distance.
  if (!a.bounds().overlaps(b.bounds())) return a.bounds().distance(b.bounds());
  const std::uint64_t from = std::max(a.start(), b.start());
  const std::uint64_t to = std::max(a.rest(), b.rest());
  const double radii = a.radius() + b.radius();
  const double sagitta = dt * dt / 8.0;
  double least = (a.at(from).position - b.at(from).position).norm() - radii;
  for (std::uint64_t t = from; t < to; ++t) {
    const Vec2 d0 = a.at(t).position - b.at(t).position;
    const Vec2 d1 = a.at(t + 1).position - b.at(t + 1).position;
    const double w = (a.acceleration(t) - b.acceleration(t)).norm();
    least = std::min(least, point_segment_distance(Vec2::Zero(), d0, d1) - w * sagitta - radii);
  }
  return least;
}

double least_wall_gap(const Future& f, const WallMap& walls, double dt, double range) {
  // The walls near its whole path once, then each step against those only.
  thread_local std::vector<std::uint32_t> near;
  walls.near(f.bounds().expanded(range), near);
  if (near.empty()) return range;
  const double sagitta = dt * dt / 8.0;
  double least = range;
  for (const std::uint32_t id : near) {
    const Polygon& wall = walls.walls()[id];
    least = std::min(least, wall.distance(f.at(f.start()).position).signed_distance - f.radius());
    for (std::uint64_t t = f.start(); t < f.rest(); ++t) {
      const double c = wall.segment_distance(f.at(t).position, f.at(t + 1).position);
      least = std::min(least, c - f.acceleration(t).norm() * sagitta - f.radius());
    }
  }
  return least;
}

}  // namespace fleet
