#pragma once
// A fleet over DDS: starts the daemon and one agent process per scenario agent
// (or the agents in a few swarm processes), records every agent's states and
// statuses as an observer, and turns them into a RunRecord for the core metrics.
// Used by fleet_launch and the DDS tests.
#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fleet/dds/fleet_participant.hpp"
#include "fleet/dynamics/double_integrator.hpp"
#include "fleet/metrics/measured_safety.hpp"
#include "fleet/scenario/scenario.hpp"
#include "fleet/sim/run_record.hpp"
#include "process_group.hpp"

namespace fleet {

struct FleetRunOptions {
  std::string scenario_file;
  std::string controller = "spgp";
  std::string qp_solver = "auto";  ///< the daemon's --qp-solver
  std::uint64_t seed = 1;
  int domain = 0;
  bool lockstep = true;
  int capacity = dds::kDefaultCapacity;  ///< fleet size every process sizes its DDS limits for
  int swarm = 0;               ///< 0: one fleet_agent per agent; K > 0: the agents split into K
                               ///< fleet_agent_swarm processes (real time only)
  std::string bin_dir;         ///< where fleet_daemon and fleet_agent live
  std::string log_dir;         ///< per-process logs (empty: inherit stdout)
  double watchdog = 0.5;       ///< agents' command watchdog, s
  std::vector<std::string> daemon_args;  ///< extra daemon arguments
  /// Also a standby daemon: the daemon runs as `--role primary --name
  /// fleet_daemon`, the standby as `--role standby --name fleet_standby` with the same
  /// arguments (its log: standby.log; secured, the identity daemon-standby, which
  /// make-fleet-pki.sh --daemons standby issues); docs/operations.md, "A standby daemon".
  bool standby = false;
  /// The standby's extra arguments instead of daemon_args (e.g. its own --journal);
  /// empty: daemon_args.
  std::vector<std::string> standby_args;
  /// Words run before the daemon's command line (e.g. `ip netns exec NS` to put it in
  /// another network namespace); the prefix must exec the daemon, so that signals
  /// reach it.
  std::vector<std::string> daemon_prefix;
  /// The same for the standby (unset: daemon_prefix; empty: none, e.g. the standby on
  /// the launcher's side of a network partition, deploy/netfault.sh --case standby).
  std::optional<std::vector<std::string>> standby_prefix;
  bool measure_latency = false;  ///< agents write their state-to-command latencies into log_dir
  /// DDS Security credentials (make-fleet-pki.sh OUT) every process presents: the daemon
  /// "daemon", agents "agent-ID", swarm J "swarm-J", this recorder "operator-launcher".
  /// Empty: security off.
  std::string security_dir;
  /// Agent id -> the program run for it instead of fleet_agent, with fleet_agent's
  /// command line (e.g. fleet_cyclone_agent, a third-party agent; docs/interop.md). A
  /// name without '/' is looked up in bin_dir. Not with `swarm`.
  std::map<std::string, std::string> agent_programs;
};

/// Parses `ID=PATH` (fleet_launch --agent-program) into `programs`; throws
/// std::invalid_argument naming what is wrong.
void add_agent_program(std::map<std::string, std::string>& programs, const std::string& spec);

/// The daemon's tick budget as its diagnostics said it, and the agents' latencies.
struct RunTiming {
  std::uint64_t ticks = 0;     ///< the daemon's ticks (from its last diagnostics)
  std::uint64_t overruns = 0;  ///< ticks that did not finish within their period, and skipped periods
  double on_time_ratio = 0.0;  ///< 1 - overruns / (ticks + skipped), 0 without diagnostics
  double max_compute_ms = 0.0; ///< over the diagnostics received (the newest of each poll)
  double median_compute_ms = 0.0;  ///< the same ticks' median
  double max_late_ms = 0.0;
  double max_margin_m = 0.0;
  std::uint64_t fallbacks = 0;  ///< braking fallbacks, summed over the diagnostics received
  std::size_t diagnostics = 0; ///< samples received
  std::size_t latency_samples = 0;
  double latency_median_ms = 0.0, latency_p99_ms = 0.0, latency_max_ms = 0.0;
  /// How long before their tick was due (T_k) the states reached the daemon (what
  /// the agents' phase locks aim at).
  double state_wait_median_ms = 0.0, state_wait_p99_ms = 0.0;
};

class FleetRun {
 public:
  FleetRun(const Scenario& scenario, FleetRunOptions options);
  ~FleetRun();

