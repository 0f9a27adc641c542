#pragma once
// A scenario: the world (bounds, walls), the agents, controller parameters and run
// limits. Units: metres, seconds, m/s, m/s^2; positions in the world frame.
#include <cstdint>
#include <string>
#include <vector>

#include "fleet/geometry/aabb.hpp"
#include "fleet/geometry/polygon.hpp"
#include "fleet/geometry/wall_map.hpp"

namespace fleet {

struct WallSpec {
  std::string name;  ///< user-given name, or "walls[i]"
  Polygon shape;     ///< thick segments are stored as their rectangle
};

struct WorldSpec {
  Aabb bounds;  ///< the agents' centres must stay inside, at least one radius in
  std::vector<WallSpec> walls;

  /// The walls, wall i at index i.
  WallMap wall_map() const;
  /// The walls, then world.bounds as four more walls just outside it (indices
  /// walls.size() .. + 3): what the safety filter, the robots' own check, the plan
  /// verifier and the measured verdicts keep agents clear of, so that a world without
  /// perimeter walls still holds its agents a radius inside (docs/math.md, "The world's
  /// bounds").
  WallMap enclosed_wall_map() const;
};

/// world.bounds as four slabs of kBoundsWallThickness m just outside it, overlapping at
/// the corners: from inside, each slab's closest point is on the bound's own line.
std::vector<Polygon> bounds_walls(const Aabb& bounds);
inline constexpr double kBoundsWallThickness = 2.0;  ///< m

struct AgentSpec {
  std::string id;
  Vec2 start{0.0, 0.0};
  Vec2 goal{0.0, 0.0};
  double radius = 0.2;     ///< safety radius r_i, metres
  double max_accel = 1.0;  ///< alpha_i, m/s^2
  double max_speed = 0.5;  ///< v_max, m/s
};

struct DeadlockParams {
  double control_threshold = 0.05;  ///< u_t: ||u_i|| at or below this counts as stuck, m/s^2
  double speed_threshold = 0.05;    ///< "nearly at rest" below this speed, m/s
  double hold_time = 1.0;           ///< the condition must last this long, s
};

struct ControllerParams {
  double dt = 0.05;                   ///< control period, s
  double barrier_gain = 1.0;          ///< gamma in h_dot >= -gamma h^3
  double perturbation_radius = 1.0;   ///< delta, m
  double pseudo_goal_timeout = 5.0;   ///< give up on a pseudo-goal after this long, s
  double goal_tolerance = 0.1;        ///< arrived within this distance, m
  double planner_margin = 0.05;       ///< extra wall inflation beyond the radius, m
  double planner_time_limit = 1.0;    ///< OMPL budget per query, s
  DeadlockParams deadlock;
};

struct RunLimits {
  double time_limit = 60.0;  ///< simulated seconds
  std::uint64_t seed = 1;
};

/// A place in the scenario's file: 1-based line and column, 0 when unknown.
struct SourceMark {
  int line = 0;
  int column = 0;
};

/// Where a parsed scenario's parts were in its file, so that the geometric checks,
/// which run on the parsed values, can name the offending node. Empty for
/// scenarios that were not parsed (generated ones); indices follow walls / agents.
struct SourceMarks {
  SourceMark bounds;                  ///< world.bounds
  std::vector<SourceMark> walls;      ///< each wall's mapping
  std::vector<SourceMark> agents;     ///< each agent's mapping
  std::vector<SourceMark> starts;     ///< each agent's start
  std::vector<SourceMark> goals;      ///< each agent's goal
  SourceMark dt, time_limit;          ///< controller.dt, run.time_limit when given
};

struct Scenario {
  std::string name;
  std::string description;
  std::string source;  ///< file it came from, for messages ("<generated>" otherwise)
  WorldSpec world;
  std::vector<AgentSpec> agents;
  ControllerParams controller;
  RunLimits run;
  SourceMarks marks;

  /// "source:line:column" of `mark` in `marks` (or of the whole file when unknown).
  std::string where(const std::vector<SourceMark>& marks, std::size_t i) const;
  std::string where(const SourceMark& mark) const;
};

}  // namespace fleet
