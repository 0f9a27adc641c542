#pragma once
// ORCA (van den Berg, Guy, Lin, Manocha, "Reciprocal n-body collision avoidance",
// ISRR 2011): per agent and tick, one half-plane of permitted velocities per
// neighbour (reciprocal, each agent takes half of the avoidance effort) and per
// nearby wall edge (the agent takes all of it), then the velocity closest to the
// preferred one inside all half-planes and the speed disc (2-D LP); when they do
// not intersect, the velocity that least violates the agent half-planes while the
// wall half-planes stay hard (3-D LP). The chosen velocity is tracked by the double
// integrator within alpha.
//
// Velocity obstacle of a disc pair (relative position p = p_j - p_i, combined
// radius R, horizon tau): the cone of rays from the origin through the disc D(p, R),
// truncated by D(p / tau, R / tau). A wall edge [a, b] is the capsule
// [a, b] (+) D(0, r_i); its VO is the cone from the origin over the capsule,
// truncated by the capsule scaled by 1 / tau_obst. Both VOs are convex, so the
// half-plane tangent to the VO at the boundary point closest to the current
// (relative) velocity excludes the whole VO. Every wall half-plane contains v = 0
// (legs pass through the origin; the truncating boundary faces it), so the wall
// half-planes are always jointly feasible and can be kept hard.
#include <cstddef>
#include <memory>
#include <vector>

#include "fleet/control/collision_avoidance.hpp"
#include "fleet/geometry/wall_map.hpp"

namespace fleet {

struct OrcaParams {
  double neighbour_dist = 3.0;         ///< m: agents whose centres are within this are considered
  int max_neighbours = 10;             ///< at most this many nearest neighbours per agent
  double time_horizon = 2.0;           ///< tau, s: agent-agent VO truncation
  double obstacle_time_horizon = 1.0;  ///< tau_obst, s: wall VO truncation
  /// m added to every agent-agent combined radius and to the radius against walls:
  /// ORCA lets agents graze the VO boundary, and the acceleration-limited tracking
  /// lags the chosen velocity, so without it contacts land within rounding of 0.
  double safety_margin = 0.02;
  /// rad: the agent-agent VO boundary point is the one nearest to the relative
  /// velocity turned clockwise by this angle (both agents of a pair turn it alike,
  /// so their half-planes stay reciprocal and safe). A deterministic "pass on the
  /// right" convention: exactly symmetric encounters (head-on on one line, agents
  /// on a circle swapping antipodes) otherwise stall forever. 0 = the paper's ORCA.
  double symmetry_bias = 0.05;
};

namespace orca {

/// The closed half-plane {v : (v - point) . normal >= 0} of velocity space (m/s);
/// `normal` has unit length.
struct HalfPlane {
  Vec2 point{0.0, 0.0};
  Vec2 normal{1.0, 0.0};
};

/// ORCA half-plane of agent i induced by agent j. `rel_pos` = p_j - p_i (m),
/// `rel_vel` = v_i - v_j (m/s), `radius` = r_i + r_j, `velocity` = v_i.
/// Overlapping discs use `dt` as the horizon. `tie_sign` breaks the symmetry of
/// coincident agents with equal velocities (pass i < j; the pair gets opposite
/// normals). `bias`: see OrcaParams::symmetry_bias. `responsibility`: agent i's
/// share of the avoidance, 0.5 against a reciprocating agent, 1 against one that
/// cannot move (alpha = 0, an agent held as a static obstacle).
HalfPlane agent_half_plane(const Vec2& rel_pos, const Vec2& rel_vel, double radius,
                           const Vec2& velocity, double tau, double dt, bool tie_sign,
                           double bias = 0.0, double responsibility = 0.5);

/// Half-plane of an agent at `position` with `velocity` and `radius` against the
/// static segment [a, b] (one wall edge; `outward` is the edge's outward unit normal,
/// used only when the centre lies on the segment). Already overlapping the edge:
/// {v : v . n >= 0}, n pointing away from the edge (no further approach).
HalfPlane obstacle_half_plane(const Vec2& position, const Vec2& velocity, double radius,
                              const Vec2& a, const Vec2& b, const Vec2& outward, double tau);

/// Velocity closest to `v_pref` inside planes[0..n) and |v| <= max_speed, found by
/// the incremental 2-D LP in the given order. Returns planes.size() on success; on
/// failure the index of the first half-plane that could not be satisfied, with
/// `result` the optimum over the ones before it.
std::size_t linear_program_2d(const std::vector<HalfPlane>& planes, double max_speed,
                              const Vec2& v_pref, Vec2& result);

/// The full ORCA velocity: planes[0..obstacle_count) are wall half-planes (hard),
/// the rest agent half-planes. When the 2-D LP is infeasible, returns the velocity
/// within the disc that minimises the largest violation of the agent half-planes
/// subject to the wall half-planes (3-D LP); `used_3d` (optional) reports that.
/// Always finite and within max_speed.
Vec2 solve_velocity(const std::vector<HalfPlane>& planes, std::size_t obstacle_count,
                    double max_speed, const Vec2& v_pref, bool* used_3d = nullptr);

}  // namespace orca

class OrcaAvoidance : public CollisionAvoidance {
 public:
  /// `walls` must outlive this object; `dt` is the control period, s.
  OrcaAvoidance(const WallMap& walls, double dt);
  OrcaAvoidance(const WallMap& walls, double dt, OrcaParams params);
  ~OrcaAvoidance() override;

  /// u_hat is not used: ORCA works on v_pref. Output `fallback` is all false;
  /// stats.rows counts the half-planes built.
  using CollisionAvoidance::compute;
  void compute(const std::vector<BarrierAgent>& agents, const std::vector<Vec2>& u_hat,
               const std::vector<Vec2>& v_pref, AvoidanceOutput& out) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fleet
