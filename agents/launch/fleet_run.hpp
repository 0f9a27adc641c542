#pragma once
// A fleet over DDS: starts the daemon and one agent process per scenario agent,
// records every agent's states and statuses as an observer, and turns them into
// a RunRecord for the core metrics. Used by fleet_launch and the DDS tests.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "fleet/dds/fleet_participant.hpp"
#include "fleet/dynamics/double_integrator.hpp"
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
  std::string bin_dir;         ///< where fleet_daemon and fleet_agent live
  std::string log_dir;         ///< per-process logs (empty: inherit stdout)
  double watchdog = 0.5;       ///< agents' command watchdog, s
  std::vector<std::string> daemon_args;  ///< extra daemon arguments
};

class FleetRun {
 public:
  FleetRun(const Scenario& scenario, FleetRunOptions options);
  ~FleetRun();

  void start_daemon();
  void stop_daemon(int sig = 15);
  void start_agent(std::size_t i);
  void kill_agent(std::size_t i, int sig = 9);
  void start_all();

  /// Records samples for up to `seconds` of wall time.
  void poll(double seconds);
  /// Polls until `done` holds or `timeout_s` passes; returns whether it held.
  template <typename Pred>
  bool poll_until(Pred done, double timeout_s) {
    const double step = 0.02;
    for (double t = 0; t < timeout_s; t += step) {
      poll(step);
      if (done()) return true;
    }
    return done();
  }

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

  /// Every recorded position of agent i, in tick order.
  std::vector<Vec2> positions(std::size_t i) const {
    std::vector<Vec2> out;
    for (const auto& [tick, s] : tracks_[i]) out.push_back(s.position);
    return out;
  }
  /// The recorded trajectories as a RunRecord (positions, velocities): entry k of
  /// every track is tick k, up to the first tick some agent's recording lacks.
  RunRecord record() const;
  /// Ticks below the last recorded one with no state, summed over agents: lost by
  /// the recorder, or never published because the lockstep daemon held the agent as
  /// stale and moved on (the agent then jumps to the daemon's tick). 0 for a
  /// complete recording; otherwise record() is cut short at the first gap.
  std::size_t missing_ticks() const;
  /// Stops every process (SIGTERM, then SIGKILL after a grace period).
  void shutdown();

  dds::FleetParticipant& participant() { return *observer_; }

 private:
  Scenario scenario_;
  FleetRunOptions o_;
  ProcessGroup procs_;
  std::unique_ptr<dds::FleetParticipant> observer_;
  dds::Reader<msg::AgentState> states_;
  dds::Reader<msg::AgentStatus> statuses_;
  pid_t daemon_ = -1;
  std::vector<pid_t> agents_;
  std::map<std::string, std::size_t> index_;
  std::vector<std::map<std::uint64_t, AgentState>> tracks_;
  std::map<std::string, msg::AgentStatus> status_;
};

}  // namespace fleet
