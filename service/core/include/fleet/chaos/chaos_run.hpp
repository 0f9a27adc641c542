#pragma once
// A deterministic fault simulator for the real-time fleet: the daemon's decisions
// (Coordinator) and the agent processes' loops (AgentLoop, SimulatedAgent,
// SampleClock) are the very code the DDS programs run, joined by modelled channels
// in virtual time (fault_profile.hpp), with a modelled CPU for every process. One
// seed fixes every draw, so a run replays bit for bit. What the robots did is read
// from the robots themselves, every tick (the ground truth), not from what a
// receiver happened to get: the verdict (collisions, separation, arrivals) comes
// from measured states only. Seconds of virtual time; world frame, SI units.
#include <cstdint>
#include <string>
#include <vector>

#include "fleet/chaos/fault_profile.hpp"
#include "fleet/coordination/coordinator.hpp"
#include "fleet/coordination/failover_role.hpp"
#include "fleet/metrics/run_metrics.hpp"
#include "fleet/scenario/scenario.hpp"
#include "fleet/sim/run_record.hpp"

namespace fleet {

struct ChaosOptions {
  FaultProfile faults;
  std::uint64_t seed = 1;             ///< every fault draw (the controller's own seed is coordinator.controller.seed)
  CoordinatorOptions coordinator;     ///< real time (lockstep is forced off)
  std::size_t agents_per_process = 1; ///< > 1: swarm processes, robots in scenario order
  double time_limit = 0.0;            ///< virtual s (0: the scenario's)
  double start_spread = 0.5;          ///< agent processes start uniformly within this, s
  /// Check the certificate from outside at every tick: every pair of futures the daemon
  /// holds (O(futures^2): for small worlds).
  bool check_pairs = false;
  /// A standby daemon beside the primary (fleet_daemon --role: FailoverRole; docs/
  /// wire-protocol.md, "Standby"): it reads the states over links of its own, hears the
  /// primary's diagnostics and commands over the daemons' link, and takes over when the
  /// primary falls silent; the robots' readers take the strongest live daemon's commands
  /// (a dead one's stays matched for 2 s). faults.crashes.daemon_crash_at crashes the
  /// primary; with daemon_restart >= 0 it comes back (as the rule makes it: a standby).
  bool standby = false;
  FailoverParams failover;
  /// (at, length) s: the primary stopped (SIGSTOP) then resumed (SIGCONT). A stop as
  /// long as the participant lease (2 s) drops it at the robots and the standby, and
  /// them at it: its links are down from the lease's end until 2 s after the resume.
  std::vector<std::pair<double, double>> primary_stops;
  /// Robots (by scenario index) whose processes' links to the primary do not come back
  /// after a stop that dropped it (Fast DDS 2.9's one-sided drop: the robot's participant
  /// dropped the primary's, which, resumed, kept the robot's and ignores its rediscovery;
  /// fleet/realtime/participant_lease.hpp) unless the primary rejoins as a new participant.
  std::vector<std::size_t> half_matched;
  /// The primary rejoins as a new participant after a stop its peers may have dropped it
  /// for (fleet_daemon does: may_have_been_dropped): what it had queued is gone with the
  /// old participant, and every link comes back at rediscovery.
  bool rejoin_after_stops = true;
  /// s at which the standby crashes, for good.
  std::vector<double> standby_crash_at;
};

/// The worst moment of a run: the smallest gap between two robots (or a robot and a
/// wall) on the robots' own states, with who and when.
struct ChaosWorst {
  double gap = 1e9;     ///< m; < 0 is an overlap
  std::uint64_t tick = 0;
  std::string what;     ///< "a1 and a3", "s1 and the walls"
};

struct ChaosResult {
  RunRecord record;     ///< every robot's own states, tick by tick
  RunMetrics metrics;   ///< from the record (collisions beyond 1e-6 m)
  ChaosWorst worst_pair, worst_wall;
  double overlap_seconds = 0.0;  ///< robot-ticks spent overlapping something, times dt
  bool all_arrived = false;
  bool all_at_rest = false;      ///< at the end, every robot at rest (|v| < 1e-9)
  double makespan = -1.0;        ///< s, when the last robot arrived (-1: not all)
  // What happened on the way.
  std::uint64_t states_sent = 0, states_lost = 0, commands_sent = 0, commands_lost = 0;
  std::uint64_t ticks = 0, overruns = 0, fallbacks = 0;
  std::uint64_t plans_sent = 0, plans_refused = 0;  ///< by the certificate
  /// Components the filter's time budget left unsolved, and robot-ticks without a plan
  /// for it (coordinator.filter_budget with coordinator.controller.filter_clock).
  std::uint64_t qp_deferred = 0, agents_deferred = 0;
  std::uint64_t plans_missed = 0;   ///< received but not taken (late, or computed for another state)
  std::uint64_t plans_refused_by_robots = 0;  ///< by the robots' own wall checks
  /// The protocol's own invariant, checked at every daemon tick: each robot's true state
  /// is on one of the futures the daemon holds for it. Any miss is a defect.
  std::uint64_t off_futures = 0;
  std::string first_off_future;  ///< which robot, when, and how far
  /// Robot-ticks a restarted daemon had not heard a robot yet and assumed it where the
  /// scenario starts it (its startup timeout passed; docs/math.md, A2): not checked.
  std::uint64_t assumed_unheard = 0;
  std::uint64_t pair_violations = 0;  ///< with check_pairs: pairs of held futures that touch
  std::string first_pair_violation;
  std::uint64_t daemon_stalls = 0, agent_stalls = 0, daemon_crashes = 0, agent_crashes = 0;
  /// With a standby: takeovers, step-downs, the first takeover's time (s; -1: none),
  /// commands a robot's reader dropped for a stronger owner, and commands robots refused
  /// for an older term.
  std::uint64_t takeovers = 0, step_downs = 0, ownership_dropped = 0, fenced_commands = 0;
  std::uint64_t rejoins = 0;  ///< new participants of the primary after its stops
  double first_takeover = -1.0;
  /// With a standby: robot-ticks at which the standby's controller was compared with the
  /// commander's (the same tick), those at which the commander's robot perturbed, and
  /// those at which their SPGP state differed (one perturbs and the other not, or towards
  /// another pseudo-goal), with the longest run of ticks in a row one robot's differed:
  /// after a takeover the new commander goes on from its own.
  std::uint64_t controller_robot_ticks = 0, controller_perturbing_ticks = 0, controller_disagreements = 0;
  std::uint64_t longest_controller_disagreement = 0;
  std::string first_controller_disagreement;
  /// The longest a robot's reader went between two commands it took, s (after its first).
  double longest_command_gap = 0.0;
  double longest_daemon_stall = 0.0, longest_agent_stall = 0.0;
  double virtual_seconds = 0.0;
};

/// Runs `scenario` under the options' faults until every robot has arrived (and its
/// last command has run out) or the time limit.
ChaosResult run_chaos(const Scenario& scenario, const ChaosOptions& options);

}  // namespace fleet
