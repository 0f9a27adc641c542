#pragma once
// Dense crowds for the congestion benchmark (fleet_bench_filter --worlds): worlds in
// which hundreds of agents press together and the safety filter's coupled components
// span most of the fleet. Deterministic (no seed). Units: metres; world frame x east,
// y north, the crowd's meeting point at the origin. Agents: the template's radius and
// limits (default radius 0.2 m, alpha 1 m/s^2, v_max 0.5 m/s).
#include <cstddef>
#include <string>

#include "fleet/scenario/scenario.hpp"

namespace fleet {

enum class CrowdKind {
  /// Antipodal circle swap: N agents evenly on a circle of radius R, each driving to
  /// the opposite point; no walls. R = max(12, ceil(0.6 N / 2 pi)) m unless given:
  /// 12, 20, 48, 96 m for N = 100, 200, 500, 1000 (0.6-0.75 m between neighbours).
  CircleSwap,
  /// Two square lattices (0.8 m pitch) of N/2 agents cross at right angles through
  /// one square at the origin: one group west to east, the other south to north.
  Crossing,
  /// A hall split by a wall at x = 0 with one 1.2 m opening: a 0.8 m lattice of N
  /// agents west of it funnels through to the mirrored lattice east of it.
  ChokePoint,
};

/// "circle", "crossing", "choke_point"; throws std::invalid_argument otherwise.
CrowdKind parse_crowd_kind(const std::string& name);
std::string crowd_kind_name(CrowdKind kind);

/// The crowd of `agents` agents (>= 2), named "<kind>_<agents>". `circle_radius` (m)
/// overrides the circle's default radius when > 0. Throws std::invalid_argument when
/// the world would exceed the scenario limits.
Scenario make_crowd(CrowdKind kind, std::size_t agents, const AgentSpec& agent_template = {},
                    double circle_radius = 0.0);

}  // namespace fleet
