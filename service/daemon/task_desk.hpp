#pragma once
// The daemon's task topics around the core's tasks (Coordinator::add_task, ...):
// TaskRequests in, a TaskReply to each, a TaskStatus per task when it changes
// (docs/wire-protocol.md, "Tasks").
#include <cstdint>
#include <map>
#include <string>

#include "fleet/coordination/coordinator.hpp"
#include "fleet/dds/fleet_participant.hpp"
#include "fleet/http/task_inbox.hpp"

namespace fleet {

/// At most this many bytes in a task id (as an agent id: dds::kMaxAgentIdLength).
constexpr std::size_t kMaxTaskIdLength = 200;

class TaskDesk {
 public:
  TaskDesk(dds::FleetParticipant& participant, Coordinator& core);

  /// Takes the requests that arrived. Commanding, each is decided and answered; a
  /// standby leaves them to the commander (its answer would contradict it).
  void drain(bool commanding);
  /// After a tick (commanding): the statuses of the tasks that changed; those the core
  /// forgot are unregistered.
  void publish();
  /// The status of every task the core holds (a new participant's writer has none).
  void publish_all();
  /// A task from another front end (the web view), decided alike.
  TaskDecision add(Task task, const std::string& request);
  TaskDecision cancel(const std::string& id, const std::string& request);
  /// Every task the core holds, as GET /api/tasks gives them (dds/task_json.hpp).
  std::string list_json() const;
  /// Decides a call from the web view (`n` numbers it in the reasons: "web task 3").
  http::TaskOutcome decide(const http::TaskCall& call, std::uint64_t n);

 private:
  void answer(const msg::TaskRequest& r);
  msg::TaskStatus status_of(const std::string& id) const;

  Coordinator& core_;
  dds::Reader<msg::TaskRequest> requests_;
  dds::Writer<msg::TaskReply> replies_;
  dds::Writer<msg::TaskStatus> statuses_;
  /// The requesters by their request instance: when a requester's writer is gone, its
  /// reply instance is unregistered (each fleet_ctl is a requester of its own, and the
  /// reply writer holds at most dds::kTaskRequesters instances).
  std::map<eprosima::fastrtps::rtps::InstanceHandle_t, std::string> requesters_;
};

}  // namespace fleet
