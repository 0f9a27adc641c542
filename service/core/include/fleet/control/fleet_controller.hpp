#pragma once
// The per-tick fleet logic shared by the in-process simulator and the DDS daemon:
// for a dynamic set of agents it keeps each one's nominal path, computes nominal
// controls, runs the collision-avoidance method (SBC filter, ORCA, NH-TTC) and,
// for SPGP, detects deadlocks and sends agents to pseudo-goals. It does not
// integrate dynamics: callers pass the agents' measured states every tick.
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "fleet/control/collision_avoidance.hpp"
#include "fleet/control/nominal_controller.hpp"
#include "fleet/planning/nominal_planner.hpp"
#include "fleet/qp/qp_solver_kind.hpp"
#include "fleet/qp/solve_deadline.hpp"
#include "fleet/scenario/scenario.hpp"
#include "fleet/spgp/deadlock_detector.hpp"
#include "fleet/spgp/pseudo_goal.hpp"

namespace fleet {

/// SpgpYield: SPGP in which only one agent of a deadlocked group gives way, to the
/// smallest detour clear of the other's path, and returns once that path is clear
/// (fleet_controller.cpp, docs/math.md "SPGP that gives way"); the paper's is Spgp.
enum class ControllerKind { Sbc, Spgp, Orca, NhTtc, SpgpYield };

const char* to_string(ControllerKind k);
/// "sbc", "spgp", "orca", "nhttc" or "spgp_yield"; throws std::invalid_argument naming the bad value otherwise.
ControllerKind parse_controller(const std::string& name);

struct FleetControllerOptions {
  ControllerKind controller = ControllerKind::Spgp;
  QpSolverKind qp_solver = QpSolverKind::Auto;  ///< SBC and SPGP: how the filter's QP is solved
  std::uint64_t seed = 1;
  NominalControllerParams nominal;
  int pseudo_goal_candidates = 64;
  double arrival_speed = 0.05;  ///< m/s: "at the goal" also needs this little speed
  /// Barrier radii grow by this many control periods of travel at v_max (0 in
  /// lockstep and in-process; the real-time daemon covers its latency with it).
  double barrier_margin_ticks = 0.0;
  /// SBC and SPGP: wall-clock s the safety filter's solves may take per tick (0: no
  /// budget; the real-time daemon sets one, SafetyFilterParams::time_budget_s).
  double filter_budget_s = 0.0;
  SolveClock filter_clock = nullptr;  ///< the budget's clock (steady clock when null)
  /// RRT-Connect runs per sampled path, the shortest kept (PlannerOptions::tries; 1 in
  /// the paper's games; lifelong warehouses ask for more).
  std::uint32_t planner_tries = 1;
};

/// What the controller decided for one agent this tick.
struct AgentDecision {
  Vec2 u{0.0, 0.0};       ///< acceleration, m/s^2
  Vec2 u_hat{0.0, 0.0};   ///< nominal acceleration, m/s^2
  AgentMode mode = AgentMode::Idle;
  bool fallback = false;  ///< braking fallback after a failed solve
  /// Its component was not solved within the filter's time budget: no decision this
  /// tick (u is the braking fallback; the real-time coordinator sends nothing).
  bool deferred = false;
};

struct FleetTick {
  std::vector<AgentDecision> agents;  ///< index-aligned with the controller's agents
  TickStats stats;
  std::vector<std::pair<std::size_t, PseudoGoalEvent>> new_pseudo_goals;
  int deadlocks = 0;  ///< deadlocks declared this tick
};

/// A goal's path planned a few tries at a time (FleetController::begin_goal_plan): the
/// tries of one path spread over ticks in real time. Finished, its result goes to
/// take_goal as plan_goal's would.
struct GoalPlan {
  PlanSteps steps;
  std::shared_ptr<const void> own;          ///< a plan round discs: its planner and walls
  const NominalPlanner* planner = nullptr;  ///< that planner (nullptr: the controller's)
};

class FleetController {
 public:
  FleetController(const WorldSpec& world, const ControllerParams& params,
                  FleetControllerOptions options);
  ~FleetController();

  /// Adds an agent at `spec.start`, heading for `spec.goal` (or idle when
  /// `has_goal` is false). Returns its index. Planning failures leave the agent
  /// idle and are reported through `error`.
  std::size_t add_agent(const AgentSpec& spec, bool has_goal, std::string* error);
  /// Plans from `position` to `goal`; on failure the agent keeps its old goal.
  bool set_goal(std::size_t i, const Vec2& position, const Vec2& goal, std::string* error);
  /// set_goal in two steps, for a caller that must do something between the decision
  /// and the change (journal an accepted goal): the path agent i would take from
  /// `position` to `goal`, changing nothing, then that goal and path given to it (the
  /// same as set_goal when nothing else was planned for it in between).
  PlanResult plan_goal(std::size_t i, const Vec2& position, const Vec2& goal) const;
  void take_goal(std::size_t i, const Vec2& goal, const PlanResult& plan);
  /// plan_goal around these discs (centre, radius; m) as well as the walls, for this one
  /// query: a way past robots parked in it (a tenth of the planner's iterations).
  PlanResult plan_goal_around(std::size_t i, const Vec2& position, const Vec2& goal,
                              const std::vector<std::pair<Vec2, double>>& discs) const;
  /// plan_goal and plan_goal_around in steps: the same path once every try has run
  /// (step_goal_plan until steps.done()), if nothing else was planned for agent i
  /// meanwhile (its seed counts its plans).
  GoalPlan begin_goal_plan(std::size_t i, const Vec2& position, const Vec2& goal) const;
  GoalPlan begin_goal_plan_around(std::size_t i, const Vec2& position, const Vec2& goal,
                                  const std::vector<std::pair<Vec2, double>>& discs) const;
  void step_goal_plan(GoalPlan& p, std::uint32_t tries) const;
  /// A dead agent stays in the world as a static obstacle: no share of braking in
  /// the barrier rows, and, with `plan_around`, the others' nominal paths are
  /// replanned around it. An agent that has not shown up yet is an obstacle for the
  /// barrier only: it appears within moments, and planning around every absent
  /// agent of a crowded start could take the planner's whole time limit per agent.
  void set_obstacle(std::size_t i, bool obstacle, bool plan_around = true);
  /// An obstacle whose position is uncertain (an agent not heard from for a while)
  /// is a disc this much wider than its body, m (>= 0; possible_travel): where it can
  /// be, not where it was seen. Reset to 0 when it stops being an obstacle.
  void set_obstacle_reach(std::size_t i, double metres);
  /// How much later than its measured state agent i may still act on a command, s
  /// (>= 0; BarrierAgent::delay): the real-time daemon sets it from the lags the agent
  /// reports, and the agent's barrier radius grows with it (delay_margin).
  void set_command_delay(std::size_t i, double seconds);

