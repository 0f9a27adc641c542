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

#include "fleet/coordination/coordinator.hpp"
#include "fleet/coordination/failover_role.hpp"
#include "fleet/dds/fleet_participant.hpp"
#include "fleet/dds/ros2_mirror.hpp"
#include "fleet/journal/sqlite_goal_journal.hpp"
#include "fleet/realtime/participant_lease.hpp"
#include "fleet/scenario/scenario.hpp"
#include "task_desk.hpp"
#include "web_view.hpp"

namespace fleet {

struct DaemonOptions {
  std::string name = "fleet_daemon";  ///< which daemon this is: on the diagnostics topic, in
                                      ///< fleet_ctl agents, the web view and /metrics
  int domain = 0;
  int capacity = dds::kDefaultCapacity;  ///< agents served at most (scenario agents plus joiners);
                                         ///< every DDS resource limit is sized from it
  CoordinatorOptions coordinator;  ///< the decisions (timing mode, staleness, validity, controller)
  double behind_log_period = 5.0;  ///< s between warnings while the daemon is behind its period
  dds::Security security;          ///< DDS Security credentials (off unless security.dir is set)
  bool ros2_names = false;         ///< also write states, commands, statuses, diagnostics and the
                                   ///< map on ROS 2 named topics (dds/ros2_mirror.hpp)
  WebViewOptions web;              ///< the live web view (--http); off unless web.listen is set
  /// Failover (--role): a primary and standbys, one commanding at a time (failover_role.hpp;
  /// docs/operations.md, "A standby daemon"). Off: this daemon commands alone.
  struct Failover {
    bool enabled = false;
    bool primary = true;
    FailoverParams params;
  } failover;
};

class CoordinatorNode {
 public:
  /// `scenario` gives the world; its agents (may be none) are expected and keep
  /// their goals, in order, so a lockstep run equals the in-process simulator.
  /// `journal` (may be null; it must outlive the node): where accepted goals are
  /// recorded, and those of a previous daemon restored from.
  CoordinatorNode(const Scenario& scenario, DaemonOptions options, SqliteGoalJournal* journal = nullptr);
  ~CoordinatorNode();

  /// Runs until `stop` is set (or max_time); returns the process exit code.
  int run(const std::atomic<bool>& stop);

 private:
  void drain_inputs(double wall_now);
  void handle_info(const msg::AgentInfo& m, const eprosima::fastdds::dds::SampleInfo& info);
  void handle_state(const msg::AgentState& m, const eprosima::fastdds::dds::SampleInfo& info, double wall_now);
  void handle_goal(const msg::GoalRequest& m);
  /// A goal for agent `id` from DDS or the web view, decided alike; `request` names it
  /// in the status reason ("goal request 7", "web goal 3").
  http::GoalOutcome decide_goal(const std::string& id, const std::string& request, const Vec2& goal);
  /// A snapshot for the web view, a few times a second.
  void update_view(const msg::TickDiagnostics& d);
  void reject_unknown(const std::string& id, const std::string& reason);
  /// Secured: a sample for agent `id` from a writer not granted its partition.
  void refuse_impostor(const std::string& id, const char* what);
  /// Secured: creates agent `id`'s own state reader (in its partition).
  void listen_to_states_of(const std::string& id);
  /// A command writer for every agent the coordinator serves (its own when secured).
  void add_command_writers();
  /// Makes the participant and every reader and writer on it, and publishes the world.
  void connect();
  /// Leaves the domain and joins it again as a new participant, keeping every decision
  /// (fleet/realtime/participant_lease.hpp: after a stop the peers may have dropped us
  /// at, Fast DDS would never match them again). `why` is logged.
  void rejoin(const std::string& why);
  /// Blocks until a state may have arrived, or the timeout passes.
  bool wait_for_states(double timeout_s);
  void report_refused();
  bool rejection_slot_free();
  /// Runs one tick: the core decides, this sends its commands, statuses and diagnostics.
  void run_tick();
  void account(const TickTiming& timing, msg::TickDiagnostics& d);
  /// The figures /metrics serves, once a tick (with --http).
  void update_metrics(const TickTiming& timing, const msg::TickDiagnostics& d);
  /// Failover: what the other daemons' diagnostics and commands say (a standby certifies
  /// against the commander's plans, which the robots may take).
  void hear_peers(double wall_now);
  /// Failover, standing by: the commander's statuses name each agent's goal; one that is
  /// not ours (a goal request this daemon missed, a goal from the commander's web view)
  /// is decided here as if requested, and journaled. Real time, they also carry its SPGP
  /// state, which our controller follows (Coordinator::follow_perturbation).
  void follow_status(const msg::AgentStatus& st);
  /// Failover: decides who commands this tick; a change moves the writers' strength.
  void decide_role(double wall_now);
  bool lockstep_failover() const { return options_.failover.enabled && options_.coordinator.lockstep; }
  /// Lockstep, commanding: waits (up to the lockstep timeout) until every live standby has
  /// run tick `tick` (FailoverRole::standbys_reached).
  void wait_for_standby(std::uint64_t tick);
  /// Lockstep, while the robots' next states are awaited: a standby that hears nobody
  /// command takes over and sends the commands of the tick it ran last, the one the
  /// robots wait at (again every 50 ms until the next tick).
  void watch_lockstep(double now);
  /// Every loop: a stop of the process long enough to have been dropped at is rejoined
  /// after (StopWatcher); time the loop did not run goes to FailoverRole::deaf_for.
  /// `waited`: s the previous iteration asked to wait.
  void notice_deafness(double now, double waited);
  static constexpr double kDeafAfter = 0.02;  ///< s unaccounted for before it counts
  /// Writes a tick's commands, stamped with `term`.
  void send_commands(const std::vector<AgentCommandOut>& commands, std::uint32_t term);
  /// Statuses are the commander's to publish: a standby's would contradict them.
  bool publishes_statuses() const { return !options_.failover.enabled || role_.commanding(); }
  /// The same sample on its ROS 2 named topic, with --ros2-names.
  template <typename Msg>
  void mirror(const Msg& m) {
    if (ros2_) ros2_->publish(m);
  }

