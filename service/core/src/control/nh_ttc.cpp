#include "fleet/control/nh_ttc.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "fleet/dynamics/double_integrator.hpp"
#include "fleet/geometry/neighbour_grid.hpp"
#include "fleet/geometry/segment.hpp"

namespace fleet {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Vec2 clamp_to(const Vec2& u, double r) {
  const double n = u.norm();
  return n > r ? Vec2(u * (r / n)) : u;
}

Vec2 rotate(const Vec2& v, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y()};
}

/// First contact along two linear pieces: d0 + w1 t on [0, T], then d1 + w2 (t - T).
template <typename Ttc>
double piecewise_ttc(const Ttc& ttc, const Vec2& d0, const Vec2& w1, const Vec2& d1, const Vec2& w2,
                     double horizon) {
  const double t1 = ttc(d0, w1);
  if (t1 <= horizon) return t1;
  const double t2 = ttc(d1, w2);
  return horizon + t2;  // +inf stays +inf
}

}  // namespace

double disc_time_to_collision(const Vec2& d, const Vec2& w, double radius) {
  // |d + w t|^2 = R^2  <=>  a t^2 + 2 b t + c = 0.
  const double c = d.squaredNorm() - radius * radius;
  if (c <= 0.0) return 0.0;
  const double b = d.dot(w);
  if (b >= 0.0) return kInf;  // not closing (also covers w = 0)
  const double a = w.squaredNorm();
  const double disc = b * b - a * c;
  if (disc <= 0.0) return kInf;  // passes clear (or just grazes)
  // Smaller root (-b - sqrt(disc)) / a written as c / (-b + sqrt(disc)): the
  // denominator is > 0 since b < 0, so there is no cancellation and no 0/0.
  return c / (-b + std::sqrt(disc));
}

double segment_time_to_collision(const Vec2& p, const Vec2& w, double radius, const Vec2& a,
                                 const Vec2& b) {
  if (point_segment_distance(p, a, b) <= radius) return 0.0;
  double t = std::min(disc_time_to_collision(p - a, w, radius), disc_time_to_collision(p - b, w, radius));
  const Vec2 e = b - a;
  const double len2 = e.squaredNorm();
  if (len2 > 1e-24) {
    const double len = std::sqrt(len2);
    Vec2 n(-e.y() / len, e.x() / len);
    double s0 = n.dot(p - a);
    if (s0 < 0.0) {
      n = -n;
      s0 = -s0;
    }
    const double wn = n.dot(w);
    // Interior contact: the distance to the line falls to r while the foot of the
    // perpendicular is on the segment. When s0 <= r already, any contact is first
    // made at an endpoint (handled above).
    if (wn < 0.0 && s0 > radius) {
      const double ti = (s0 - radius) / (-wn);
      const double lambda = e.dot(p + w * ti - a) / len2;
      if (lambda >= 0.0 && lambda <= 1.0) t = std::min(t, ti);
    }
  }
  return t;
}

struct NhTtcAvoidance::Impl {
  Impl(const WallMap& w, double period, const NhTtcParams& params) : walls(w), dt(period), p(params) {}

  const WallMap& walls;
  double dt;
  NhTtcParams p;
  NeighbourGrid grid;
  std::vector<Vec2> positions;
  std::vector<std::size_t> neighbours;
  std::vector<WallContact> contacts;

  struct PairTerm {
    Vec2 d0, dv;    ///< relative position / velocity of the agent w.r.t. the neighbour
    double r_true;  ///< sum of the radii
    double r_pad;   ///< plus the safety margin
    double weight;  ///< responsibility: 1 for neighbours ahead, rear_weight behind
    bool overlap;   ///< already overlapping
    bool near;      ///< can come within r_pad during the separation window
  };
  struct WallTerm {
    std::uint32_t wall;
    bool overlap, near;
  };
  std::vector<PairTerm> pairs;
  std::vector<WallTerm> wall_terms;

  // The agent being optimised.
  Vec2 pos, vel, vpref;
  double radius = 0.0, horizon = 0.0;

  double barrier(double tau) const {
    if (!(tau < p.ttc_horizon)) return 0.0;  // also +inf
    const double t = std::max(tau, p.min_tau);
    const double q = p.ttc_horizon / t - 1.0;
    return q * q;
  }