  void start_daemon();
  void stop_daemon(int sig = 15);
  /// Sends `sig` to the daemon without waiting (SIGSTOP/SIGCONT: a daemon that is
  /// alive but does not answer for a while).
  void signal_daemon(int sig);
  /// The standby daemon (FleetRunOptions::standby): start it, send it a signal.
  void start_standby();
  void signal_standby(int sig);
  pid_t standby_pid() const { return standby_; }
  /// The daemon that commands, from the newest diagnostics that said so (its name and
  /// term; empty before any).
  const std::string& commander() const { return commander_; }
  std::uint32_t commander_term() const { return commander_term_; }
  /// Per agent: the largest gap between two commands it received, in its steps, from
  /// its states' heard_at_tick (0 before two), and the highest term it reported.
  std::uint64_t largest_command_gap(std::size_t i) const { return command_gap_[i].largest; }
  std::uint32_t agent_term(std::size_t i) const { return command_gap_[i].term; }
  /// s from this run's making until every agent's state said it had received a command:
  /// the daemon and every agent discovered and matched both ways (as the recorder saw it,
  /// which matches too: an upper bound); -1 until then.
  double all_commanded_after() const { return all_commanded_s_; }
  /// Starts agent i's own fleet_agent process (not with `swarm`).
  void start_agent(std::size_t i);
  void kill_agent(std::size_t i, int sig = 9);
  /// Sends `sig` to agent i's process without waiting (SIGSTOP/SIGCONT).
  void signal_agent(std::size_t i, int sig);
  /// The daemon's process id, -1 before start_daemon; agent i's (not with `swarm`).
  pid_t daemon_pid() const { return daemon_; }
  pid_t agent_pid(std::size_t i) const { return agents_.at(i); }
  /// Starts swarm process j of `swarm` (agents [j N / K, (j + 1) N / K)).
  void start_swarm(int j);
  /// The daemon, then every agent (one process each, or the swarm processes).
  void start_all();

  /// Records samples for up to `seconds` of wall time.
  void poll(double seconds);
  /// Polls until `done` holds or `timeout_s` seconds of wall time (a clock, not
  /// counted polls: a poll returns as soon as a sample arrives) have passed;
  /// returns whether it held.
  template <typename Pred>
  bool poll_until(Pred done, double timeout_s) {
    using Clock = std::chrono::steady_clock;
    const Clock::time_point end = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                     std::chrono::duration<double>(timeout_s));
    while (!done()) {
      const double left = std::chrono::duration<double>(end - Clock::now()).count();
      if (left <= 0.0) return done();
      poll(std::min(0.02, left));
    }
    return true;
  }
  /// Ends a run's recording: waits (up to `timeout_s`) until every agent's
  /// states are recorded up to the newest tick any agent reached (the last
  /// samples of a lockstep tick arrive one by one), and returns the tick a
  /// record should end at, as the in-process simulator would: the first tick at
  /// which every agent was at its goal, else the one at the scenario's time
  /// limit, else the newest complete one.
  std::uint64_t settle(double timeout_s = 2.0);

  bool all_arrived() const;
  bool at_goal(std::size_t i) const;
  /// Latest status of agent `id` (mode, reason), if any.
  const msg::AgentStatus* status(const std::string& id) const;
  std::size_t samples(std::size_t i) const { return tracks_[i].size(); }
  /// Latest recorded state (the scenario start, at rest, before any sample).
  AgentState latest(std::size_t i) const {
    return tracks_[i].empty() ? AgentState{scenario_.agents[i].start, Vec2::Zero()} : tracks_[i].rbegin()->second;
  }
  std::uint64_t latest_tick(std::size_t i) const { return tracks_[i].empty() ? 0 : tracks_[i].rbegin()->first; }

