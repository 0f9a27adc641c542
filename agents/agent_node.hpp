#pragma once
// One simulated robot: integrates its own double-integrator dynamics, publishes
// its state, applies the coordinator's latest command, and brakes to rest on its
// own when commands stop for longer than the watchdog period (in lockstep: only
// once the daemon is gone, by the liveliness of its World writer).
#include <atomic>
#include <map>
#include <string>
#include <vector>

#include "fleet/dds/fleet_participant.hpp"
#include "fleet/dynamics/double_integrator.hpp"

namespace fleet {

struct AgentNodeOptions {
  std::string id;
  int domain = 0;
  int capacity = dds::kDefaultCapacity;  ///< fleet size the DDS limits are sized for (agents)
  Vec2 start{0.0, 0.0};      ///< m
  double radius = 0.2;       ///< m
  double max_accel = 1.0;    ///< m/s^2
  double max_speed = 0.5;    ///< m/s
  double dt = 0.05;          ///< s
  bool lockstep = false;     ///< step once per command of the current tick
  double watchdog = 0.5;     ///< s without a command before braking on its own (lockstep:
                             ///< and the daemon's World writer is not alive)
  double republish = 0.2;    ///< s between repeats of an unanswered lockstep state
  std::string latency_out;   ///< write state-to-command latencies (s), one per line
};

class AgentNode {
 public:
  explicit AgentNode(AgentNodeOptions options);
  /// Runs until `stop`; returns the exit code.
  int run(const std::atomic<bool>& stop);

 private:
  void publish_state();
  void apply(const Vec2& u);

  AgentNodeOptions o_;
  dds::FleetParticipant participant_;
  dds::Writer<msg::AgentInfo> info_writer_;
  dds::Writer<msg::AgentState> state_writer_;
  dds::Reader<msg::AgentCommand> command_reader_;
  dds::Reader<msg::World> world_reader_;  ///< only for the daemon's liveliness
  AgentState state_;
  std::uint64_t tick_ = 0;
  bool braking_ = false;
  std::map<std::uint64_t, double> sent_at_;  ///< tick -> wall time it was published
  std::vector<double> latencies_;
};

}  // namespace fleet
