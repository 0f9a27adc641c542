#pragma once
// The fleet manager's decisions, without DDS: which agents are in the fleet, which
// of their states are believed, when a tick runs, what each agent is commanded and
// what its status says. It takes timestamped inputs (announcements, states, goals)
// and a clock reading with each call, and returns commands and statuses; the daemon
// (service/daemon) moves them over DDS, and fleet_chaos runs the same decisions in
// virtual time. Lockstep runs are bit-identical to the in-process Simulator.
// Times are seconds of one monotonic clock (the caller's: steady clock or virtual);
// positions in the world frame, m; velocities m/s; accelerations m/s^2.
#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "fleet/control/fleet_controller.hpp"
#include "fleet/coordination/goal_journal.hpp"
#include "fleet/coordination/safety_watch.hpp"
#include "fleet/lifelong/task_journal.hpp"
#include "fleet/lifelong/task_runner.hpp"
#include "fleet/realtime/command_validity.hpp"
#include "fleet/realtime/committed_future.hpp"
#include "fleet/realtime/plan_verifier.hpp"
#include "fleet/realtime/tick_schedule.hpp"
#include "fleet/scenario/scenario.hpp"

namespace fleet {

/// Opaque identity of the process that sends an agent's samples (a DDS participant's
/// GUID prefix): a second process with the same id is ignored while the first lives.
using SenderId = std::array<std::uint8_t, 12>;

enum class LogLevel { Debug, Info, Warn, Error };
using LogSink = std::function<void(LogLevel, const std::string&)>;

struct CoordinatorOptions {
  bool lockstep = false;          ///< tick k waits for every agent's state of tick k
  double stale_after = 1.0;       ///< s without a state: the agent is stale (an obstacle)
  double lockstep_timeout = 0.3;  ///< s a lockstep tick waits before marking agents stale
  double lockstep_pace = 0.0;     ///< lockstep: ticks per s at most (0: as fast as the agents answer)
  double state_grace = 0.003;     ///< real time: s past T_k a tick waits for a state of its period
  double early_window = 0.0125;   ///< real time: s before T_k a tick may start once every state is in
  double startup_timeout = 30.0;  ///< s lockstep waits for the scenario's agents at start
  double jump_margin = 0.5;       ///< m tolerated beyond what the dynamics allow
  double max_time = 0.0;          ///< simulated s after which the run ends (0: never)
  /// Real time: how many steps a plan's acceleration may drive before its braking
  /// (the longest the certificate admits, at most what the robot's recent runs without
  /// a new plan call for).
  CommandValidityParams validity{2, 8, 1, 40};
  int max_lead = 6;  ///< real time: steps a plan may be anchored ahead of the tick, at most
  /// Real time: the share of the control period the safety filter's solves may take
  /// per tick; the robots of a component it leaves unsolved get no plan that tick and
  /// keep theirs (docs/math.md, "Time budget"). 0: none (lockstep never has one).
  double filter_budget = 0.0;
  FleetControllerOptions controller;
};

/// The status the coordinator publishes for one agent.
enum class StatusMode { Idle, Navigating, Perturbing, Arrived, Braking, Stale, Rejected };
const char* to_string(StatusMode m);

struct AgentStatusReport {
  std::string agent_id;
  StatusMode mode = StatusMode::Idle;
  std::uint64_t tick = 0;
  Vec2 goal{0.0, 0.0};
  bool has_pseudo_goal = false;
  Vec2 pseudo_goal{0.0, 0.0};
  std::string reason;
};

/// An agent's announcement (AgentInfo).
struct Announcement {
  std::string agent_id;
  double radius = 0.0, max_accel = 0.0, max_speed = 0.0;  ///< m, m/s^2, m/s
  SenderId sender{};
};

/// A state as an agent published it (AgentState).
struct StateReport {
  std::string agent_id;
  Vec2 position{0.0, 0.0}, velocity{0.0, 0.0};
  std::uint64_t tick = 0;
  std::uint32_t command_lag = kNoCommandLag;
  SenderId sender{};
  Plan plan = Plan::none();     ///< real time: the plan that drove the step that ended here
  std::uint64_t heard_tick = 0;  ///< the newest plan it had received (its id), and
  std::uint64_t heard_at = 0;    ///< its tick when that plan arrived
  std::uint32_t numbering = 0;   ///< which numbering its ticks are in: an older one is old news
  std::uint32_t term = 0;        ///< the highest daemon term whose commands it has received
};

/// A command for one agent (AgentCommand).
struct AgentCommandOut {
  std::size_t agent = 0;     ///< the coordinator's index
  std::string agent_id;
  Vec2 acceleration{0.0, 0.0};
  std::uint64_t tick = 0;           ///< the coordinator's tick
  AgentMode mode = AgentMode::Idle;
  std::uint64_t state_tick = 0;     ///< the state it answers
  std::uint64_t valid_through = 0;  ///< the last agent step it may drive
  double state_wait = 0.0;          ///< s from the state's arrival to T_k
  /// Real time: the step it is taken at, and the state it was computed for there.
  std::uint64_t anchor = 0;
  AgentState expected;
  std::uint32_t numbering = 0;  ///< of the robot's ticks it was computed in
  std::uint32_t term = 0;       ///< this coordinator's term when it was computed (set_term)
};

/// What one tick decided; its storage is reused by the next tick.
struct CoordinatorTick {
  std::uint64_t tick = 0;
  std::vector<AgentCommandOut> commands;
  std::vector<std::pair<std::size_t, PseudoGoalEvent>> new_pseudo_goals;
  // Diagnostics of this tick (TickDiagnostics without its timing).
  std::uint32_t served = 0, stale = 0;
  /// Real time: robots held (no plan can reach them in time, or they are stale), and
  /// robots whose new plan the certificate refused (they keep the plan they follow).
  std::uint32_t held = 0, refused = 0;
  /// Real time: robots of components the filter's time budget left unsolved (no plan
  /// this tick; they keep the plan they follow).
  std::uint32_t deferred = 0;
  TickStats stats;
  double oldest_state_s = 0.0, max_margin_m = 0.0;
  /// Overlaps seen in the states received, so far, and of them going on now (SafetyWatch).
  std::uint64_t violations = 0;
  std::uint32_t violations_active = 0;
};

/// Why an announcement or a goal was refused for an id the coordinator cannot serve.
struct Refusal {
  bool refused = false;
  std::string reason;
};

/// The outcome of a goal request.
struct GoalDecision {
  enum class Kind { Accepted, Rejected, UnknownAgent };
  Kind kind = Kind::Rejected;
  std::string reason;
};

/// The outcome of a task request (add or cancel).
struct TaskDecision {
  bool accepted = false;
  std::string reason;  ///< "<request> accepted: ..." or "<request> rejected: why"
};

/// What the caller's loop does next.
struct LoopStep {
  bool run_tick = false;  ///< run a tick now (begin_tick ... end_tick)
  double wait_s = 0.0;    ///< otherwise: wait this long, or until a state arrives
  bool finished = false;  ///< max_time reached
};

class Coordinator {
 public:
  /// `scenario` gives the world; its agents (may be none) are expected and keep their
  /// goals, in order, so a lockstep run equals the in-process simulator. `log` receives
  /// the coordinator's log lines (may be empty).
  Coordinator(const Scenario& scenario, CoordinatorOptions options, LogSink log = {});
  ~Coordinator();

