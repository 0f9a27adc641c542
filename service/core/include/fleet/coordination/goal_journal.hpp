#pragma once
// Where the coordinator keeps the goals it accepted, so that they outlive it: a goal
// is recorded before it is taken, and a coordinator that starts again takes the
// recorded ones back (Coordinator::restore_goals). The daemon's journal is an
// embedded database (service/journal); tests give the coordinator their own.
#include <string>

#include "fleet/geometry/vec2.hpp"

namespace fleet {

/// One accepted goal: the newest one of its agent supersedes every older one.
struct JournaledGoal {
  std::string agent_id;
  Vec2 goal{0.0, 0.0};  ///< world frame, m
  std::string request;  ///< what asked for it ("goal request 7", "web goal 3")
};

class GoalJournal {
 public:
  virtual ~GoalJournal() = default;
  /// Makes `g` durable, replacing its agent's previous goal. Returns false, with the
  /// reason in `error`, when it could not (the goal is then refused, not taken).
  virtual bool record(const JournaledGoal& g, std::string* error) = 0;
};

}  // namespace fleet
