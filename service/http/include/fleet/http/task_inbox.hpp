#pragma once
// Task requests from the web view (add, cancel, list), handed to the daemon's loop,
// which decides them as it decides a TaskRequest from DDS (fleet_ctl task).
#include <string>

#include "fleet/http/loop_inbox.hpp"
#include "fleet/lifelong/task.hpp"

namespace fleet::http {

struct TaskCall {
  enum class Kind { Add, Cancel, List };
  Kind kind = Kind::List;
  Task task;       ///< Add
  std::string id;  ///< Cancel
};

struct TaskOutcome {
  enum class Kind { Accepted, Rejected, Unanswered };
  Kind kind = Kind::Unanswered;
  std::string reason;
  std::string list_json;  ///< List: a JSON array, as fleet_ctl task list --json
  static TaskOutcome unanswered(std::string why) { return {Kind::Unanswered, std::move(why), ""}; }
};

using TaskInbox = LoopInbox<TaskCall, TaskOutcome>;

}  // namespace fleet::http
