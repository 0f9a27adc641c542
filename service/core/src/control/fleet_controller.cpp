#include "fleet/control/fleet_controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "fleet/metrics/stopwatch.hpp"
#include "fleet/random/derive_seed.hpp"
#include "fleet/sim/avoidance_factory.hpp"

namespace fleet {

const char* to_string(ControllerKind k) {
  switch (k) {
    case ControllerKind::Sbc: return "sbc";
    case ControllerKind::Spgp: return "spgp";
    case ControllerKind::Orca: return "orca";
    case ControllerKind::NhTtc: return "nhttc";
    case ControllerKind::SpgpYield: return "spgp_yield";
  }
  return "unknown";
}

ControllerKind parse_controller(const std::string& name) {
  for (const auto k : {ControllerKind::Sbc, ControllerKind::Spgp, ControllerKind::Orca, ControllerKind::NhTtc,
                       ControllerKind::SpgpYield})
    if (name == to_string(k)) return k;
  throw std::invalid_argument("unknown controller '" + name + "' (expected sbc, spgp, orca, nhttc or spgp_yield)");
}

namespace {

/// An octagon circumscribing a disc of radius r at p (planning around an agent).
Polygon disc_octagon(const Vec2& p, double r) {
  const double R = r / std::cos(M_PI / 8.0);
  std::vector<Vec2> v;
  for (int k = 0; k < 8; ++k) v.push_back(p + R * Vec2(std::cos((k + 0.5) * M_PI / 4.0), std::sin((k + 0.5) * M_PI / 4.0)));
  return Polygon(std::move(v));
}

// Random streams per agent index: initial plan, perturbation draws, replans.
constexpr std::uint64_t kPlanStream = 0;
constexpr std::uint64_t kPerturbStream = 1ULL << 32;
constexpr std::uint64_t kReplanStream = 1ULL << 33;

/// A state that says where the agent is and how it moves. A NaN or infinite one says
/// nothing: the daemon refuses such states, but the controller must not turn one into
/// a NaN command, nor let it into the avoidance methods' arithmetic (found by
/// tests/fuzz/fuzz_controller.cpp; inputs in tests/fuzz/regressions/controller/).
bool usable(const AgentState& s) { return is_finite(s.position) && is_finite(s.velocity); }

constexpr std::size_t kNobody = static_cast<std::size_t>(-1);
/// SpgpYield: agents this near (gap between discs, m) deadlock together.
constexpr double kPartnerGap = 0.5;
/// SpgpYield: a yield goal clears the other's path by the two radii plus this, m.
constexpr double kYieldMargin = 0.1;
/// SpgpYield: an agent that waited out this many deadlocks in a row perturbs itself.
constexpr int kMaxWaits = 2;
}  // namespace

struct FleetController::Agent {
  AgentSpec spec;
  std::size_t index = 0;
  bool has_goal = false;
  bool obstacle = false;
  bool plan_around = true;  ///< an obstacle the others' paths avoid
  WaypointTracker tracker;
  AgentMode mode = AgentMode::Idle;
  DeadlockDetector detector;
  std::mt19937_64 rng;
  double perturb_started = 0.0;
  Vec2 pseudo_goal{0.0, 0.0};
  std::uint64_t replans = 0;
  double delay = 0.0;  ///< s, set_command_delay
  double reach = 0.0;  ///< m, set_obstacle_reach
  // SpgpYield: whom it gives way to (kNobody: a paper pseudo-goal), the path it left
  // (from where it gave way), and how many deadlocks in a row it waited out.
  std::size_t yield_to = kNobody;
  std::vector<Vec2> resume_path;
  int waited = 0;
};

FleetController::FleetController(const WorldSpec& world, const ControllerParams& params,
                                 FleetControllerOptions options)
    : world_(world), params_(params), options_(options), walls_(world.wall_map()),
      enclosure_(world.enclosed_wall_map()) {
  options_.nominal.control_period = params.dt;
  planning_walls_ = std::make_unique<WallMap>(world.wall_map());
  PlannerOptions planner{params.planner_margin, params.planner_time_limit};
  planner.tries = options_.planner_tries;
  planner_ = std::make_unique<NominalPlanner>(*planning_walls_, world_.bounds, planner);
  SafetyFilterParams fp;
  fp.barrier.gamma = params.barrier_gain;
  fp.barrier.dt = params.dt;
  fp.solver = options_.qp_solver;
  fp.time_budget_s = options_.filter_budget_s;
  fp.clock = options_.filter_clock;
  avoidance_ = make_avoidance(options_.controller, enclosure_, fp);
}

FleetController::~FleetController() = default;

std::size_t FleetController::size() const { return agents_.size(); }
const AgentSpec& FleetController::spec(std::size_t i) const { return agents_.at(i).spec; }
AgentMode FleetController::mode(std::size_t i) const { return agents_.at(i).mode; }
bool FleetController::has_goal(std::size_t i) const { return agents_.at(i).has_goal; }
bool FleetController::perturbing(std::size_t i) const { return agents_.at(i).mode == AgentMode::Perturbing; }
Vec2 FleetController::pseudo_goal(std::size_t i) const { return agents_.at(i).pseudo_goal; }
const std::vector<Vec2>& FleetController::path(std::size_t i) const { return agents_.at(i).tracker.path(); }

bool FleetController::arrived(std::size_t i, const AgentState& s) const {
  const Agent& a = agents_.at(i);
  return a.has_goal && (s.position - a.spec.goal).norm() <= params_.goal_tolerance &&
         s.velocity.norm() <= options_.arrival_speed;
}

std::size_t FleetController::add_agent(const AgentSpec& spec, bool has_goal, std::string* error) {
  Agent a;
  a.spec = spec;
  a.index = agents_.size();
  a.detector = DeadlockDetector(params_.deadlock);
  a.rng.seed(derive_seed(options_.seed, kPerturbStream + a.index));
  a.tracker.set_path({spec.start});
  if (has_goal) {
    const PlanResult plan = planner_->plan(spec.start, spec.goal, spec.radius,
                                           derive_seed(options_.seed, kPlanStream + a.index));
    if (plan.ok()) {
      a.tracker.set_path(plan.waypoints);
      a.has_goal = true;
      a.mode = AgentMode::Navigating;
    } else if (error) {
      *error = plan.message;
    }
  }
  agents_.push_back(std::move(a));
  return agents_.size() - 1;
}

bool FleetController::set_goal(std::size_t i, const Vec2& position, const Vec2& goal,
                               std::string* error) {
  const PlanResult plan = plan_goal(i, position, goal);
  if (!plan.ok()) {  // refused: no trace, not even a random draw (later replans keep their seeds)
    if (error) *error = plan.message;
    return false;
  }
  take_goal(i, goal, plan);
  return true;
}

PlanResult FleetController::plan_goal(std::size_t i, const Vec2& position, const Vec2& goal) const {
  const Agent& a = agents_.at(i);
  return planner_->plan(position, goal, a.spec.radius,
                        derive_seed(options_.seed, kReplanStream + 65536ULL * a.index + a.replans));
}

void FleetController::take_goal(std::size_t i, const Vec2& goal, const PlanResult& plan) {
  Agent& a = agents_.at(i);
  ++a.replans;
  a.spec.goal = goal;
  a.has_goal = true;
  a.tracker.set_path(plan.waypoints);
  a.mode = AgentMode::Navigating;
  a.detector.reset();
}

void FleetController::set_obstacle(std::size_t i, bool obstacle, bool plan_around) {
  Agent& a = agents_.at(i);
  a.obstacle = obstacle;
  a.plan_around = plan_around;
  if (!obstacle) a.reach = 0.0;
}

void FleetController::set_obstacle_reach(std::size_t i, double metres) {
  agents_.at(i).reach = std::isfinite(metres) ? std::max(0.0, metres) : 0.0;
}

void FleetController::set_command_delay(std::size_t i, double seconds) {
  agents_.at(i).delay = std::isfinite(seconds) ? std::max(0.0, seconds) : 0.0;
}


void FleetController::plan_to_goal(Agent& a, const Vec2& from) {
  const PlanResult plan = planner_->plan(from, a.spec.goal, a.spec.radius,
                                         derive_seed(options_.seed, kReplanStream + 65536ULL * a.index + a.replans++));
  // A replan can only fail where the barrier left the agent hugging a wall; the
  // straight line is then the best nominal, and the filter keeps it safe.
  a.tracker.set_path(plan.ok() ? plan.waypoints : std::vector<Vec2>{from, a.spec.goal});
  a.mode = AgentMode::Navigating;
}

namespace {
/// A planner round discs, with the walls it holds (NominalPlanner keeps a reference).
struct AroundPlanner {
  WallMap walls;
  NominalPlanner planner;
  AroundPlanner(std::vector<Polygon> shapes, const Aabb& bounds, const PlannerOptions& o)
      : walls(std::move(shapes)), planner(walls, bounds, o) {}
};
}  // namespace

GoalPlan FleetController::begin_goal_plan_around(std::size_t i, const Vec2& position, const Vec2& goal,
                                                 const std::vector<std::pair<Vec2, double>>& discs) const {
  std::vector<Polygon> shapes;
  for (const WallSpec& w : world_.walls) shapes.push_back(w.shape);
  for (const auto& [p, r] : discs)
    if (is_finite(p) && std::isfinite(r) && r > 0.0) shapes.push_back(disc_octagon(p, r));
  PlannerOptions o{params_.planner_margin, params_.planner_time_limit};
  o.tries = options_.planner_tries;
  o.max_iterations = PlannerOptions{}.max_iterations / 10;  // a way past them, or none: the agent keeps its path
  auto around = std::make_shared<AroundPlanner>(std::move(shapes), world_.bounds, o);
  const Agent& a = agents_.at(i);
  GoalPlan p;
  p.steps = around->planner.begin_plan(position, goal, a.spec.radius,
                                       derive_seed(options_.seed, kReplanStream + 65536ULL * a.index + a.replans));
  p.planner = &around->planner;
  p.own = std::move(around);
  return p;
}

PlanResult FleetController::plan_goal_around(std::size_t i, const Vec2& position, const Vec2& goal,
                                             const std::vector<std::pair<Vec2, double>>& discs) const {
  GoalPlan p = begin_goal_plan_around(i, position, goal, discs);
  step_goal_plan(p, p.steps.tries);
  return std::move(p.steps.result);
}

GoalPlan FleetController::begin_goal_plan(std::size_t i, const Vec2& position, const Vec2& goal) const {
  const Agent& a = agents_.at(i);
  GoalPlan p;
  p.steps = planner_->begin_plan(position, goal, a.spec.radius,
                                 derive_seed(options_.seed, kReplanStream + 65536ULL * a.index + a.replans));
  return p;
}

void FleetController::step_goal_plan(GoalPlan& p, std::uint32_t tries) const {
  (p.planner ? *p.planner : *planner_).step_plan(p.steps, tries);
}

void FleetController::replan_around_obstacles(const std::vector<AgentState>& states) {
  std::vector<std::pair<std::size_t, Vec2>> now;
  // An obstacle whose position is not finite cannot be planned around (its octagon
  // would poison the planner's wall index); the barrier rows cannot see it either.
  for (const Agent& a : agents_)
    if (a.obstacle && a.plan_around && is_finite(states[a.index].position))
      now.push_back({a.index, states[a.index].position});
  if (now == planned_obstacles_) return;
  planned_obstacles_ = now;
  std::vector<Polygon> shapes;
  for (const WallSpec& w : world_.walls) shapes.push_back(w.shape);
  for (const auto& [i, p] : now) shapes.push_back(disc_octagon(p, agents_[i].spec.radius));
  planning_walls_ = std::make_unique<WallMap>(std::move(shapes));
  // A tenth of the first plan's budget: a stale robot in a doorway blocks every path,
  // and each agent's search would run to the end of its budget at every change of the
  // obstacles (an agent whose detour is not found keeps its path; the robot that
  // blocked it is usually heard again soon).
  PlannerOptions around{params_.planner_margin, params_.planner_time_limit};
  around.tries = options_.planner_tries;
  if (!now.empty()) around.max_iterations = PlannerOptions{}.max_iterations / 10;
  planner_ = std::make_unique<NominalPlanner>(*planning_walls_, world_.bounds, around);
  for (Agent& a : agents_)
    if (!a.obstacle && a.mode == AgentMode::Navigating && usable(states[a.index]))
      plan_to_goal(a, states[a.index].position);
}

bool FleetController::goes_first(std::size_t i, std::size_t j, const std::vector<AgentState>& states) const {
  // Nearer its goal goes first (it clears the meeting sooner); a tie, the lower index.
  const double di = (states[i].position - agents_[i].spec.goal).norm();
  const double dj = (states[j].position - agents_[j].spec.goal).norm();
  if (std::abs(di - dj) > 1e-9) return di < dj;
  return i < j;
}

bool FleetController::way_clear(const Agent& a, const std::vector<AgentState>& states) const {
  const Agent& k = agents_[a.yield_to];
  if (k.mode == AgentMode::Arrived || k.obstacle) return true;
  const std::vector<Vec2> theirs = k.tracker.remaining(states[k.index].position);
  return polylines_distance(theirs, a.resume_path) >= a.spec.radius + k.spec.radius + kYieldMargin;
}

void FleetController::give_way_or_wait(std::size_t i, const std::vector<AgentState>& states, double now,
                                       FleetTick& out) {
  // The deadlocked group: stuck agents whose discs nearly touch agent i's. The one that
  // goes first waits (the others clear its way); it perturbs itself only when there is
  // nobody to give way to it, or it has waited kMaxWaits deadlocks in vain.
  Agent& a = agents_[i];
  const Vec2 p = states[i].position;
  std::size_t first = i;
  bool partners = false;
  for (std::size_t j = 0; j < agents_.size(); ++j) {
    if (j == i || !stuck_[j]) continue;
    if ((states[j].position - p).norm() > a.spec.radius + agents_[j].spec.radius + kPartnerGap) continue;
    partners = true;
    if (goes_first(j, first, states)) first = j;
  }
  if (partners && first == i && a.waited < kMaxWaits) {
    ++a.waited;
    return;
  }
  a.waited = 0;
  if (first == i) return start_perturbation(i, states, now, out);
  const Agent& k = agents_[first];
  YieldWay way;
  way.keep_clear = k.tracker.remaining(states[first].position);
  way.clearance = a.spec.radius + k.spec.radius + kYieldMargin;
  way.came_by = a.tracker.travelled(p);
  way.own_path = a.tracker.path();
  way.first = {states[first].position, k.spec.radius};
  const auto pg = choose_yield_goal(p, a.spec.radius, neighbours_of(i, states), walls_, world_.bounds,
                                    pseudo_goal_params(), way, a.rng);
  if (!pg) return start_perturbation(i, states, now, out);  // no way clear of theirs: the paper's
  a.resume_path = a.tracker.remaining(p);
  perturb(i, p, *pg, first, now, out);
}

void FleetController::start_perturbation(std::size_t i, const std::vector<AgentState>& states,
                                         double now, FleetTick& out) {
  Agent& a = agents_[i];
  const Vec2 p = states[i].position;
  const auto pg =
      choose_pseudo_goal(p, a.spec.radius, neighbours_of(i, states), walls_, world_.bounds, pseudo_goal_params(), a.rng);
  if (!pg) return;  // nothing admissible now; the detector fires again later
  perturb(i, p, *pg, kNobody, now, out);
}

std::vector<Neighbour> FleetController::neighbours_of(std::size_t i, const std::vector<AgentState>& states) const {
  const Vec2& p = states[i].position;
  std::vector<Neighbour> around;
  for (std::size_t j = 0; j < agents_.size(); ++j)
    if (j != i && (states[j].position - p).norm() <= 3.0 * params_.perturbation_radius + 1.0)
      around.push_back({states[j].position, agents_[j].spec.radius});
  return around;
}

PseudoGoalParams FleetController::pseudo_goal_params() const {
  PseudoGoalParams pp;
  pp.delta = params_.perturbation_radius;
  pp.candidates = options_.pseudo_goal_candidates;
  pp.margin = params_.planner_margin;
  return pp;
}

void FleetController::perturb(std::size_t i, const Vec2& from, const Vec2& pseudo_goal, std::size_t yield_to,
                              double now, FleetTick& out) {
  Agent& a = agents_[i];
  a.yield_to = yield_to;
  a.pseudo_goal = pseudo_goal;
  a.tracker.set_path({from, pseudo_goal});
  a.mode = AgentMode::Perturbing;
  a.perturb_started = now;
  out.new_pseudo_goals.push_back({i, {now, from, pseudo_goal}});
}

void FleetController::follow_perturbation(std::size_t i, bool perturbing, const Vec2& pseudo_goal, double since,
                                          const Vec2& from) {
  Agent& a = agents_.at(i);
  if (a.obstacle || !a.has_goal || !is_finite(pseudo_goal) || !is_finite(from)) return;
  if (!perturbing) {
    if (a.mode == AgentMode::Perturbing) plan_to_goal(a, from);
    return;
  }
  if (a.mode == AgentMode::Perturbing && a.pseudo_goal == pseudo_goal) return;
  a.yield_to = kNobody;
  a.pseudo_goal = pseudo_goal;
  a.tracker.set_path({from, pseudo_goal});
  a.mode = AgentMode::Perturbing;
  a.perturb_started = since;
}

const FleetTick& FleetController::tick(double now, const std::vector<AgentState>& states) {
  if (states.size() != agents_.size())
    throw std::invalid_argument("FleetController::tick: " + std::to_string(states.size()) +
                                " states for " + std::to_string(agents_.size()) + " agents");
  const std::size_t n = agents_.size();
  replan_around_obstacles(states);
  std::vector<BarrierAgent>& barrier = last_barrier_;
  std::vector<Vec2>& u_hat = last_u_hat_;
  std::vector<Vec2>& v_pref = v_pref_;
  barrier.resize(n);
  u_hat.assign(n, Vec2::Zero());
  v_pref.assign(n, Vec2::Zero());
  for (std::size_t i = 0; i < n; ++i) {
    Agent& a = agents_[i];
    const AgentState& s = states[i];
    if (a.obstacle || !usable(s)) {
      // A static obstacle: at rest, no authority, so its neighbours do all the braking.
      // (An unusable state is left out of the avoidance below.)
      barrier[i] = {{s.position, Vec2::Zero()}, a.spec.radius + a.reach, 0.0, a.spec.max_speed, 0.0,
                    static_cast<std::int32_t>(i)};
      continue;
    }
    if (a.mode == AgentMode::Perturbing && (now - a.perturb_started >= params_.pseudo_goal_timeout ||
                                            (a.yield_to == kNobody ? (s.position - a.pseudo_goal).norm() <=
                                                                         params_.goal_tolerance
                                                                   : way_clear(a, states))))
      plan_to_goal(a, s.position);
    const double to_goal = (s.position - a.spec.goal).norm();
    if (a.mode == AgentMode::Navigating && arrived(i, s)) a.mode = AgentMode::Arrived;
    if (a.mode == AgentMode::Arrived && to_goal > 2.0 * params_.goal_tolerance) plan_to_goal(a, s.position);

    const AgentLimits limits{a.spec.max_accel, a.spec.max_speed};
    if (a.mode == AgentMode::Idle) {
      u_hat[i] = clamp_norm(-options_.nominal.velocity_gain * s.velocity, limits.max_accel);
    } else {
      const Vec2& target = a.tracker.update(s.position, options_.nominal.switch_radius);
      v_pref[i] = desired_velocity(s, target, a.tracker.at_last(), limits, options_.nominal);
      u_hat[i] = nominal_acceleration(s, target, a.tracker.at_last(), limits, options_.nominal);
    }
    const double margin = options_.barrier_margin_ticks * params_.dt * a.spec.max_speed;
    barrier[i] = {s, a.spec.radius + margin, a.spec.max_accel, a.spec.max_speed, a.delay, static_cast<std::int32_t>(i)};
  }

  AvoidanceOutput& res = avoidance_out_;
  const Stopwatch watch;
  known_.clear();
  for (std::size_t i = 0; i < n; ++i)  // an obstacle is at rest: its position is all it needs
    if (agents_[i].obstacle ? is_finite(states[i].position) : usable(states[i])) known_.push_back(i);
  if (known_.size() == n) {
    avoidance_->compute(barrier, u_hat, v_pref, res);
  } else {
    // Only the agents whose states are usable take part; the others get u = 0 and the
    // braking flag: without a finite velocity there is no braking command to give.
    known_barrier_.clear();
    known_u_hat_.clear();
    known_v_pref_.clear();
    for (const std::size_t i : known_) {
      known_barrier_.push_back(barrier[i]);
      known_u_hat_.push_back(u_hat[i]);
      known_v_pref_.push_back(v_pref[i]);
    }
    avoidance_->compute(known_barrier_, known_u_hat_, known_v_pref_, known_out_);
    res.u.assign(n, Vec2::Zero());
    res.fallback.assign(n, true);
    res.deferred.assign(n, false);
    res.stats = known_out_.stats;
    res.stats.fallbacks += static_cast<int>(n - known_.size());
    for (std::size_t k = 0; k < known_.size(); ++k) {
      res.u[known_[k]] = known_out_.u[k];
      res.fallback[known_[k]] = known_out_.fallback[k];
      res.deferred[known_[k]] = k < known_out_.deferred.size() && known_out_.deferred[k];
    }
  }
  res.deferred.resize(n, false);  // methods without a budget leave it empty
  // The methods promise finite commands (AvoidanceOutput), but a speed near 1e308 or
  // agents 1e300 m apart overflow their arithmetic (found by tests/fuzz/fuzz_controller.cpp):
  // such a command becomes the braking fallback, and is counted.
  for (std::size_t i = 0; i < n; ++i) {
    if (is_finite(res.u[i])) continue;
    res.u[i] = usable(states[i]) ? braking_acceleration(states[i].velocity, agents_[i].spec.max_accel, params_.dt)
                                 : Vec2::Zero();
    res.fallback[i] = true;
    ++res.stats.fallbacks;
    ++res.stats.non_finite_commands;
  }
  res.stats.filter_cpu_s = watch.cpu_s();
  res.stats.filter_wall_s = watch.wall_s();
  FleetTick& out = tick_;
  out.stats = res.stats;
  out.agents.resize(n);
  out.new_pseudo_goals.clear();
  out.deadlocks = 0;
  stuck_.assign(n, false);
  fired_.clear();
  for (std::size_t i = 0; i < n; ++i) {
    Agent& a = agents_[i];
    if (a.obstacle) res.u[i] = Vec2::Zero();
    // A deferred agent got no decision: its deadlock timer learns nothing this tick.
    if (a.obstacle || res.deferred[i] || !usable(states[i]) || a.mode == AgentMode::Arrived ||
        a.mode == AgentMode::Idle)
      continue;
    stuck_[i] = a.detector.stuck(res.u[i], u_hat[i], states[i].velocity);
    if (!stuck_[i]) a.waited = 0;
    if (a.detector.update(stuck_[i], params_.dt)) {
      ++out.deadlocks;
      if (follower_) continue;  // the commander's decision: follow_perturbation
      if (options_.controller == ControllerKind::Spgp) start_perturbation(i, states, now, out);
      if (options_.controller == ControllerKind::SpgpYield) fired_.push_back(i);
    }
  }
  for (const std::size_t i : fired_) give_way_or_wait(i, states, now, out);
  for (std::size_t i = 0; i < n; ++i) {
    Agent& a = agents_[i];
    out.agents[i] = {res.u[i], u_hat[i], res.fallback[i] ? AgentMode::Braking : a.mode,
                     static_cast<bool>(res.fallback[i]), static_cast<bool>(res.deferred[i])};
  }
  return out;
}

}  // namespace fleet