  /// A standby daemon's controller (real time): SPGP starts no perturbation of its own;
  /// it takes the commander's (follow_perturbation), so that after a takeover the robots
  /// go on to the pseudo-goals they were sent to, on the same timers.
  void set_follower(bool follower) { follower_ = follower; }
  /// Agent i perturbs towards `pseudo_goal` (world frame, m) since `since` (s, the
  /// commander's clock), or (perturbing false) no longer perturbs and drives to its goal
  /// from `from`. Nothing changes when it already does so. A followed perturbation ends
  /// by the paper's rule (the pseudo-goal reached, or its timeout).
  void follow_perturbation(std::size_t i, bool perturbing, const Vec2& pseudo_goal, double since, const Vec2& from);

  std::size_t size() const;
  const AgentSpec& spec(std::size_t i) const;
  AgentMode mode(std::size_t i) const;
  bool has_goal(std::size_t i) const;
  bool perturbing(std::size_t i) const;
  Vec2 pseudo_goal(std::size_t i) const;
  const std::vector<Vec2>& path(std::size_t i) const;
  bool arrived(std::size_t i, const AgentState& s) const;

  /// One control tick at time `now` (s); states[i] is agent i's measured state.
  /// An agent whose state is not finite gets u = 0 in braking mode (a fallback) and is
  /// left out of the avoidance and planning: where it is, is unknown.
  /// The result lives in the controller until the next tick (its storage is reused).
  const FleetTick& tick(double now, const std::vector<AgentState>& states);

  /// The safety filter's inputs at the last tick (benchmarks, diagnostics).
  const std::vector<BarrierAgent>& last_barrier_agents() const { return last_barrier_; }
  const std::vector<Vec2>& last_nominal() const { return last_u_hat_; }

 private:
  struct Agent;
  void plan_to_goal(Agent& a, const Vec2& from);
  void replan_around_obstacles(const std::vector<AgentState>& states);
  /// SpgpYield, agent i's deadlock fired: it gives way to the group's first, or waits.
  void give_way_or_wait(std::size_t i, const std::vector<AgentState>& states, double now, FleetTick& out);
  bool goes_first(std::size_t i, std::size_t j, const std::vector<AgentState>& states) const;
  /// SpgpYield: the path agent a gave way to no longer comes near the one it left.
  bool way_clear(const Agent& a, const std::vector<AgentState>& states) const;
  /// The agents around agent i a pseudo-goal must not overlap (within 3 delta + 1 m).
  std::vector<Neighbour> neighbours_of(std::size_t i, const std::vector<AgentState>& states) const;
  PseudoGoalParams pseudo_goal_params() const;
  /// Agent i drives from `from` to `pseudo_goal` (mode perturbing), giving way to
  /// `yield_to` (SpgpYield) or to nobody (the paper's SPGP).
  void perturb(std::size_t i, const Vec2& from, const Vec2& pseudo_goal, std::size_t yield_to, double now,
               FleetTick& out);
  void start_perturbation(std::size_t i, const std::vector<AgentState>& states, double now,
                          FleetTick& out);

  bool follower_ = false;
  WorldSpec world_;
  ControllerParams params_;
  FleetControllerOptions options_;
  WallMap walls_;                          ///< static walls (pseudo-goals, which check the bounds themselves)
  WallMap enclosure_;                      ///< static walls and the world's bounds (avoidance methods)
  std::unique_ptr<WallMap> planning_walls_;  ///< static walls plus static obstacles
  std::unique_ptr<NominalPlanner> planner_;
  std::vector<std::pair<std::size_t, Vec2>> planned_obstacles_;  ///< what planner_ knows
  std::unique_ptr<CollisionAvoidance> avoidance_;
  std::vector<Agent> agents_;
  // Per-tick buffers, reused: the filter's inputs of the last tick and its output.
  std::vector<BarrierAgent> last_barrier_;
  std::vector<char> stuck_;        ///< this tick: the deadlock condition, per agent
  std::vector<std::size_t> fired_; ///< this tick: agents whose deadlock detector fired
  std::vector<Vec2> last_u_hat_, v_pref_;
  AvoidanceOutput avoidance_out_;
  FleetTick tick_;
  // A tick with unusable (non-finite) states runs the avoidance on the others only.
  std::vector<std::size_t> known_;
  std::vector<BarrierAgent> known_barrier_;
  std::vector<Vec2> known_u_hat_, known_v_pref_;
  AvoidanceOutput known_out_;
};

}  // namespace fleet