  /// Loads agent i and its neighbour and wall terms.
  void setup(const std::vector<BarrierAgent>& agents, const std::vector<Vec2>& v_pref, std::size_t i, double T) {
    const BarrierAgent& a = agents[i];
    pos = a.state.position;
    vel = a.state.velocity;
    vpref = i < v_pref.size() ? v_pref[i] : Vec2::Zero();
    radius = a.radius;
    horizon = T;
    const double window = std::max(p.separation_window, T);

    // Neighbour terms.
    pairs.clear();
    grid.query(pos, p.sensing_radius, i, neighbours);
    for (const std::size_t j : neighbours) {
      const BarrierAgent& b = agents[j];
      PairTerm t;
      t.d0 = pos - b.state.position;
      t.dv = vel - b.state.velocity;
      t.r_true = a.radius + b.radius;
      t.r_pad = t.r_true + p.safety_margin;
      if (t.d0.norm() < 1e-3) t.d0 = Vec2(i < j ? 1e-3 : -1e-3, 0.0);  // coincident: split by index
      const double dist = t.d0.norm();
      t.overlap = dist <= t.r_true;
      t.near = dist - (t.dv.norm() + a.max_accel * T) * window <= t.r_pad;
      t.weight = 1.0;
      const double speed = vel.norm();
      if (speed > 1e-3) {
        const double ahead = -t.d0.dot(vel) / (dist * speed);  // cos of the bearing of j
        t.weight = p.rear_weight + (1.0 - p.rear_weight) * std::clamp(ahead + 0.5, 0.0, 1.0);
      }
      pairs.push_back(t);
    }
    // Wall terms: one per nearby wall polygon (first contact with any of its edges).
    wall_terms.clear();
    walls.contacts(pos, p.sensing_radius, contacts);
    const double reach = (vel.norm() + a.max_accel * T) * window;
    for (const WallContact& c : contacts)
      wall_terms.push_back({c.wall, c.signed_distance <= a.radius,
                            c.signed_distance - reach <= a.radius + p.safety_margin});
  }

  static double squared_depth(double depth) { return depth > 0.0 ? depth * depth : 0.0; }

  double wall_ttc(const Polygon& poly, const Vec2& q0, const Vec2& w, double r) const {
    double t = kInf;
    for (std::size_t e = 0; e < poly.edge_count(); ++e)
      t = std::min(t, segment_time_to_collision(q0, w, r, poly.edge_start(e), poly.edge_end(e)));
    return t;
  }

  double cost(const Vec2& u) const {
    const double T = horizon;
    const Vec2 w2_self = vel + u * T;        // velocity after the horizon (then held)
    const Vec2 w1_self = vel + 0.5 * T * u;  // chord velocity over [0, T]
    const Vec2 p1 = pos + w1_self * T;       // position after the horizon (exact)
    const double tail = std::max(0.0, p.separation_window - T);  // coasting part of the window
    double c = p.w_goal * (w2_self - vpref).squaredNorm();

    for (const PairTerm& t : pairs) {
      const Vec2 w1 = t.dv + 0.5 * T * u;
      const Vec2 w2 = t.dv + T * u;
      const Vec2 d1 = t.d0 + w1 * T;
      if (t.near) {
        // Safety margin: the closest approach over the window (continuous in u).
        const Vec2 d2 = d1 + w2 * tail;
        const double closest =
            std::min(point_segment_distance(Vec2::Zero(), t.d0, d1), point_segment_distance(Vec2::Zero(), d1, d2));
        c += t.weight * p.w_separation * squared_depth(t.r_pad - closest);
      }
      if (t.overlap) {
        // No time to collision any more: push the pair apart.
        c += p.w_overlap * squared_depth(t.r_pad - d1.norm());
        continue;
      }
      const double r = t.r_true;  // the barrier is on real contact; the margin is the term above
      const auto ttc = [r](const Vec2& d, const Vec2& w) { return disc_time_to_collision(d, w, r); };
      c += t.weight * p.w_ttc * barrier(piecewise_ttc(ttc, t.d0, w1, d1, w2, T));
    }

    const double r_pad = radius + p.safety_margin;
    for (const WallTerm& t : wall_terms) {
      const Polygon& poly = walls.walls()[t.wall];
      if (t.near) {
        const double closest =
            std::min(poly.segment_distance(pos, p1), poly.segment_distance(p1, p1 + w2_self * tail));
        c += p.w_wall_separation * squared_depth(r_pad - closest);
      }
      if (t.overlap) {
        // Inside the wall already: push the centre back out.
        c += p.w_overlap * squared_depth(r_pad - poly.distance(p1).signed_distance);
        continue;
      }
      const auto ttc = [&](const Vec2& q, const Vec2& w) { return wall_ttc(poly, q, w, radius); };
      c += p.w_wall * barrier(piecewise_ttc(ttc, pos, w1_self, p1, w2_self, T));
    }
    return c;
  }

