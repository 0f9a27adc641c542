#include "fleet/lifelong/dispatcher.hpp"

#include <algorithm>
#include <limits>

namespace fleet {

const char* to_string(TaskState s) {
  switch (s) {
    case TaskState::Queued: return "queued";
    case TaskState::Active: return "active";
    case TaskState::Done: return "done";
    case TaskState::Cancelled: return "cancelled";
  }
  return "?";
}

std::string Dispatcher::add(Task task, double now, const std::vector<std::string>& known_agents) {
  return resume(std::move(task), now, known_agents, 0, 0);
}

std::string Dispatcher::resume(Task task, double now, const std::vector<std::string>& known_agents,
                               std::size_t resume_stop, std::uint64_t laps) {
  if (task.id.empty()) return "a task needs an id";
  if (tasks_.count(task.id)) return "task '" + task.id + "' exists already";
  if (task.stops.empty()) return "task '" + task.id + "' has no stops";
  if (!task.agent.empty() && std::find(known_agents.begin(), known_agents.end(), task.agent) == known_agents.end())
    return "task '" + task.id + "' names agent '" + task.agent + "', which is not in the fleet";
  Entry e;
  e.status.id = task.id;
  e.status.arrived_s = now;
  e.order = accepted_++;
  e.first_stop = resume_stop % task.stops.size();
  e.status.laps = laps;
  e.task = std::move(task);
  const std::string id = e.task.id;
  // Into the queue in the rule's order: higher priority first, then acceptance.
  const auto at = std::find_if(queue_.begin(), queue_.end(),
                               [&](const std::string& q) { return tasks_.at(q).task.priority < e.task.priority; });
  tasks_.emplace(id, std::move(e));
  queue_.insert(at, id);
  return "";
}

void Dispatcher::finish(Entry& e, TaskState state, double now) {
  e.status.state = state;
  e.status.finished_s = now;
  ended_.push_back(e.task.id);
}

const Task* Dispatcher::task(const std::string& id) const {
  const auto it = tasks_.find(id);
  return it == tasks_.end() ? nullptr : &it->second.task;
}

std::vector<std::string> Dispatcher::forget_ended(std::size_t keep) {
  std::vector<std::string> out;
  if (ended_.size() <= keep) return out;
  out.assign(ended_.begin(), ended_.end() - static_cast<std::ptrdiff_t>(keep));
  ended_.erase(ended_.begin(), ended_.end() - static_cast<std::ptrdiff_t>(keep));
  for (const std::string& id : out) tasks_.erase(id);
  return out;
}

std::string Dispatcher::cancel(const std::string& id, double now) {
  const auto it = tasks_.find(id);
  if (it == tasks_.end()) return "no task '" + id + "'";
  Entry& e = it->second;
  if (e.status.state == TaskState::Done || e.status.state == TaskState::Cancelled)
    return "task '" + id + "' has already ended (" + to_string(e.status.state) + ")";
  if (e.status.state == TaskState::Queued) {
    queue_.erase(std::find(queue_.begin(), queue_.end(), id));
  } else {
    for (auto a = active_.begin(); a != active_.end(); ++a)
      if (a->second == id) {
        active_.erase(a);
        break;
      }
  }
  finish(e, TaskState::Cancelled, now);
  return "";
}

std::vector<TaskAssignment> Dispatcher::assign(const std::vector<DispatchAgent>& agents, double now) {
  std::vector<TaskAssignment> out;
  std::vector<char> taken(agents.size(), 0);
  for (std::size_t i = 0; i < agents.size(); ++i) taken[i] = !agents[i].free || active_.count(i);
  for (auto q = queue_.begin(); q != queue_.end();) {
    Entry& e = tasks_.at(*q);
    const Vec2 first = e.task.stops[e.first_stop].position;
    std::size_t best = agents.size();
    double best_d = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < agents.size(); ++i) {
      if (taken[i] || (!e.task.agent.empty() && agents[i].id != e.task.agent)) continue;
      const double d = (agents[i].position - first).norm();
      if (d < best_d) {
        best_d = d;
        best = i;
      }
    }
    if (best == agents.size()) {
      ++q;
      continue;
    }
    taken[best] = 1;
    active_[best] = e.task.id;
    e.status.state = TaskState::Active;
    e.status.agent = agents[best].id;
    e.status.stop = e.first_stop;
    e.status.assigned_s = now;
    out.push_back({e.task.id, best, e.task.stops[e.first_stop]});
    q = queue_.erase(q);
  }
  return out;
}

std::optional<TaskStop> Dispatcher::stop_done(std::size_t agent, double now) {
  const auto a = active_.find(agent);
  if (a == active_.end()) return std::nullopt;
  Entry& e = tasks_.at(a->second);
  std::size_t next = e.status.stop + 1;
  if (next == e.task.stops.size()) {
    if (!e.task.repeat) {
      finish(e, TaskState::Done, now);
      active_.erase(a);
      return std::nullopt;
    }
    ++e.status.laps;
    next = 0;
  }
  e.status.stop = next;
  return e.task.stops[next];
}

void Dispatcher::abandon(std::size_t agent, const std::string& reason, double now) {
  const auto a = active_.find(agent);
  if (a == active_.end()) return;
  Entry& e = tasks_.at(a->second);
  e.reason = reason;
  finish(e, TaskState::Cancelled, now);
  active_.erase(a);
}

const Task* Dispatcher::task_of(std::size_t agent) const {
  const auto a = active_.find(agent);
  return a == active_.end() ? nullptr : &tasks_.at(a->second).task;
}

const TaskStatus* Dispatcher::status(const std::string& id) const {
  const auto it = tasks_.find(id);
  return it == tasks_.end() ? nullptr : &it->second.status;
}

std::vector<TaskStatus> Dispatcher::list() const {
  std::vector<const Entry*> all;
  for (const auto& [id, e] : tasks_) all.push_back(&e);
  std::sort(all.begin(), all.end(), [](const Entry* a, const Entry* b) { return a->order < b->order; });
  std::vector<TaskStatus> out;
  for (const Entry* e : all) out.push_back(e->status);
  return out;
}

std::string Dispatcher::reason(const std::string& id) const {
  const auto it = tasks_.find(id);
  return it == tasks_.end() ? "" : it->second.reason;
}

}  // namespace fleet
