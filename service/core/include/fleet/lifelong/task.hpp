#pragma once
// A task: an ordered list of stops a robot visits, dwelling at each, once or over and
// over (a patrol). World frame, metres and seconds.
#include <cstdint>
#include <string>
#include <vector>

#include "fleet/geometry/vec2.hpp"

namespace fleet {

struct TaskStop {
  Vec2 position{0.0, 0.0};  ///< m
  double dwell_s = 0.0;     ///< s at rest at the stop before going on
};

struct Task {
  std::string id;
  std::vector<TaskStop> stops;  ///< visited in order; at least one
  bool repeat = false;          ///< a patrol: after the last stop, the first again, until cancelled
  int priority = 0;             ///< higher first
  std::string agent;            ///< "" : any free agent (the dispatcher chooses)
};

enum class TaskState { Queued, Active, Done, Cancelled };
const char* to_string(TaskState s);

/// Where a task stands.
struct TaskStatus {
  std::string id;
  TaskState state = TaskState::Queued;
  std::string agent;          ///< who does it ("" while queued)
  std::size_t stop = 0;       ///< the stop it drives to or dwells at (Active)
  std::uint64_t laps = 0;     ///< a patrol's completed rounds
  double arrived_s = 0.0;     ///< s it was accepted
  double assigned_s = -1.0;   ///< s it was given to an agent (-1: not yet)
  double finished_s = -1.0;   ///< s it was done or cancelled (-1: not yet)
};

}  // namespace fleet
