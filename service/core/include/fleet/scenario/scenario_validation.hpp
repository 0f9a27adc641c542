#pragma once
// Checks on a parsed scenario: the documented limits (scenario_limits.hpp), then
// the geometry: agents inside walls or overlapping, shared goals, unreachable goals
// (the last one runs the OMPL planner). The pairwise checks use a neighbour grid,
// O(N) expected for N agents that keep their distances.
#include <vector>

#include "fleet/scenario/scenario.hpp"
#include "fleet/scenario/scenario_error.hpp"

namespace fleet {

struct ValidationOptions {
  bool check_reachability = true;  ///< plan every agent's path (costs planner time)
};

/// Every limit of scenario_limits.hpp the scenario breaks: counts, world extent,
/// coordinates, radii, speeds, dt, ticks, ids and names. parse_scenario refuses the
/// fields one by one; this also covers scenarios built in code (the generators).
std::vector<ScenarioProblem> find_limit_problems(const Scenario& s);

/// The limit problems, or when there are none, the geometric ones.
std::vector<ScenarioProblem> find_scenario_problems(const Scenario& s,
                                                    const ValidationOptions& options = {});

/// Throws ScenarioError when find_scenario_problems reports anything.
void validate_scenario(const Scenario& s, const ValidationOptions& options = {});

}  // namespace fleet
