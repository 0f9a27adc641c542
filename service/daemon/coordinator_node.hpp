#pragma once
// The fleet-manager daemon's node: DDS in and out around a FleetController.
// Agents announce themselves (AgentInfo), stream states, receive a command per
// tick; goals arrive as GoalRequests; a status per agent says what it is doing.
#include <atomic>
#include <deque>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "fleet/control/fleet_controller.hpp"
#include "fleet/dds/fleet_participant.hpp"
#include "fleet/dds/ros2_mirror.hpp"
#include "fleet/realtime/command_validity.hpp"
#include "fleet/realtime/tick_schedule.hpp"
#include "fleet/scenario/scenario.hpp"
#include "web_view.hpp"

namespace fleet {

struct DaemonOptions {
  int domain = 0;
  int capacity = dds::kDefaultCapacity;  ///< agents served at most (scenario agents plus joiners);
                                         ///< every DDS resource limit is sized from it
  bool lockstep = false;          ///< tick k waits for every agent's state of tick k
  double stale_after = 1.0;       ///< s without a state: the agent is stale (an obstacle)
  double lockstep_timeout = 0.3;  ///< s a lockstep tick waits before marking agents stale
  double lockstep_pace = 0.0;     ///< lockstep: ticks per wall-clock s at most (0: as fast as the
                                  ///< agents answer), to watch a reproducible run as it happens
  double state_grace = 0.003;     ///< real time: s past T_k a tick waits for a state of its period
                                  ///< still on its way (a miss costs that agent a whole period)
                                  ///< (below the agents' 0.5 s watchdog)
  double early_window = 0.0125;   ///< real time: s before T_k a tick may start once every live
                                  ///< agent's state of its period is in (a quarter period at
                                  ///< 20 Hz: the largest target wait of a swarm)
  double startup_timeout = 30.0;  ///< s lockstep waits for the scenario's agents at start
  double jump_margin = 0.5;       ///< m tolerated beyond what the dynamics allow
  double max_time = 0.0;          ///< simulated s after which the daemon exits (0: never)
  CommandValidityParams validity; ///< real time: command validity and barrier margin per agent
  double behind_log_period = 5.0; ///< s between warnings while the daemon is behind its period
  FleetControllerOptions controller;
  dds::Security security;         ///< DDS Security credentials (off unless security.dir is set)
  bool ros2_names = false;        ///< also write states, commands, statuses, diagnostics and the
                                  ///< map on ROS 2 named topics (dds/ros2_mirror.hpp)
  WebViewOptions web;             ///< the live web view (--http); off unless web.listen is set
};

class CoordinatorNode {
 public:
  /// `scenario` gives the world; its agents (may be none) are expected and keep
  /// their goals, in order, so a lockstep run equals the in-process simulator.
  CoordinatorNode(const Scenario& scenario, DaemonOptions options);
  ~CoordinatorNode();

  /// Runs until `stop` is set (or max_time); returns the process exit code.
  int run(const std::atomic<bool>& stop);

