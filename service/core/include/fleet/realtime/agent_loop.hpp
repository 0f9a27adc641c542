#pragma once
// The real-time side of an agent process without DDS: one robot (fleet_agent) or many
// on one sampling clock (fleet_agent_swarm), and the same in fleet_chaos's virtual
// time. Each robot is a SimulatedAgent (exact steps within its own limits, following
// one committed plan at a time: committed_future.hpp); the process samples on the
// coordinator's tick grid (SampleClock, locked by the waits commands report) and takes
// every step that fell due when it wakes late: the robot did not stop meanwhile, and
// its plan is what it did. A robot without commands for the watchdog period is logged;
// its plan brakes it to rest (braking earlier than its plan would leave the future the
// coordinator checked the others against). Times are seconds of the caller's clock.
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "fleet/realtime/latency_log.hpp"
#include "fleet/realtime/sample_phase_lock.hpp"
#include "fleet/realtime/simulated_agent.hpp"

namespace fleet {

struct AgentSetup {
  std::string id;
  AgentState start;
  double max_accel = 1.0;  ///< m/s^2
  double max_speed = 0.5;  ///< m/s
  double radius = 0.2;     ///< m (its own wall check)
  std::uint64_t tick = 0;  ///< its tick numbers so far
  bool aligned = false;    ///< they are the coordinator's already (a process carrying a running robot on)
};

struct AgentLoopOptions {
  double dt = 0.05;        ///< s
  double watchdog = 0.5;   ///< s without a command before a robot brakes on its own
  double target_wait = kTargetStateWait;  ///< s a state should wait at the coordinator
  /// Many robots in one process: their states go out one after the other, so the wait
  /// aimed at grows while some of them are answered a tick late, and shrinks back slowly.
  bool adaptive_target = false;
  bool record_latency = false;  ///< keep state-to-command latencies (latencies())
  const WallMap* walls = nullptr;  ///< the robots refuse plans that bring them nearer a wall (none: no check)
};

/// A command as received (AgentCommand): the plan of tick `tick`, anchored at `anchor`
/// for the robot being in `expected` there, driving `acceleration` through `valid_through`.
struct CommandIn {
  std::string agent_id;
  Vec2 acceleration{0.0, 0.0};
  std::uint64_t tick = 0, state_tick = 0, valid_through = 0;
  double state_wait = 0.0;
  std::uint64_t anchor = 0;
  AgentState expected;
  std::uint32_t numbering = 0;  ///< of the robot's ticks it was computed in
  std::uint32_t term = 0;       ///< of the daemon that sent it (SimulatedAgent::receive)
};

/// A state to publish (AgentState), with the plan that drove the step that ended in it.
struct StateOut {
  std::size_t agent = 0;  ///< index into the loop's robots
  std::uint64_t tick = 0;
  AgentState state;
  std::uint32_t command_lag = kNoCommandLag;
  Plan plan;
  std::uint64_t heard_tick = 0, heard_at = 0;  ///< the newest plan received, and the robot's tick then
  std::uint32_t numbering = 0;  ///< which numbering its ticks are in (SimulatedAgent::numbering)
  std::uint32_t term = 0;       ///< the highest term of the commands it received (SimulatedAgent::term)
};

class AgentLoop {
 public:
  using Log = std::function<void(bool warning, const std::string&)>;
  AgentLoop(std::vector<AgentSetup> robots, AgentLoopOptions options, Log log = {});

  /// The first sample, at `now`: every robot's state of tick 0 into `out`.
  void start(double now, std::vector<StateOut>& out);
  /// One command received at `now` (dropped when it is for no robot of ours or invalid).
  void receive(const CommandIn& c, double now);
  /// Every step that fell due by `now`, each robot's new state into `out`.
  void step_due(double now, std::vector<StateOut>& out);
  /// When the process should wake next (its next sample), s.
  double next_wake() const { return clock_.next(); }

  std::size_t size() const { return robots_.size(); }
  /// A robot carried on by a new process keeps the plan it was driving.
  void keep_plan(std::size_t i, const Plan& p) { robots_[i].agent.keep_plan(p); }
  const SimulatedAgent& robot(std::size_t i) const { return robots_[i].agent; }
  const std::string& id(std::size_t i) const { return robots_[i].id; }
  /// Robots without a command for the watchdog period (their plans brake them).
  std::size_t braking() const { return braking_; }
  /// Plans the robots' own wall checks refused.
  std::uint64_t refused_plans() const;
  const std::vector<LatencySample>& latencies() const { return latencies_; }
  /// Commands dropped as invalid (non-finite, beyond alpha, for a state not yet sent).
  std::uint64_t invalid_commands() const { return invalid_; }
  /// Commands dropped for a term lower than one their robot had received.
  std::uint64_t fenced_commands() const { return fenced_; }

 private:
  struct Robot {
    std::string id;
    SimulatedAgent agent;
    double last_command = 0.0;
    bool gone = false;           ///< no command for the watchdog period
    std::uint64_t answered = 0;  ///< newest state tick whose latency was counted
    std::deque<std::pair<std::uint64_t, double>> sent;  ///< recent (state tick, when published)
  };
  void publish(std::size_t i, std::uint32_t lag, double now, std::vector<StateOut>& out);

  AgentLoopOptions o_;
  Log log_;
  std::vector<Robot> robots_;
  std::map<std::string, std::size_t> index_;
  SampleClock clock_;
  double target_;
  bool missed_ = false;
  double shortest_wait_ = 1e9;  ///< over the commands answering our newest states
  std::size_t braking_ = 0;
  std::vector<LatencySample> latencies_;
  std::uint64_t invalid_ = 0, fenced_ = 0;
  double last_invalid_note_ = -1e9, last_fenced_note_ = -1e9;
};

}  // namespace fleet