  const Scenario& scenario() const { return scenario_; }
  const CoordinatorOptions& options() const { return options_; }

  // ---- Inputs.
  /// An announcement of an id the caller's gate admitted. Refused (the caller publishes
  /// the refusal as a rejection status) when its limits are not finite and > 0; a second
  /// process announcing a served id is ignored (its reason says so). Returns in
  /// `announced` whether this was a new joiner's first announcement (the caller then
  /// publishes `status` for it and listens to its states).
  Refusal announce(const Announcement& a, double now, bool* announced = nullptr,
                   AgentStatusReport* status = nullptr);
  /// What became of a state sample.
  enum class Intake {
    Accepted,
    Refused,  ///< implausible or not finite: the reason is the agent's status reason
    Ignored,  ///< from a second process carrying a live agent's id (or a joiner's
              ///< id, from another process than the one that announced it)
    Unknown,  ///< an id never announced, or a joiner's first state that fails a check
              ///< (it stays waiting for a good one): `reason` is for the caller's
              ///< rejection status
  };
  /// A state sample received at `now`.
  Intake receive_state(const StateReport& s, double now, std::string* reason = nullptr);
  /// A goal for agent `id`, from DDS or the web view; `request` names it in the reason.
  /// With a journal, an accepted goal is recorded before it is taken (and refused when
  /// it cannot be).
  GoalDecision decide_goal(const std::string& id, const std::string& request, const Vec2& goal);
  /// Goals accepted from now on are recorded in `journal` (null: none); it must outlive
  /// the coordinator.
  void set_goal_journal(GoalJournal* journal) { journal_ = journal; }
  /// Goals a previous coordinator accepted (its journal): each agent takes its own with
  /// its first state, planned from where that state puts it, instead of the scenario's;
  /// one that cannot be planned any more is dropped with a warning (the agent keeps the
  /// scenario's goal). A goal decided here before then supersedes it.
  void restore_goals(const std::vector<JournaledGoal>& goals);
  /// A task (docs/operations.md, "Tasks"), from DDS or the web view; `request` names
  /// it in the reason. Refused, changing nothing, when a stop is not finite, outside
  /// the world, in or against a wall, or unreachable (the planner, from the previous
  /// stop, for the named agent or the first served one), the agent it names is not
  /// served, its id is taken, or the journal cannot record it. Accepted tasks go to
  /// free agents by the Dispatcher's rule as the ticks run.
  TaskDecision add_task(Task task, const std::string& request);
  /// Cancels a queued or active task; an active one's agent drives home.
  TaskDecision cancel_task(const std::string& id, const std::string& request);
  /// Tasks accepted or moving on from now on are recorded in `journal` (null: none).
  void set_task_journal(TaskJournal* journal) { task_journal_ = journal; }
  /// Tasks a previous coordinator accepted (its journal): those that had not ended are
  /// queued again, each resuming at the stop it was at; an active one with the robot
  /// that had it, whatever goal that robot has now. Returns how many; a task whose
  /// stops no longer pass add_task's checks is left out with a warning.
  std::size_t restore_tasks(const std::vector<JournaledTask>& tasks);
  const TaskRunner& tasks() const { return tasks_; }
  /// Ids of the tasks whose status changed since the last call (each also journaled).
  std::vector<std::string> take_task_changes();
  /// Ended tasks forgotten since the last call: beyond kTasksKeptEnded of them, the
  /// oldest leave memory (the journal keeps them).
  std::vector<std::string> take_forgotten_tasks();
  static constexpr std::size_t kTasksKeptEnded = 1000;
  /// Real time: RRT-Connect tries per tick for the tasks' legs and replans (about 1.2 ms
  /// each in a 200-robot warehouse here; lockstep plans each path whole).
  static constexpr std::uint32_t kTaskPlanTriesPerTick = 6;
  /// Why task `id` ended, or its refusal-free note ("" when nothing to say).
  std::string task_reason(const std::string& id) const;
  /// The agent of an active task has gone `stall_report_s` without progress.
  bool task_stalled(const std::string& id) const;
  /// Tasks now: queued, active, of them stalled; and done so far (the diagnostics).
  struct TaskCounts {
    std::uint32_t queued = 0, active = 0, stalled = 0;
    std::uint64_t done = 0;
  };
  TaskCounts task_counts() const;