  Scenario scenario_;
  DaemonOptions options_;
  Coordinator core_;
  dds::IdGate gate_;  ///< the ids served; declared before the participant, whose filters use it
  dds::Arrivals arrivals_;  ///< secured: which agents' state readers have data (before the participant too)
  std::unique_ptr<dds::FleetParticipant> participant_;  ///< made again by rejoin()
  dds::Writer<msg::World> world_writer_;
  dds::Writer<msg::AgentCommand> command_writer_;
  dds::Writer<msg::AgentStatus> status_writer_;
  dds::Writer<msg::TickDiagnostics> diagnostics_writer_;
  std::vector<dds::Writer<msg::AgentCommand>> commands_;  ///< by the core's agent index
  std::unique_ptr<dds::Ros2Mirror> ros2_;  ///< with --ros2-names
  std::unique_ptr<DaemonWebView> web_;     ///< with --http
  std::unique_ptr<TaskDesk> task_desk_;    ///< the task topics
  SqliteGoalJournal* journal_ = nullptr;   ///< with --journal
  std::uint64_t web_goals_ = 0;            ///< goals from the web view so far
  std::uint64_t web_tasks_ = 0;            ///< task requests from the web view so far
  dds::Reader<msg::AgentInfo> info_reader_;
  dds::Reader<msg::AgentState> state_reader_;  ///< every agent's states (not secured)
  dds::Reader<msg::AgentState> state_watch_;   ///< secured: every state, for impostors only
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
  FailoverRole role_;
  dds::Reader<msg::TickDiagnostics> peers_;     ///< failover: every daemon's diagnostics
  dds::Reader<msg::AgentCommand> commanded_;   ///< failover: the strongest daemon's commands
  dds::Reader<msg::AgentStatus> commander_statuses_;  ///< failover: the goals the commander drives to
  double impostor_logged_ = -1e9;              ///< s of the last "another daemon calls itself" line
  double fence_logged_ = -1e9;                 ///< s of the last "commands ... not sent" line
  double started_at_;                          ///< s this node was made
  double last_tick_end_ = -1e18;               ///< s the last tick ended
  bool resend_after_takeover_ = false;         ///< lockstep: took over since the last tick ran
  double last_resend_ = -1e18;                 ///< s the last tick's commands were last resent
  double standby_wait_logged_ = -1e18;         ///< s of the last "waited for the standby" line
  bool standby_wait_logged_start_ = false;
  UnrunTime unrun_{0.0, 0.0};  ///< the loop's time not run (reset when run() starts)
  StopWatcher stop_watcher_;   ///< the process's stops (a rejoin after one past the lease)
  double deaf_logged_ = -1e18;
  std::uint64_t rejoins_ = 0;               ///< new participants after stops
  std::uint64_t authentication_failures_ = 0;  ///< of the participants rejoin() left
  bool awaiting_matches_ = false;           ///< lockstep, rejoined: no tick until the agents' readers match
  double rejoined_at_ = -1e18;              ///< s of the last rejoin
  double waited_for_standby_ = 0.0;         ///< s the last iteration waited for a lockstep standby
  std::map<std::string, std::string> rejected_unknown_;
  struct Rejection {
    msg::AgentStatus status;
    bool unregistered = false;
  };
  std::deque<Rejection> rejections_;  ///< status instances of ids without a slot, oldest first
  std::uint64_t rejections_unpublished_ = 0;
  std::uint64_t refused_impostors_ = 0;  ///< samples from writers outside the agent's partition
  std::uint64_t behind_ticks_ = 0;  ///< late or overran since the last warning
  double last_behind_log_ = -1e9, worst_late_ = 0.0, worst_compute_ = 0.0;
};

}  // namespace fleet
