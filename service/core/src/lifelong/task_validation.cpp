#include "fleet/lifelong/task_validation.hpp"

#include <cmath>
#include <cstdio>

namespace fleet {

namespace {

std::string where(const Vec2& p) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "(%g, %g)", p.x(), p.y());
  return buf;
}

}  // namespace

std::string task_problem(const Task& task, const WorldSpec& world, const WallMap& walls, double radius,
                         double planner_margin) {
  if (task.stops.empty()) return "task '" + task.id + "' has no stops";
  if (task.stops.size() > kMaxTaskStops)
    return "task '" + task.id + "' has " + std::to_string(task.stops.size()) + " stops, more than " +
           std::to_string(kMaxTaskStops);
  for (std::size_t k = 0; k < task.stops.size(); ++k) {
    const TaskStop& s = task.stops[k];
    const std::string stop = "task '" + task.id + "', stop " + std::to_string(k + 1);
    if (!std::isfinite(s.position.x()) || !std::isfinite(s.position.y())) return stop + ": position is not finite";
    if (!std::isfinite(s.dwell_s) || s.dwell_s < 0.0 || s.dwell_s > kMaxDwell)
      return stop + ": dwell must be in [0, " + std::to_string(static_cast<int>(kMaxDwell)) + "] s";
    if (world.bounds.inner_clearance(s.position) < radius)
      return stop + ": " + where(s.position) + " is outside the world (or within a robot's radius of its edge)";
    const double keep = radius + planner_margin;
    if (walls.clearance(s.position, keep) < keep) return stop + ": " + where(s.position) + " is inside or against a wall";
  }
  return "";
}

}  // namespace fleet
