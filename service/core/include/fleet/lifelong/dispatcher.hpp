#pragma once
// The task board and its assignment rule. Tasks are taken in order of priority (higher
// first), then of acceptance; each goes to the nearest free agent (straight-line
// distance from the agent to the task's first stop, ties to the lower index), or, when
// it names an agent, to that one once it is free (it waits without holding up the
// others). Greedy: a batch assignment could shorten the sum of trips, at a cost per
// call that grows with the queue times the fleet. Pure bookkeeping: the caller moves
// the robots (run_lifelong, the daemon) and says when a stop is reached.
#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "fleet/lifelong/task.hpp"

namespace fleet {

/// One agent as the dispatcher sees it.
struct DispatchAgent {
  std::string id;
  Vec2 position{0.0, 0.0};  ///< m, world frame
  bool free = false;        ///< no task (it may still be driving home)
};

struct TaskAssignment {
  std::string task;
  std::size_t agent = 0;  ///< index into the agents given to assign()
  TaskStop stop;          ///< its first stop
};

class Dispatcher {
 public:
  /// Accepts a task at `now` (s). Refuses (returns the reason, changing nothing) a
  /// duplicate or empty id, no stops, or an agent not in `known_agents` when it names
  /// one. The stops' geometry is the caller's to check (task_problem).
  std::string add(Task task, double now, const std::vector<std::string>& known_agents);
  /// The same for a task taken back from a journal: when assigned it starts at stop
  /// `resume_stop` (reduced modulo the stops), `laps` rounds done.
  std::string resume(Task task, double now, const std::vector<std::string>& known_agents, std::size_t resume_stop,
                     std::uint64_t laps);
  /// Cancels a queued or active task: "" or why not (unknown id, already ended). An
  /// active task's agent is free from then on (the caller stops it).
  std::string cancel(const std::string& id, double now);
  /// Gives queued tasks to free agents by the rule above; marks them active.
  std::vector<TaskAssignment> assign(const std::vector<DispatchAgent>& agents, double now);
  /// The agent reached (and dwelt at) its task's current stop: its next stop, or none
  /// when the task is done (the agent is free).
  std::optional<TaskStop> stop_done(std::size_t agent, double now);
  /// The agent's task cannot go on (its stop is unreachable from where it is): the task
  /// ends cancelled with `reason`, the agent is free.
  void abandon(std::size_t agent, const std::string& reason, double now);

  /// The task agent `agent` does (nullptr: none).
  const Task* task_of(std::size_t agent) const;
  const TaskStatus* status(const std::string& id) const;
  /// Every task, in order of acceptance.
  std::vector<TaskStatus> list() const;
  /// Why a cancelled task ended ("" for one the operator cancelled).
  std::string reason(const std::string& id) const;
  const Task* task(const std::string& id) const;
  /// Forgets the oldest ended tasks beyond `keep` of them (a shift's history would
  /// grow without bound); returns their ids.
  std::vector<std::string> forget_ended(std::size_t keep);
  std::size_t queued() const { return queue_.size(); }

 private:
  struct Entry {
    Task task;
    TaskStatus status;
    std::size_t order = 0;
    std::size_t first_stop = 0;  ///< where it starts when assigned
    std::string reason;
  };
  void finish(Entry& e, TaskState state, double now);

  std::map<std::string, Entry> tasks_;
  std::vector<std::string> ended_;                  ///< ended ids, in the order they ended
  std::vector<std::string> queue_;                  ///< queued ids, in the rule's order
  std::map<std::size_t, std::string> active_;       ///< agent index -> task id
  std::size_t accepted_ = 0;
};

}  // namespace fleet