  /// Every state recorded of agent i, by tick: measured ones only (no gap filled).
  const std::map<std::uint64_t, AgentState>& track(std::size_t i) const { return tracks_[i]; }
  /// Every recorded position of agent i, in tick order.
  std::vector<Vec2> positions(std::size_t i) const {
    std::vector<Vec2> out;
    for (const auto& [tick, s] : tracks_[i]) out.push_back(s.position);
    return out;
  }
  /// The recorded trajectories as a RunRecord (positions, velocities): entry k of
  /// every track is tick k, up to `last_tick` or the first tick some agent's
  /// recording lacks, whichever comes first.
  RunRecord record(std::uint64_t last_tick = UINT64_MAX) const;
  /// Ticks every agent has recorded without a gap, from 0 (0: some agent has none).
  std::size_t complete_ticks() const;
  /// Ticks below the last recorded one with no state, summed over agents: lost by
  /// the recorder, or never published because the lockstep daemon held the agent as
  /// stale and moved on (the agent then jumps to the daemon's tick). 0 for a
  /// complete recording; otherwise record() is cut short at the first gap.
  std::size_t missing_ticks() const;
  /// Agent ticks filled by interpolation across a short gap while the agent moved.
  std::size_t interpolated_ticks() const { return interpolated_; }
  /// The run's verdict from the measured states alone (no filled tick): every state
  /// recorded, past any gap, against the walls and the others' states of its tick.
  MeasuredSafety measured() const;
  /// Stops every process (SIGTERM, then SIGKILL after a grace period).
  void shutdown();
  /// How the processes stopped by shutdown() ended (exit codes, any SIGKILLed), and
  /// those check_processes() found ended before.
  const std::vector<ChildExit>& exits() const { return exits_; }
  /// The processes that have ended by themselves since the last call (kept in exits()).
  std::vector<ChildExit> check_processes();
  /// The tick budget from the diagnostics, and (after shutdown, with
  /// measure_latency) the agents' state-to-command latencies: from publishing a
  /// state to receiving the command computed from it, on the agent's clock.
  RunTiming timing() const;

  /// The newest tick the commanding daemon's diagnostics named (0 before any): the
  /// fleet's clock is this times the control period.
  std::uint64_t daemon_tick() const { return daemon_tick_; }

  /// The recorder's participant. Secured lockstep, start_all() may replace it (a
  /// discovery that stalled): take it after start_all() there.
  dds::FleetParticipant& participant() { return *observer_; }

 private:
  Scenario scenario_;
  FleetRunOptions o_;
  ProcessGroup procs_;
  std::unique_ptr<dds::FleetParticipant> observer_;
  dds::Reader<msg::AgentState> states_;
  dds::Reader<msg::AgentStatus> statuses_;
  dds::Reader<msg::TickDiagnostics> diagnostics_;
  RunTiming budget_;
  std::uint64_t daemon_tick_ = 0;
  std::vector<double> compute_ms_;  ///< of the diagnostics received
  pid_t daemon_ = -1, standby_ = -1;
  std::string commander_;
  std::uint32_t commander_term_ = 0;
  struct CommandGap {
    std::uint64_t heard_tick = 0, heard_at = 0, largest = 0;
    std::uint32_t term = 0;
    bool commanded = false;  ///< a state said it had received a command
  };
  std::vector<CommandGap> command_gap_;
  std::chrono::steady_clock::time_point made_ = std::chrono::steady_clock::now();
  std::size_t commanded_agents_ = 0;
  double all_commanded_s_ = -1.0;
  std::vector<std::string> daemon_argv(bool standby) const;
  std::vector<pid_t> agents_;
  std::vector<pid_t> swarms_;
  std::map<std::string, std::size_t> index_;
  std::vector<std::map<std::uint64_t, AgentState>> tracks_;
  std::size_t interpolated_ = 0;
  FilledTicks filled_;  ///< ticks of tracks_ fill_gap wrote
  /// (Re)creates the recorder's participant and its readers.
  void join_domain();
  void fill_gap(std::map<std::uint64_t, AgentState>& track, std::uint64_t tick, const AgentState& next);
  std::map<std::string, msg::AgentStatus> status_;
  std::vector<ChildExit> exits_;
  struct Unverified {
    msg::AgentState state;
    eprosima::fastdds::dds::SampleInfo info;
    std::chrono::steady_clock::time_point since;
  };
  std::vector<Unverified> unverified_;  ///< secured: states whose writer is not yet discovered
  std::size_t unverified_dropped_ = 0;  ///< of them, dropped after waiting
};

}  // namespace fleet