  /// Real time: a plan another daemon sent agent `id` (a standby watches the commanding
  /// daemon's commands): the robot may take it, so it joins the robot's futures, and this
  /// coordinator's plans are certified against it too (docs/math.md, "Standby"). False
  /// when `id` is not served, in lockstep, or the plan is not one a robot could take.
  bool observe_plan(const std::string& id, const Plan& plan, const AgentState& expected, std::uint32_t numbering);
  /// Whether the caller sends this coordinator's commands (false: a standby, which
  /// computes every tick but sends nothing: real time, its plans are no robot's future;
  /// lockstep, it runs a tick without every state only once the commander has).
  void set_sending(bool sending) {
    sending_ = sending;
    controller_.set_follower(!sending && !options_.lockstep);  // lockstep: computed alike
  }
  /// Real time, a standby: the commander's status of agent `id` at its tick `tick` says it
  /// perturbs towards `pseudo_goal`, or not: this coordinator's controller follows
  /// (FleetController::follow_perturbation). False when `id` is not served.
  bool follow_perturbation(const std::string& id, bool perturbing, const Vec2& pseudo_goal, std::uint64_t tick);
  /// Lockstep, a standby: the commander has run tick `tick` (its diagnostics). A standby
  /// waits for every state of a tick, without the lockstep timeout, until the commander
  /// has run that tick: who is stale is the commander's call, and a standby that timed
  /// out on its own (before the commander's first tick, or while it waits for an agent)
  /// would run ticks the robots never reach.
  void follow_lockstep(std::uint64_t tick) { commander_tick_ = std::max(commander_tick_, tick + 1); }
  /// Real time, a standby: the commander ran tick `tick`, due at `due_at` on our clock
  /// (its diagnostics); our grid follows its numbering and phase (within 3 ms).
  void follow_grid(std::uint64_t tick, double due_at);
  /// The term stamped on this coordinator's commands from now on (FailoverRole).
  void set_term(std::uint32_t term) { term_ = term; }
  std::uint32_t term() const { return term_; }
  /// The highest term the robots' accepted states say they have received commands of.
  std::uint32_t robots_term() const { return robots_term_; }
  /// When (the clock of receive_state) an accepted state last said its robot received a
  /// command in the step before it: someone commanded the robots then.
  double robots_commanded_at() const { return robots_commanded_at_; }
  /// When (the clock of receive_state) this coordinator last accepted any robot's state.
  double robots_heard_at() const { return robots_heard_at_; }
  /// A sample for agent `id` refused by the caller (e.g. a writer outside its partition):
  /// kept as its status reason, logged at most once a second. False when `id` is not served.
  bool refuse(const std::string& id, const std::string& why, double now);
  /// Whether `id` holds a slot, and whether it announced itself but sent no state yet.
  bool serves(const std::string& id) const { return index_.count(id) > 0; }
  /// The index of served agent `id` (size() when it is not served).
  std::size_t index_of(const std::string& id) const {
    const auto it = index_.find(id);
    return it == index_.end() ? size() : it->second;
  }
  bool pending_join(const std::string& id) const { return pending_joins_.count(id) > 0; }