 private:
  struct Slot;
  void drain_inputs(double wall_now);
  void handle_info(const msg::AgentInfo& m, const eprosima::fastdds::dds::SampleInfo& info);
  void handle_state(const msg::AgentState& m, const eprosima::fastdds::dds::SampleInfo& info, double wall_now);
  void handle_goal(const msg::GoalRequest& m);
  /// A goal for agent `id` from DDS or the web view, decided alike; `request` names it
  /// in the status reason ("goal request 7", "web goal 3").
  http::GoalOutcome decide_goal(const std::string& id, const std::string& request, const Vec2& goal);
  /// A snapshot for the web view, a few times a second.
  void update_view(const msg::TickDiagnostics& d);
  std::size_t join(const std::string& id, const Vec2& at, double wall_now);
  void reject_unknown(const std::string& id, const std::string& reason);
  /// Secured: a sample for agent `id` from a writer not granted its partition.
  void refuse_impostor(const std::string& id, const char* what);
  /// Sets a refusal as agent `id`'s status reason, with a log line at most once a second.
  void refuse(Slot& s, const std::string& id, const std::string& why, double wall_now);
  /// Secured: creates agent `id`'s own state reader (in its partition).
  void listen_to_states_of(const std::string& id);
  /// Blocks until a state may have arrived, or the timeout passes.
  bool wait_for_states(double timeout_s);
  void report_refused();
  bool rejection_slot_free();
  bool tick_ready(std::uint64_t k) const;
  bool any_live() const;
  void update_staleness(double wall_now);
  /// One tick: commands for every live agent, statuses; fills `d` (but the timing).
  /// Why a state sample cannot be true (outside the world, faster than the agent's
  /// limit, an implausible or backward tick, a jump farther than its limits allow
  /// since the last accepted state), or "" when it can.
  std::string implausible(const Slot& s, const AgentSpec& spec, const msg::AgentState& m, const Vec2& p,
                          const Vec2& v, double wall_now) const;
  /// Real time: holds agent i as an obstacle where it can be when its newest state is
  /// older than its commands may drive (or it is stale); clears that when it is not.
  void hold_if_unheard(std::size_t i, double tick_start);
  /// Tick k, started at `tick_start`, due at `due_at` (T_k: the states' waits are
  /// reported against it).
  void compute_and_publish(std::uint64_t k, double tick_start, double due_at, msg::TickDiagnostics& d);
  void account(const TickTiming& timing, msg::TickDiagnostics& d);
  void publish_status(std::size_t i, std::uint64_t k, AgentMode mode);
  /// The same sample on its ROS 2 named topic, with --ros2-names.
  template <typename Msg>
  void mirror(const Msg& m) {
    if (ros2_) ros2_->publish(m);
  }

  Scenario scenario_;
  DaemonOptions options_;
  FleetController controller_;
  dds::IdGate gate_;  ///< the ids served; declared before the participant, whose filters use it
  dds::Arrivals arrivals_;  ///< secured: which agents' state readers have data (before the participant too)
  dds::FleetParticipant participant_;
  dds::Writer<msg::World> world_writer_;
  dds::Writer<msg::AgentCommand> command_writer_;
  dds::Writer<msg::AgentStatus> status_writer_;
  dds::Writer<msg::TickDiagnostics> diagnostics_writer_;
  std::unique_ptr<dds::Ros2Mirror> ros2_;  ///< with --ros2-names
  std::unique_ptr<DaemonWebView> web_;     ///< with --http
  std::uint64_t web_goals_ = 0;            ///< goals from the web view so far
  dds::Reader<msg::AgentInfo> info_reader_;
  dds::Reader<msg::AgentState> state_reader_;  ///< every agent's states (not secured)
  std::map<std::string, dds::Reader<msg::AgentState>> agent_states_;  ///< secured: one reader per agent
  std::vector<std::string> agent_state_ids_;  ///< by arrival tag
  double last_state_sweep_ = 0.0;
  struct UnverifiedInfo {
    msg::AgentInfo info;
    eprosima::fastdds::dds::SampleInfo sample;
    double since;  ///< wall-clock s it was first taken
  };
  std::vector<UnverifiedInfo> unverified_infos_;  ///< secured: announcements whose writer is not yet discovered
  dds::Reader<msg::GoalRequest> goal_reader_;
  std::vector<Slot> slots_;
  std::map<std::string, std::size_t> index_;
  std::map<std::string, std::string> rejected_unknown_;
  struct PendingJoin {
    AgentSpec spec;
    eprosima::fastrtps::rtps::GuidPrefix_t owner;
  };
  std::map<std::string, PendingJoin> pending_joins_;  ///< announced, no state yet
  struct Rejection {
    msg::AgentStatus status;
    bool unregistered = false;
  };
  std::deque<Rejection> rejections_;  ///< status instances of ids without a slot, oldest first
  std::uint64_t rejections_unpublished_ = 0;
  TickSchedule schedule_;
  // Totals over the run, for the log and the diagnostics.
  std::uint64_t qp_components_ = 0, qp_fast_ = 0, qp_ipopt_ = 0, ipopt_calls_ = 0, fallbacks_ = 0;
  std::uint64_t latest_tick_ = 0;   ///< the last tick computed
  std::uint64_t behind_ticks_ = 0;  ///< late or overran since the last warning
  double last_behind_log_ = -1e9, worst_late_ = 0.0, worst_compute_ = 0.0;
};

}  // namespace fleet
