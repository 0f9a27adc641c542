#pragma once
// Sends a stream of tasks to the daemon over DDS as the fleet's clock reaches each
// one's arrival time, and follows every task's status: the task feeder of a lifelong
// run over DDS (fleet_lifelong, the DDS tests). Requests go out on a few requester
// keys in turn, each key's next request only after the daemon answered its last (a
// keep-last-1 instance holds one request at a time).
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "fleet/dds/fleet_participant.hpp"
#include "fleet/lifelong/task.hpp"

namespace fleet {

/// What the feeder knows of one task it sent.
struct FedTask {
  double due = 0.0;           ///< s of the fleet's clock it was to arrive at
  bool sent = false, answered = false, accepted = false;
  std::string reply;          ///< the daemon's answer
  bool has_status = false;
  msg::TaskStatus status;     ///< the newest
  bool stalled_seen = false;  ///< some status said its agent made no progress for long
};

class TaskFeeder {
 public:
  /// `tasks`: (arrival s on the fleet's clock, task), in any order.
  TaskFeeder(dds::FleetParticipant& participant, std::vector<std::pair<double, Task>> tasks,
             const std::string& name = "fleet_lifelong");

  /// Whether the daemon's task endpoints have matched ours.
  bool matched() const;
  /// Sends what is due at `clock` (s) and takes the replies and statuses that came.
  void step(double clock);
  /// Tasks due by `clock` that are not yet sent or answered.
  std::size_t behind(double clock) const;

  const std::map<std::string, FedTask>& tasks() const { return fed_; }
  std::size_t sent() const { return sent_; }
  std::size_t accepted() const;
  std::size_t done() const;

 private:
  void take();

  std::vector<std::pair<double, Task>> queue_;  ///< by arrival
  std::size_t next_ = 0, sent_ = 0;
  std::map<std::string, FedTask> fed_;
  std::vector<std::string> keys_;               ///< requester keys
  std::vector<std::string> waiting_on_;         ///< per key: the task whose reply it waits for ("": free)
  std::map<std::uint32_t, std::string> by_request_;
  std::uint32_t request_ = 0;
  dds::Writer<msg::TaskRequest> requests_;
  dds::Reader<msg::TaskReply> replies_;
  dds::Reader<msg::TaskStatus> statuses_;
};

}  // namespace fleet