  Vec2 gradient(const Vec2& u) const {
    const double h = p.fd_step;
    const Vec2 ex(h, 0.0), ey(0.0, h);
    return {(cost(u + ex) - cost(u - ex)) / (2.0 * h), (cost(u + ey) - cost(u - ey)) / (2.0 * h)};
  }

  /// Projected gradient descent from the feasible `u`: unit steps along -grad,
  /// halved until the cost drops (stops when no halving helps), grown by 1.5 after
  /// each accepted step. Scale-free, so huge barrier values cannot blow it up.
  Vec2 descend(Vec2 u, double alpha, const Vec2& centre, double rho, double& c_out) const {
    double c = cost(u);
    double step = 0.5 * alpha;
    for (int it = 0; it < p.iterations; ++it) {
      const Vec2 g = gradient(u);
      const double gn = g.norm();
      if (!(gn > 1e-12) || !std::isfinite(gn)) break;
      const Vec2 dir = -g / gn;
      bool moved = false;
      for (int bt = 0; bt <= p.max_backtracks; ++bt) {
        const Vec2 cand = project_two_discs(u + step * dir, alpha, centre, rho);
        const double cc = cost(cand);
        if (cc < c) {
          u = cand;
          c = cc;
          moved = true;
          break;
        }
        step *= 0.5;
      }
      if (!moved) break;
      step = std::min(1.5 * step, alpha);
    }
    c_out = c;
    return u;
  }
};

NhTtcAvoidance::NhTtcAvoidance(const WallMap& walls, double dt) : NhTtcAvoidance(walls, dt, NhTtcParams{}) {}

NhTtcAvoidance::NhTtcAvoidance(const WallMap& walls, double dt, NhTtcParams params)
    : impl_(std::make_unique<Impl>(walls, dt, params)) {}

NhTtcAvoidance::~NhTtcAvoidance() = default;

const NhTtcParams& NhTtcAvoidance::params() const { return impl_->p; }

void NhTtcAvoidance::compute(const std::vector<BarrierAgent>& agents, const std::vector<Vec2>& u_hat,
                             const std::vector<Vec2>& v_pref, AvoidanceOutput& out) {
  Impl& m = *impl_;
  const NhTtcParams& p = m.p;
  const std::size_t n = agents.size();
  out.u.assign(n, Vec2::Zero());
  out.fallback.assign(n, false);
  out.stats = {};

  m.positions.resize(n);
  for (std::size_t i = 0; i < n; ++i) m.positions[i] = agents[i].state.position;
  m.grid.build(m.positions, std::max(p.sensing_radius, 1e-3));
  const double T = std::max(p.control_horizon, m.dt);

  for (std::size_t i = 0; i < n; ++i) {
    const BarrierAgent& a = agents[i];
    const double alpha = a.max_accel;
    m.setup(agents, v_pref, i, T);
    out.stats.rows += static_cast<int>(m.pairs.size() + m.wall_terms.size());

    // Feasible set: |u| <= alpha and |v + u T| <= v_max, i.e. |u - centre| <= rho.
    const Vec2 centre = -m.vel / T;
    const double rho = a.max_speed / T;
    const Vec2 u_goal = (m.vpref - m.vel) / T;
    Vec2 u;
    if (m.pairs.empty() && m.wall_terms.empty()) {
      // Only the isotropic goal quadratic: its minimiser over the convex set is the projection.
      u = project_two_discs(u_goal, alpha, centre, rho);
    } else {
      const Vec2 uh = i < u_hat.size() && is_finite(u_hat[i]) ? u_hat[i] : Vec2::Zero();
      // Starts: the nominal control, the goal control, the goal velocity turned right
      // and left, and braking to rest.
      const Vec2 starts[] = {uh, u_goal, (rotate(m.vpref, -p.detour_angle) - m.vel) / T,
                             (rotate(m.vpref, p.detour_angle) - m.vel) / T, -m.vel / T};
      double best = kInf;
      for (const Vec2& s0 : starts) {
        double c = 0.0;
        const Vec2 cand = m.descend(project_two_discs(s0, alpha, centre, rho), alpha, centre, rho, c);
        // Later starts must win clearly: ties go to the earlier (right-hand detour first).
        if (!std::isfinite(best) || c < best - 1e-9 * (1.0 + std::abs(best))) {
          best = c;
          u = cand;
        }
      }
    }

    // One-period guard (implied by the set above when |v| <= v_max; kept for
    // agents that start too fast and for rounding).
    if ((m.vel + u * m.dt).norm() > a.max_speed)
      u = project_two_discs(u, alpha, -m.vel / m.dt, a.max_speed / m.dt);
    if (!is_finite(u)) u = braking_acceleration(m.vel, alpha, m.dt);
    out.u[i] = clamp_to(u, alpha);
  }
}

}  // namespace fleet
