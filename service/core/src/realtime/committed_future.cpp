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

/// The least |p(tau)| over tau in [0, dt] for p(tau) = d0 + v tau + w tau^2 / 2 (one step
/// of the relative motion of two robots, or of one robot against a point), exactly up
/// to rounding: at the ends, and where |p|^2 is stationary, the real roots of the cubic
/// p . p' = A tau^3 + B tau^2 + C tau + D, found by bisection on the pieces where it is
/// monotone (split at the roots of its derivative). The chord bound, less |w| dt^2 / 8,
/// is what cannot tell two touching robots that drive apart from two that meet.
double least_norm_on_step(const Vec2& d0, const Vec2& v, const Vec2& w, double dt) {
  auto at = [&](double tau) { return (d0 + v * tau + 0.5 * tau * tau * w).norm(); };
  const double A = 0.5 * w.squaredNorm(), B = 1.5 * v.dot(w), C = v.squaredNorm() + d0.dot(w), D = d0.dot(v);
  auto g = [&](double tau) { return ((A * tau + B) * tau + C) * tau + D; };
  double cuts[4] = {0.0, dt, dt, dt};
  int n = 1;
  // Stationary points of g: 3A tau^2 + 2B tau + C = 0.
  const double qa = 3.0 * A, qb = 2.0 * B, qc = C;
  if (qa > 0.0) {
    const double disc = qb * qb - 4.0 * qa * qc;
    if (disc > 0.0) {
      const double r = std::sqrt(disc);
      for (const double x : {(-qb - r) / (2.0 * qa), (-qb + r) / (2.0 * qa)})
        if (x > 0.0 && x < dt) cuts[n++] = x;
    }
  } else if (qb != 0.0) {
    const double x = -qc / qb;
    if (x > 0.0 && x < dt) cuts[n++] = x;
  }
  cuts[n++] = dt;
  std::sort(cuts, cuts + n);
  double least = at(dt);
  for (int k = 0; k < n; ++k) least = std::min(least, at(cuts[k]));
  for (int k = 0; k + 1 < n; ++k) {
    double lo = cuts[k], hi = cuts[k + 1];
    double glo = g(lo), ghi = g(hi);
    if (!(glo < 0.0 && ghi > 0.0)) continue;  // |p|^2 has a minimum inside only where p.p' rises through 0
    for (int it = 0; it < 60 && hi - lo > 0.0; ++it) {
      const double mid = 0.5 * (lo + hi);
      (g(mid) < 0.0 ? lo : hi) = mid;
    }
    least = std::min({least, at(lo), at(hi)});
  }
  return least;
}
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
    const Vec2 w = a.acceleration(t) - b.acceleration(t);
    // The chord bound first (cheap); the exact least only where it could be the least.
    const double chord = point_segment_distance(Vec2::Zero(), d0, d1) - radii;
    if (chord - w.norm() * sagitta >= least) continue;
    least = std::min(least, least_norm_on_step(d0, a.at(t).velocity - b.at(t).velocity, w, dt) - radii);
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
