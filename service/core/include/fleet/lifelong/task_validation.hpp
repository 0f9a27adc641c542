#pragma once
// What is wrong with a task's stops in a world, before it is accepted: the same
// refusals a goal gets (docs/operations.md). Whether a stop is reachable is the
// planner's answer when the task is assigned (Dispatcher::abandon).
#include <string>

#include "fleet/geometry/wall_map.hpp"
#include "fleet/lifelong/task.hpp"
#include "fleet/scenario/scenario.hpp"

namespace fleet {

/// At most this many stops per task, and this long a dwell, s.
constexpr std::size_t kMaxTaskStops = 100;
constexpr double kMaxDwell = 3600.0;

/// "" when every stop is finite, inside the world's bounds by `radius` (m) and at
/// least `radius` + the planner's margin clear of every wall, with a finite dwell in
/// [0, kMaxDwell]; otherwise the first problem, naming the stop.
std::string task_problem(const Task& task, const WorldSpec& world, const WallMap& walls, double radius,
                         double planner_margin);

}  // namespace fleet
