#pragma once
// One simulated robot over DDS: a SimulatedAgent (exact double integrator within
// its own limits; a command drives only the steps it is valid for, else the robot
// brakes) that publishes its state once per step. In real time it samples on the
// coordinator's tick clock (SamplePhaseLock, from the wait each command reports).
// It logs when commands stop for longer than the watchdog period and brakes to
// rest (in lockstep: only once the daemon is gone, by the liveliness of its
// World writer).
#include <atomic>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "fleet/dds/fleet_participant.hpp"
#include "fleet/dynamics/double_integrator.hpp"
#include "fleet/realtime/agent_loop.hpp"
#include "fleet/realtime/latency_log.hpp"
#include "fleet/realtime/participant_lease.hpp"
#include "fleet/realtime/sample_phase_lock.hpp"
#include "fleet/realtime/simulated_agent.hpp"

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
  std::string latency_out;   ///< write state-to-command latencies here at exit (fleet/realtime/latency_log.hpp)
  double target_wait = kTargetStateWait;  ///< s a state should wait at the coordinator (real time)
  std::string security_dir;  ///< DDS Security credentials (make-fleet-pki.sh OUT); empty: off
  std::string identity;      ///< identity to present (default: agent-ID)
};

class AgentNode {
 public:
  explicit AgentNode(AgentNodeOptions options);
  /// Runs until `stop`; returns the exit code.
  int run(const std::atomic<bool>& stop);

 private:
  int run_lockstep(const std::atomic<bool>& stop);
  /// Real time: the shared AgentLoop (fleet/realtime/agent_loop.hpp) with one robot.
  int run_realtime(const std::atomic<bool>& stop);
  void publish_state(std::uint32_t command_lag);
  void publish(const StateOut& s);
  void take_commands(double now);
  /// Speak only once a coordinator can answer: a state the daemon sees before our
  /// command reader has matched would get its command lost (commands are volatile).
  void wait_for_coordinator(const std::atomic<bool>& stop);

  /// Makes the participant, its writers and readers, and announces the agent.
  void connect();
  /// After a stop of `stopped` s that the daemon may have dropped this process for:
  /// leaves the domain and joins it again as a new participant (fleet/realtime/
  /// participant_lease.hpp), the robot carrying on as it was.
  void rejoin(double stopped);

  AgentNodeOptions o_;
  std::unique_ptr<dds::FleetParticipant> participant_;  ///< made again by rejoin()
  dds::Writer<msg::AgentInfo> info_writer_;
  dds::Writer<msg::AgentState> state_writer_;
  dds::Reader<msg::AgentCommand> command_reader_;
  dds::Reader<msg::World> world_reader_;  ///< only for the daemon's liveliness
  SimulatedAgent sim_;           ///< lockstep
  std::unique_ptr<WallMap> walls_;  ///< real time: the daemon's walls, for the robot's own check
  SampleClock clock_;  ///< real time: when to step (and braking, in lockstep too)
  bool braking_ = false;
  double last_command_ = 0.0, last_publish_ = 0.0, last_invalid_note_ = -1e9;
  std::map<std::uint64_t, double> sent_at_;  ///< tick -> wall time it was published
  std::vector<LatencySample> latencies_;
  StopWatcher stop_watcher_;  ///< this process's stops (a rejoin after one past the lease)
};

}  // namespace fleet
