#pragma once
// Safety Barrier Certificates for double integrators (Wang, Ames, Egerstedt,
// T-RO 2017): each pair of agents, each nearby wall and each agent's speed limit
// gives one row linear in u. Derivations: docs/math.md. World frame, SI units.
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "fleet/dynamics/double_integrator.hpp"
#include "fleet/geometry/neighbour_grid.hpp"
#include "fleet/geometry/wall_map.hpp"
#include "fleet/qp/qp_problem.hpp"

namespace fleet {

struct BarrierAgent {
  AgentState state;
  double radius = 0.2;     ///< r_i, m
  double max_accel = 1.0;  ///< alpha_i, m/s^2
  double max_speed = 0.5;  ///< v_max, m/s
  /// tau_i, s: how much later than the state seen here the agent may still act on this
  /// tick's command (real time: late commands ride through steps); 0 in lockstep. Its
  /// barrier radius grows by the travel that allows, delay_margin() = v_max tau_i.
  double delay = 0.0;
  /// Stable across ticks (the controller's agent index): keys the margin each of its
  /// rows held last tick (BarrierBuilder). -1: no memory, every tick starts from none.
  std::int32_t id = -1;
};

struct BarrierParams {
  double gamma = 1.0;       ///< barrier gain: h_dot >= -gamma h^3
  double dt = 0.05;         ///< control period, s (the speed barrier is exact in discrete time)
  double min_gap = 1e-4;    ///< guard on ||dp|| - D_s under the square root, m
};

/// m_i = v_max tau_i, m (m_ij = usable_margin of m_i + m_j): how far the agent can get from where the barrier sees it while
/// it acts on a command up to tau_i late (docs/math.md, "Delayed commands").
double delay_margin(const BarrierAgent& a);

/// The part of a wanted margin (m) that a row takes, given the margin it held last
/// tick (m, 0 for a new row): (free + held) / 2 within [0, wanted], where free is the
/// gap (m) left after braking from the closing speed (m/s, < 0 approaching) with
/// authority a (m/s^2). A state inside the safe set of the held margin stays inside
/// that of the new one, and keeps at least the held margin while it is there: a
/// margin grows only as the state makes room, and once taken it is kept
/// (docs/math.md, "Delayed commands").
double usable_margin(double gap, double closing, double a, double wanted, double held = 0.0);

/// The margin (m) a pair row takes: usable_margin of m_i + m_j.
double pair_margin(const BarrierAgent& i, const BarrierAgent& j, double held = 0.0);
/// The margin (m) a wall row against the closest point c takes: usable_margin of m_i.
/// `inside`: the agent's centre is inside the wall (its closest boundary point is its way out).
double wall_margin(const BarrierAgent& a, const Vec2& closest, double held = 0.0, bool inside = false);

/// h_ij = sqrt(2 a (||dp|| - D_s - m_ij)) + dp.dv / ||dp||, a = alpha_i + alpha_j (m/s).
double pair_barrier(const BarrierAgent& i, const BarrierAgent& j, const BarrierParams& p, double held = 0.0);

/// The row h_dot_ij + gamma h_ij^3 >= 0 written as -n.(u_i - u_j) <= b, n = dp/||dp||,
/// with the pair's margin m_ij (m). Its slack at any u equals h_dot + gamma h^3 exactly
/// for a constant margin (docs/math.md).
LinearRow pair_row(std::int32_t i, std::int32_t j, const BarrierAgent& ai, const BarrierAgent& aj,
                   const BarrierParams& p, double margin);
/// The same with the margin a new row takes (pair_margin, nothing held).
LinearRow pair_row(std::int32_t i, std::int32_t j, const BarrierAgent& ai, const BarrierAgent& aj,
                   const BarrierParams& p);

/// Wall barrier against the closest wall point c, as a static agent that takes no
/// share of braking (a = alpha_i), treated as the half-plane through c with normal
/// n = (p - c)/||p - c||: h = sqrt(2 alpha_i (n.(p - c) - r_i - m_i'))  (m_i' = wall_margin) + n.v.
/// With `inside` (the centre is inside the wall) n points from the centre to c, out of
/// the wall, and the gap is -||p - c|| - r_i: deeper is never free space.
double wall_barrier(const BarrierAgent& a, const Vec2& closest, const BarrierParams& p, double held = 0.0,
                    bool inside = false);
LinearRow wall_row(std::int32_t i, const BarrierAgent& a, const Vec2& closest, const BarrierParams& p,
                   double margin, bool inside = false);
LinearRow wall_row(std::int32_t i, const BarrierAgent& a, const Vec2& closest, const BarrierParams& p);

/// Discrete-time speed barrier: keeps ||v + u dt|| <= v_max for every ||u|| <= alpha.
/// None when the agent is at rest (one period cannot exceed v_max then).
bool speed_row(std::int32_t i, const BarrierAgent& a, const BarrierParams& p, LinearRow& out);

/// Largest gap s = ||dp|| - D_s - m_i - m_j at which a row with braking authority `a`
/// (m/s^2) and closing speeds up to `closing_speed` (m/s) can still bind: beyond it
/// the input bounds alone imply the row (docs/math.md), so it may be dropped.
double row_cutoff_gap(double a, double closing_speed, double gamma);

/// Builds every row that can bind for a set of agents: pairs within their cutoff
/// (via a neighbour grid), the closest point of each wall within the wall cutoff,
/// and the speed rows. Row order is deterministic. It remembers the delay margin each
/// row of agents with an id took, and each build starts from those (usable_margin):
/// call it once per tick, in tick order.
class BarrierBuilder {
 public:
  BarrierBuilder(const WallMap& walls, BarrierParams params);
  void build(const std::vector<BarrierAgent>& agents, std::vector<LinearRow>& rows);
  /// The same rows for every pair (no cutoff, no grid): the monolithic reference.
  void build_all_pairs(const std::vector<BarrierAgent>& agents, std::vector<LinearRow>& rows);
  /// One key per row of the last build, the same for the same constraint across ticks
  /// (its pair of ids, id and wall, or id and speed limit); kNoRowKey where an agent
  /// has no id. The filter warm-starts a row's multiplier by it.
  const std::vector<std::uint64_t>& row_keys() const { return keys_; }
  static constexpr std::uint64_t kNoRowKey = ~0ULL;

 private:
  double cached_cutoff(double a, double closing_speed);
  void build_rows(const std::vector<BarrierAgent>& agents, std::vector<LinearRow>& rows);
  void add_single_agent_rows(std::int32_t i, const BarrierAgent& a, double wall_range,
                             std::vector<LinearRow>& rows);
  void add_pair_row(std::int32_t i, std::int32_t j, const BarrierAgent& a, const BarrierAgent& b,
                    std::vector<LinearRow>& rows);
  void push(LinearRow row, std::uint64_t key, std::vector<LinearRow>& rows);
  /// The margin a row held last tick (0 if none), and the one it takes now.
  double held(std::uint64_t key) const;
  void hold(std::uint64_t key, double margin);

  const WallMap& walls_;
  BarrierParams params_;
  NeighbourGrid grid_;
  std::vector<Vec2> positions_;
  std::vector<double> margins_;
  std::vector<std::size_t> neighbours_;
  std::vector<WallContact> contacts_;
  std::vector<std::pair<std::pair<double, double>, double>> cutoffs_;
  std::vector<std::uint64_t> keys_;
  /// Margins (m) the rows took, by pair or agent-and-wall key: last build's and this one's.
  std::unordered_map<std::uint64_t, double> held_, holding_;
};

}  // namespace fleet
