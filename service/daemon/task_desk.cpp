#include "task_desk.hpp"

#include <spdlog/spdlog.h>

#include "fleet/dds/convert.hpp"
#include "fleet/dds/task_json.hpp"

namespace fleet {

namespace {
/// Why a task id cannot be used (empty: it can): it names a status instance and a
/// journal row, and is shown to operators.
std::string bad_task_id(const std::string& id) {
  if (id.empty()) return "the task id is empty";
  if (id.size() > kMaxTaskIdLength) return "the task id is longer than " + std::to_string(kMaxTaskIdLength) + " bytes";
  for (const char c : id)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) return "the task id holds a control character";
  return "";
}
}  // namespace

TaskDesk::TaskDesk(dds::FleetParticipant& participant, Coordinator& core)
    : core_(core),
      requests_(participant.task_request_reader()),
      replies_(participant.task_reply_writer()),
      statuses_(participant.task_status_writer()) {}

void TaskDesk::drain(bool commanding) {
  msg::TaskRequest r;
  eprosima::fastdds::dds::SampleInfo info;
  while (requests_.take_any(r, info)) {
    if (!info.valid_data) {  // the requester's writer is gone (or it disposed its instance)
      const auto it = requesters_.find(info.instance_handle);
      if (it == requesters_.end()) continue;
      msg::TaskReply key;
      key.requester(it->second);
      replies_.unregister(key);
      requesters_.erase(it);
      continue;
    }
    requesters_[info.instance_handle] = r.requester();
    if (!commanding) continue;
    answer(r);
  }
}

void TaskDesk::answer(const msg::TaskRequest& r) {
  const std::string request = "task request " + std::to_string(r.request_id()) + " from '" + r.requester() + "'";
  TaskDecision d;
  if (const std::string bad = bad_task_id(r.task_id()); !bad.empty()) {
    d = {false, request + " rejected: " + bad};
  } else if (r.action() == msg::TASK_ADD) {
    d = add(dds::task_from_msg(r), request);
  } else if (r.action() == msg::TASK_CANCEL) {
    d = cancel(r.task_id(), request);
  } else {
    d = {false, request + " rejected: unknown action " + std::to_string(static_cast<int>(r.action()))};
  }
  msg::TaskReply reply;
  reply.requester(r.requester());
  reply.request_id(r.request_id());
  reply.task_id(r.task_id());
  reply.accepted(d.accepted);
  reply.reason(d.reason);
  if (!replies_.write(reply)) spdlog::warn("{}: the reply could not be written", request);
}

TaskDecision TaskDesk::add(Task task, const std::string& request) {
  if (const std::string bad = bad_task_id(task.id); !bad.empty()) return {false, request + " rejected: " + bad};
  TaskDecision d = core_.add_task(std::move(task), request);
  publish();  // its status at once: fleet_ctl task list right after sees it queued
  return d;
}

TaskDecision TaskDesk::cancel(const std::string& id, const std::string& request) {
  TaskDecision d = core_.cancel_task(id, request);
  publish();
  return d;
}

msg::TaskStatus TaskDesk::status_of(const std::string& id) const {
  msg::TaskStatus m;
  m.task_id(id);
  const TaskStatus* s = core_.tasks().board().status(id);
  const Task* t = core_.tasks().board().task(id);
  if (!s || !t) return m;
  m.state(dds::to_msg(s->state));
  m.agent_id(s->agent);
  m.stop(static_cast<std::uint32_t>(s->stop));
  m.stops(static_cast<std::uint32_t>(t->stops.size()));
  m.target(dds::to_msg(t->stops[std::min(s->stop, t->stops.size() - 1)].position));
  m.laps(s->laps);
  m.repeat(t->repeat);
  m.priority(t->priority);
  m.accepted_at(s->arrived_s);
  m.assigned_at(s->assigned_s);
  m.finished_at(s->finished_s);
  m.stalled(core_.task_stalled(id));
  std::string reason = core_.task_reason(id);
  if (m.stalled()) reason = "its agent has made no progress for a minute or more" + (reason.empty() ? "" : "; " + reason);
  m.reason(reason);
  return m;
}

void TaskDesk::publish_all() {
  for (const TaskStatus& s : core_.tasks().board().list()) statuses_.write(status_of(s.id));
}

std::string TaskDesk::list_json() const {
  std::vector<msg::TaskStatus> all;
  for (const TaskStatus& s : core_.tasks().board().list()) all.push_back(status_of(s.id));
  return dds::task_statuses_json(all);
}

http::TaskOutcome TaskDesk::decide(const http::TaskCall& call, std::uint64_t n) {
  using Kind = http::TaskOutcome::Kind;
  const std::string request = "web task request " + std::to_string(n);
  TaskDecision d;
  switch (call.kind) {
    case http::TaskCall::Kind::List: return {Kind::Accepted, "", list_json()};
    case http::TaskCall::Kind::Add: d = add(call.task, request); break;
    case http::TaskCall::Kind::Cancel: d = cancel(call.id, request); break;
  }
  return {d.accepted ? Kind::Accepted : Kind::Rejected, d.reason, ""};
}

void TaskDesk::publish() {
  for (const std::string& id : core_.take_task_changes()) statuses_.write(status_of(id));
  for (const std::string& id : core_.take_forgotten_tasks()) {
    msg::TaskStatus m;
    m.task_id(id);
    statuses_.unregister(m);
  }
}

}  // namespace fleet
