#pragma once
// Where the coordinator keeps the tasks it accepted and where each stands, so that
// they outlive it: a task is recorded before it is accepted, and again as it moves on
// (its stop, its laps, its end). A coordinator that starts again takes back the tasks
// that had not ended (Coordinator::restore_tasks). The daemon's journal is the same
// embedded database as its goals' (service/journal).
#include <cstdint>
#include <string>

#include "fleet/lifelong/task.hpp"

namespace fleet {

struct JournaledTask {
  Task task;
  TaskState state = TaskState::Queued;
  std::size_t stop = 0;     ///< the stop it was at or driving to
  std::uint64_t laps = 0;
  std::string agent;        ///< who did it ("" while queued)
  std::string reason;       ///< why it ended, when cancelled
};

class TaskJournal {
 public:
  virtual ~TaskJournal() = default;
  /// Makes `t` durable, replacing the task's previous record. Returns false, with the
  /// reason in `error`, when it could not (a new task is then refused).
  virtual bool record_task(const JournaledTask& t, std::string* error) = 0;
};

}  // namespace fleet
