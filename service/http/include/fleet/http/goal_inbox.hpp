#pragma once
// Goals sent from the web view, handed to the daemon's loop, which decides them
// exactly as it decides a GoalRequest from DDS (fleet_ctl goal): the web thread
// waits for that decision, so the page shows the daemon's own reason.
#include <cstddef>
#include <functional>
#include <string>

#include "fleet/geometry/vec2.hpp"
#include "fleet/http/loop_inbox.hpp"

namespace fleet::http {

struct GoalOutcome {
  enum class Kind {
    Accepted,
    Rejected,      ///< the goal (inside a wall, outside the world, unreachable, not finite)
    UnknownAgent,  ///< no such agent (or it has sent no state yet)
    Unanswered,    ///< the daemon did not decide in time, or it is stopping
  };
  Kind kind = Kind::Unanswered;
  std::string reason;
  static GoalOutcome unanswered(std::string why) { return {Kind::Unanswered, std::move(why)}; }
};

class GoalInbox {
 public:
  using Decide = std::function<GoalOutcome(const std::string& agent_id, const Vec2& goal)>;

  /// At most `capacity` goals wait at once; more are Unanswered at once.
  explicit GoalInbox(std::size_t capacity = 64) : inbox_(capacity, "goals") {}

  /// A web thread: queues a goal (world frame, m) and waits up to `timeout_s`.
  GoalOutcome submit(const std::string& agent_id, const Vec2& goal, double timeout_s) {
    return inbox_.submit({agent_id, goal}, timeout_s);
  }
  /// The daemon's loop: decides every queued goal.
  void drain(const Decide& decide) {
    inbox_.drain([&](const Goal& g) { return decide(g.agent_id, g.goal); });
  }
  /// Answers every waiting goal Unanswered, and every later one.
  void close() { inbox_.close(); }

 private:
  struct Goal {
    std::string agent_id;
    Vec2 goal{0.0, 0.0};
  };
  LoopInbox<Goal, GoalOutcome> inbox_;
};

}  // namespace fleet::http
