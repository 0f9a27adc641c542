#pragma once
// The verdict of a run from the states the robots measured, wherever they were
// recorded: a recording with gaps (a lost sample, a late one, a recorder that joined
// late) checks every state it has, and a gap neither fails a run nor hides an overlap.
// Used for runs over DDS (fleet_launch, the DDS tests); the in-process simulator's
// records have no gaps, and compute_metrics gives the same figures there.
// World frame, metres, the scenario's ticks.
#include <cstdint>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "fleet/dynamics/double_integrator.hpp"
#include "fleet/scenario/scenario.hpp"

namespace fleet {

/// One agent's measured states by tick (no gap filled).
using MeasuredTrack = std::map<std::uint64_t, AgentState>;

struct MeasuredSafety {
  int agents = 0;
  int arrived = 0;           ///< agents whose newest measured state is at their goal, nearly at rest
  int collisions = 0;        ///< pairs (agent-agent or agent-wall) that overlapped at some measured tick
  double min_separation = std::numeric_limits<double>::infinity();      ///< m, over ticks both measured
  double min_wall_clearance = std::numeric_limits<double>::infinity();  ///< m
  std::string closest_pair, closest_wall;  ///< "a and b at tick k", "a at tick k" (empty: none)
  std::uint64_t states = 0;       ///< measured states checked
  std::uint64_t missing = 0;      ///< agent ticks between an agent's first and last state with none
  std::uint64_t last_tick = 0;    ///< newest tick any agent measured
  /// Seconds from tick 0 until the last agent reached its goal for good (its measured
  /// states from then on all at the goal); -1 unless every agent arrived.
  double makespan = -1.0;
  bool success() const { return agents > 0 && arrived == agents && collisions == 0; }
};

/// Ticks of a track that hold no measured state (a recorder's interpolation), by agent.
using FilledTicks = std::vector<std::set<std::uint64_t>>;

/// Every measured state against every other agent's state of the same tick and
/// against the walls; overlaps beyond `collision_tol` metres count as collisions.
/// `filled` (optional) names entries of `tracks` to skip: they were not measured.
MeasuredSafety measured_safety(const Scenario& s, const std::vector<MeasuredTrack>& tracks,
                               double arrival_speed, const FilledTicks* filled = nullptr,
                               double collision_tol = 1e-6);

}  // namespace fleet
