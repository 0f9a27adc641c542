#pragma once
// Goals sent from the web view, handed to the daemon's loop, which decides them
// exactly as it decides a GoalRequest from DDS (fleet_ctl goal): the web thread
// waits for that decision, so the page shows the daemon's own reason.
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include "fleet/geometry/vec2.hpp"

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
};

class GoalInbox {
 public:
  using Decide = std::function<GoalOutcome(const std::string& agent_id, const Vec2& goal)>;

  /// At most `capacity` goals wait at once; more are Unanswered at once.
  explicit GoalInbox(std::size_t capacity = 64) : capacity_(capacity) {}

  /// A web thread: queues a goal (world frame, m) and waits up to `timeout_s`.
  GoalOutcome submit(const std::string& agent_id, const Vec2& goal, double timeout_s);
  /// The daemon's loop: decides every queued goal.
  void drain(const Decide& decide);
  /// Answers every waiting goal Unanswered, and every later one.
  void close();

 private:
  struct Pending {
    std::string agent_id;
    Vec2 goal;
    bool decided = false;
    GoalOutcome outcome;
  };
  const std::size_t capacity_;
  std::mutex m_;
  std::condition_variable decided_;
  std::deque<std::shared_ptr<Pending>> queue_;
  bool closed_ = false;
};

}  // namespace fleet::http