  // ---- The loop.
  /// What to do at `now`: run a tick, or wait (lockstep: for states; real time: for T_k).
  /// `ready_to_start` (lockstep only): the caller's command writers have matched every
  /// expected agent.
  LoopStep poll(double now, bool ready_to_start = true);
  /// Runs the tick `poll` asked for; `start` is the clock at its start. The caller sends
  /// its commands (reporting any it could not send), then takes the statuses and calls
  /// end_tick with the clock at the end.
  const CoordinatorTick& begin_tick(double start);
  /// The last tick begin_tick ran (its commands carry the term of then).
  const CoordinatorTick& last_tick() const { return out_; }
  /// The command of this tick for agent i could not be sent: its status says so.
  void command_not_sent(std::size_t i);
  /// This tick's statuses (changed ones, and each unchanged one once a second).
  const std::vector<AgentStatusReport>& statuses();
  /// Accounts the tick's timing (lateness, overruns) and returns it.
  TickTiming end_tick(double end);
  bool started() const { return started_; }
  /// max_time reached: the run is over.
  bool finished() const { return finished_; }
  /// The tick the loop runs next.
  std::uint64_t next_tick() const { return options_.lockstep ? k_ : schedule_.next_tick(); }

  // ---- What it knows.
  std::size_t size() const;
  const AgentSpec& spec(std::size_t i) const { return controller_.spec(i); }
  const std::string& id(std::size_t i) const { return controller_.spec(i).id; }
  bool has_state(std::size_t i) const;
  /// Stale, or (real time) not heard from recently enough to be commanded.
  bool stale(std::size_t i) const;
  /// The newest accepted state (the start before any).
  const AgentState& state(std::size_t i) const;
  const std::string& reason(std::size_t i) const;
  /// Real time: every way robot i may move, as this coordinator knows it.
  const PossibleFutures& futures(std::size_t i) const;
  std::uint64_t latest_tick() const { return latest_tick_; }
  const FleetController& controller() const { return controller_; }
  const TickSchedule& schedule() const { return schedule_; }

  // Totals over the run.
  struct Totals {
    std::uint64_t qp_components = 0, qp_fast = 0, qp_ipopt = 0, ipopt_calls = 0, fallbacks = 0;
    std::uint64_t plans_sent = 0, plans_refused = 0;  ///< real time
    std::uint64_t qp_deferred = 0, agents_deferred = 0;  ///< real time, the filter's budget
  };
  const Totals& totals() const { return totals_; }

