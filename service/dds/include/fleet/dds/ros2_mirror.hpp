#pragma once
// The fleet's topics under ROS 2's naming, for ROS 2 tools (`ros2 topic echo
// /fleet/agent_state`): the daemon's states, commands, statuses, diagnostics and map,
// written again on keyless topics "rt/fleet/..." with the types rosidl makes of
// idl/ros2/fleet_msgs/msg/*.msg ("fleet_msgs::msg::dds_::AgentState_"). Read-only
// for ROS 2: the control path stays on the keyed fleet/ topics (docs/interop.md).
#include <memory>
#include <string>

#include "fleet/dds/fleet_participant.hpp"
#include "fleet/dds/topics.hpp"

namespace fleet::dds {

/// "rt/" + the fleet topic's name: ROS 2 shows "rt/fleet/agent_state" as /fleet/agent_state.
std::string ros2_topic_name(TopicId t);
/// The ROS 2 type name of a mirrored topic, e.g. "fleet_msgs::msg::dds_::AgentState_";
/// empty for a topic that is not mirrored (agent_info, goal_request).
std::string ros2_type_name(TopicId t);

class Ros2Mirror {
 public:
  /// Writers on `participant`'s domain, reliable, volatile (the map transient-local),
  /// keeping the newest `depth` samples of each topic (one tick of a fleet of that
  /// many agents). Throws std::runtime_error on a secured participant: its permissions
  /// grant no rt/ topic (SROS 2 enclaves are not supported), or when a writer cannot be made.
  Ros2Mirror(FleetParticipant& participant, int depth);
  ~Ros2Mirror();
  Ros2Mirror(const Ros2Mirror&) = delete;
  Ros2Mirror& operator=(const Ros2Mirror&) = delete;

  void publish(const msg::AgentState& m);
  void publish(const msg::AgentCommand& m);
  void publish(const msg::AgentStatus& m);
  void publish(const msg::TickDiagnostics& m);
  void publish(const msg::World& m);

 private:
  struct Endpoints;
  std::unique_ptr<Endpoints> e_;
};

}  // namespace fleet::dds
