#pragma once
// NH-TTC (Davis, Karamouzas, Guy, RSS 2020) for double-integrator discs: per agent
// and tick, a fixed number of projected gradient-descent steps over the
// acceleration u on
//   C(u) = w_goal |v + u T - v_pref|^2
//        + sum_j   [ w_ttc  f(tau_ij(u)) + w_separation (r_i + r_j + m - closest_ij(u))_+^2 ]
//        + sum_wall[ w_wall f(tau_iw(u)) + w_wall_separation (r_i + m - closest_iw(u))_+^2 ]
// with f(tau) = (tau_h / tau - 1)^2 for tau < tau_h, 0 beyond (tau clamped to min_tau).
//
// Motion model (the candidate is predicted forward, as in the paper): the agent
// holds u for the control horizon T, then coasts at v + u T; neighbours keep their
// current velocity; walls are static. The constant-acceleration arc over [0, T] is
// replaced by its chord (one linear piece, exact end point; error <= |u| T^2 / 8), so
// tau is closed form on each of the two pieces: the disc-vs-disc quadratic, or disc
// vs each wall edge (endpoints as points plus the interior along its normal), the
// first contact over the wall's edges being one term per wall polygon.
//
// tau is taken against the true radii (the barrier is on real contact). The safety
// margin m is kept by the separation terms: the closest approach over the first
// `separation_window` seconds of the same prediction, which is continuous in u
// (tau is not: it jumps to infinity when a pass becomes a miss, which would let the
// optimiser graze). Pairs already overlapping (or an agent inside a wall) have no
// tau; instead w_overlap (r + m - distance after T)_+^2 pushes them apart.
//
// Feasible set: |u| <= alpha and |v + u T| <= v_max, so the whole predicted motion
// respects the speed limit (by convexity so does v + u dt, dt <= T; it is checked
// again). Steps are projected onto the intersection of the two discs in closed form.
// Gradients: central finite differences (the cost is piecewise smooth only).
// Descent runs from u_hat (projected), the goal control (v_pref - v)/T, the goal
// velocity turned right and left by `detour_angle`, and braking; the lowest final
// cost wins, earlier starts winning near-ties (symmetric encounters pass on the right).
#include <memory>

#include "fleet/control/collision_avoidance.hpp"
#include "fleet/geometry/disc_projection.hpp"
#include "fleet/geometry/wall_map.hpp"

namespace fleet {

/// Defaults tuned for r = 0.2 m, alpha 1-2 m/s^2, v_max 0.5 m/s, dt 0.05 s: with them
/// the 8-agent circle swap (and 12-24 agents on 3-4 m circles) runs without contact.
struct NhTtcParams {
  double control_horizon = 0.25;   ///< T, s: u is held this long in the prediction (>= dt used)
  double ttc_horizon = 4.0;        ///< tau_h, s: contacts predicted later cost nothing
  double sensing_radius = 5.0;     ///< m: neighbours and walls within this are considered
  double w_goal = 1.0;             ///< weight of |v + u T - v_pref|^2, s^2/m^2
  double w_ttc = 0.5;              ///< weight of each neighbour's f(tau)
  double w_wall = 0.5;             ///< weight of each wall's f(tau)
  double safety_margin = 0.03;     ///< m: clearance the separation terms keep
  double separation_window = 1.0;  ///< s: closest approach taken over this much prediction
  double w_separation = 2000.0;    ///< 1/m^2, neighbour margin term
  double w_wall_separation = 2000.0;  ///< 1/m^2, wall margin term
  double w_overlap = 1e5;          ///< 1/m^2, push-apart term once overlapping
  double rear_weight = 1.0;        ///< neighbour terms' weight for neighbours behind the agent
                                   ///< (1: all equal, as in the paper; <1 leaves them the duty)
  double min_tau = 1e-3;           ///< s: tau is clamped below to this (finite cost)
  int iterations = 30;             ///< gradient steps per start
  int max_backtracks = 10;         ///< step halvings per iteration before giving up
  double fd_step = 1e-4;           ///< m/s^2, central-difference step
  double detour_angle = 0.6;       ///< rad, rotation of the detour starting guesses
};

/// Time (s) until two discs of combined radius `radius` touch, given the relative
/// position `d` and relative velocity `w` (constant): 0 when already overlapping or
/// touching, +infinity when they never touch.
double disc_time_to_collision(const Vec2& d, const Vec2& w, double radius);

/// Time (s) until a disc of `radius` at `p` moving at constant velocity `w` touches
/// segment [a, b] (endpoints as points, interior along its normal): 0 when already
/// touching, +infinity when never.
double segment_time_to_collision(const Vec2& p, const Vec2& w, double radius, const Vec2& a,
                                 const Vec2& b);


class NhTtcAvoidance : public CollisionAvoidance {
 public:
  /// `walls` must outlive this object; `dt` is the control period, s.
  NhTtcAvoidance(const WallMap& walls, double dt);
  NhTtcAvoidance(const WallMap& walls, double dt, NhTtcParams params);
  ~NhTtcAvoidance() override;

  const NhTtcParams& params() const;

  using CollisionAvoidance::compute;
  void compute(const std::vector<BarrierAgent>& agents, const std::vector<Vec2>& u_hat,
               const std::vector<Vec2>& v_pref, AvoidanceOutput& out) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fleet