 private:
  struct Slot;
  void log(LogLevel level, const std::string& line) const {
    if (log_) log_(level, line);
  }
  std::size_t join(const std::string& id, const Vec2& at, double now);
  /// Why a pending joiner's first state cannot fix its start (empty: it can).
  std::string implausible_join(const Announcement& a, const StateReport& m, double now) const;
  /// `renumbered`: the robot's ticks are in a newer numbering than its last state's.
  std::string implausible(const Slot& s, const AgentSpec& spec, const StateReport& m, double now,
                          bool renumbered = false) const;
  void refuse_state(Slot& s, const std::string& id, const std::string& why, double now);
  /// With agent i's first state at `p`: takes its restored goal, if it has one that can
  /// still be planned. Returns whether it took one.
  bool take_restored_goal(std::size_t i, const Vec2& p);
  bool tick_ready(std::uint64_t k) const;
  bool any_live() const;
  void update_staleness(double now);
  void mark_lockstep_stale(std::uint64_t k);
  void compute(std::uint64_t k, double tick_start, double due_at);
  /// Real time: which robots take part, where each will be at the step its plan is
  /// anchored at, and which are held (an obstacle where their futures can take them).
  void predict(std::uint64_t k, std::vector<AgentState>& states);
  /// Real time: the certified plans of tick k from the controller's accelerations.
  void certify(std::uint64_t k, double due_at, const FleetTick& t);
  /// Real time: a command to held robot i that it cannot drive, only realign its
  /// numbering by (Slot::answer_only).
  void answer_only(std::size_t i, std::uint64_t k, double due_at, AgentMode mode);
  /// Real time: when the first tick may run (every agent heard from, or all at rest),
  /// and its number (a restarted coordinator carries on the agents' numbering).
  bool fleet_ready(double now, std::uint64_t& first_tick, bool* restarted = nullptr) const;
  double waiting_logged_ = -1e9;  ///< s of the last "waits for every robot" line
  void status_of(std::size_t i, std::uint64_t k, AgentMode mode);
  /// At the start of tick k: the tasks move on with the newest states (TaskRunner).
  void run_tasks(std::uint64_t k);
  /// Why task stops cannot be driven (empty: they can): task_problem, then the planner.
  std::string task_route_problem(const Task& task) const;
  void journal_task(const std::string& id);
  void collect_task_changes();
  std::vector<std::string> task_changes_, tasks_forgotten_;
  std::string just_journaled_;  ///< the task add_task recorded itself
  std::set<std::string> resuming_;  ///< robots whose restored active task waits for them
  TaskRunner tasks_;  ///< real time: plans spread over ticks (kTaskPlanTriesPerTick)
  TaskJournal* task_journal_ = nullptr;
  bool tasks_used_ = false;
  std::size_t homes_set_ = 0;
  std::map<std::string, std::string> task_notes_;  ///< task id -> why it ended (abandoned, cancelled)
  /// Alarms: what the safety watch saw in a state, and runs of braking fallbacks.
  void raise(const std::vector<SafetyViolation>& seen);
  /// Logs, rate-limited, the components the filter's time budget left unsolved.
  void watch_deferrals(std::uint64_t k, const FleetTick& t);
  void watch_fallbacks(const FleetTick& t);
  std::vector<AgentStatusReport> statuses_;
  std::vector<AgentMode> modes_;  ///< this tick's decided mode per agent

  Scenario scenario_;
  CoordinatorOptions options_;
  LogSink log_;
  FleetController controller_;
  std::vector<Slot> slots_;
  std::map<std::string, std::size_t> index_;
  std::map<std::string, Announcement> pending_joins_;  ///< announced, no state yet
  GoalJournal* journal_ = nullptr;
  std::map<std::string, JournaledGoal> restored_;  ///< journaled goals of agents with no state yet
  TickSchedule schedule_;
  WallMap walls_;      ///< the scenario's walls (a task's stops are checked against them)
  WallMap enclosure_;  ///< the walls and the world's bounds: what plans and robots keep clear of
  PlanVerifier verifier_;
  SafetyWatch watch_{enclosure_};
  std::vector<SafetyViolation> seen_;
  std::vector<const PossibleFutures*> futures_view_;
  CoordinatorTick out_;
  Totals totals_;
  std::uint64_t latest_tick_ = 0;  ///< the last tick computed
  std::uint32_t term_ = 0, robots_term_ = 0;
  double robots_commanded_at_ = -1e18;
  double robots_heard_at_ = -1e18;
  bool sending_ = true, was_sending_ = true;
  std::uint64_t commander_tick_ = 0;  ///< lockstep: the ticks before this one the commander has run
  std::pair<std::uint64_t, std::uint64_t> deferral_since_log_{0, 0};  ///< components, robot-ticks
  std::uint64_t last_deferral_log_ = 0;
  bool deferral_logged_ = false;
  // The loop.
  bool started_ = false;
  std::uint64_t k_ = 0;            ///< lockstep: the next tick
  double t_start_ = -1.0, waiting_since_ = 0.0, paced_from_ = 0.0;
  std::uint64_t paced_tick_ = 0;
  double tick_start_ = 0.0;
  bool finished_ = false, idle_ = false;
};

}  // namespace fleet
