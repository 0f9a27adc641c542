#include "fleet/coordination/coordinator.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "fleet/lifelong/task_validation.hpp"
#include "fleet/realtime/possible_futures.hpp"

namespace fleet {

const char* to_string(StatusMode m) {
  switch (m) {
    case StatusMode::Idle: return "idle";
    case StatusMode::Navigating: return "navigating";
    case StatusMode::Perturbing: return "perturbing";
    case StatusMode::Arrived: return "arrived";
    case StatusMode::Braking: return "braking";
    case StatusMode::Stale: return "stale";
    case StatusMode::Rejected: return "rejected";
  }
  return "unknown";
}

namespace {
std::string fmt_point(const Vec2& p) {
  std::ostringstream os;
  os << "(" << p.x() << ", " << p.y() << ")";
  return os.str();
}
StatusMode status_mode(AgentMode m) {
  switch (m) {
    case AgentMode::Idle: return StatusMode::Idle;
    case AgentMode::Navigating: return StatusMode::Navigating;
    case AgentMode::Perturbing: return StatusMode::Perturbing;
    case AgentMode::Arrived: return StatusMode::Arrived;
    case AgentMode::Braking: return StatusMode::Braking;
  }
  return StatusMode::Idle;
}
/// Real time: plans sent that a robot may still take, at most; beyond, it is held (an
/// obstacle where its futures can take it) until it reports again.
constexpr std::size_t kMaxPending = 12;
/// Lateness samples kept per robot (1 s at 20 Hz).
constexpr std::size_t kLatenessWindow = 20;
/// Ticks beyond this are refused: 2^40 periods of 50 ms are 1700 years (a tick of
/// 2^64 - 1 used to pass the jump check and end a lockstep run).
constexpr std::uint64_t kMaxPlausibleTick = 1ULL << 40;
/// An unchanged status is sent again after this many ticks.
constexpr std::uint64_t kStatusRefreshTicks = 20;
/// A robot braking on the fallback for this long in a row is an alarm, s.
constexpr double kFallbackAlarmSeconds = 1.0;
}  // namespace

struct Coordinator::Slot {
  bool connected = false;      ///< has announced itself (or was expected and sent a state)
  bool have_state = false;
  bool stale = true;
  AgentState state;
  std::uint64_t tick = 0;
  double last_seen = 0.0;      ///< s of the last accepted state
  SenderId owner{};            ///< the process that owns this id
  bool has_owner = false;
  std::string reason;          ///< shown on the status topic
  double received_at = 0.0;    ///< s the current state arrived
  bool commanded = false;      ///< a command was sent (its lag reports count from then)
  CommandValidity validity;    ///< real time: steps a command may drive, and the margin
  double last_refusal_log = -1e9;  ///< s of the last refused-state log line
  bool unheard = false;        ///< real time: its newest state is older than any command could
                               ///< drive; an obstacle where it can be (hold_if_unheard)
  AgentStatusReport last_status;  ///< the last one published
  bool status_sent = false;
  bool rejoining = false;  ///< lockstep: back from stale with a state older than the next tick;
                           ///< commanded at that tick (it jumps to it), not waited for
  // Real time.
  PossibleFutures futures;  ///< every way it may move from its newest report on
  std::deque<std::pair<std::uint64_t, std::uint64_t>> sent;  ///< recent plans sent: (id, anchor)
  std::uint64_t heard_checked = 0;  ///< the newest plan id whose lateness was counted
  bool heard_any = false;           ///< it has reported hearing a plan of ours
  std::uint32_t numbering = 0;      ///< of its newest accepted state
  std::deque<std::uint64_t> lateness;  ///< steps late the recent plans arrived (0: in time)
  std::uint64_t anchor = 0;  ///< this tick's anchor, and where it will be there
  AgentState expected;
  bool commandable = false;
  PossibleFutures held;      ///< a held or unaligned robot, as a static disc over its futures
  bool answer_only = false;  ///< held far ahead of our numbering, at rest: sent an answer to realign by
  std::string alarm;         ///< a safety violation going on (it leads its status reason)
  std::uint32_t fallback_run = 0;  ///< ticks in a row it got the braking fallback
};

namespace {

/// The controller's options with the filter's time budget: a share of the period in
/// real time, none in lockstep (a lockstep run must not depend on the machine's speed).
TaskRunnerOptions task_options(const CoordinatorOptions& options) {
  TaskRunnerOptions t;
  t.plan_tries_per_tick = options.lockstep ? 0 : Coordinator::kTaskPlanTriesPerTick;
  return t;
}

FleetControllerOptions controller_options(const Scenario& scenario, const CoordinatorOptions& options) {
  FleetControllerOptions c = options.controller;
  c.filter_budget_s = options.lockstep ? 0.0 : std::max(0.0, options.filter_budget) * scenario.controller.dt;
  return c;
}

}  // namespace

Coordinator::Coordinator(const Scenario& scenario, CoordinatorOptions options, LogSink log)
    : tasks_(task_options(options)),
      scenario_(scenario),
      options_(options),
      log_(std::move(log)),
      controller_(scenario.world, scenario.controller, controller_options(scenario, options)),
      schedule_(scenario.controller.dt, options.lockstep ? 0.0 : options.early_window),
      walls_(scenario.world.wall_map()),
      enclosure_(scenario.world.enclosed_wall_map()),
      verifier_(enclosure_, scenario.controller.dt) {
  for (const AgentSpec& a : scenario_.agents) {
    std::string error;
    const std::size_t i = controller_.add_agent(a, true, &error);
    if (!error.empty()) log(LogLevel::Error, "agent '" + a.id + "': " + error);
    index_[a.id] = i;
    Slot s;
    s.state = {a.start, Vec2::Zero()};
    s.validity = CommandValidity(options_.validity);
    // Until it reports, it is where it starts, at rest (a fresh fleet).
    s.futures = PossibleFutures({a.max_accel, a.max_speed, scenario_.controller.dt}, a.radius);
    s.futures.confirm(0, s.state, Plan::none());
    slots_.push_back(s);
    watch_.add(a.radius);
    controller_.set_obstacle(i, true, /*plan_around=*/false);  // until it shows up
  }
}

Coordinator::~Coordinator() = default;

std::size_t Coordinator::size() const { return slots_.size(); }
bool Coordinator::has_state(std::size_t i) const { return slots_.at(i).have_state; }
bool Coordinator::stale(std::size_t i) const { return slots_.at(i).stale || slots_.at(i).unheard; }
const AgentState& Coordinator::state(std::size_t i) const { return slots_.at(i).state; }
const std::string& Coordinator::reason(std::size_t i) const { return slots_.at(i).reason; }
const PossibleFutures& Coordinator::futures(std::size_t i) const { return slots_.at(i).futures; }

void Coordinator::follow_grid(std::uint64_t tick, double due_at) {
  if (options_.lockstep || !started_) return;
  constexpr double kTolerance = 0.003;  // s: the diagnostics' own delivery jitter
  const double dt = scenario_.controller.dt;
  const double ours = schedule_.scheduled();
  const double theirs = due_at + (static_cast<double>(schedule_.next_tick()) - static_cast<double>(tick)) * dt;
  if (std::abs(ours - theirs) <= kTolerance) return;
  schedule_.follow(tick + 1, due_at + dt);
}

bool Coordinator::follow_perturbation(const std::string& id, bool perturbing, const Vec2& pseudo_goal,
                                      std::uint64_t tick) {
  const auto it = index_.find(id);
  if (options_.lockstep || it == index_.end()) return false;
  const Slot& s = slots_[it->second];
  controller_.follow_perturbation(it->second, perturbing, pseudo_goal, static_cast<double>(tick) * scenario_.controller.dt,
                                  s.state.position);
  return true;
}

bool Coordinator::observe_plan(const std::string& id, const Plan& plan, const AgentState& expected,
                               std::uint32_t numbering) {
  auto it = index_.find(id);
  if (options_.lockstep || it == index_.end()) return false;
  Slot& s = slots_[it->second];
  const AgentSpec& spec = controller_.spec(it->second);
  // What SimulatedAgent::receive would drop is no future of the robot's; a horizon past
  // the longest the certificate admits is no plan of a daemon of this fleet.
  const bool takeable = is_finite(plan.u) && plan.u.norm() <= spec.max_accel * (1.0 + 1e-6) &&
                        plan.last >= plan.anchor && is_finite(expected.position) && is_finite(expected.velocity) &&
                        plan.last - plan.anchor < static_cast<std::uint64_t>(options_.validity.max_steps) + 1;
  if (!takeable || !s.futures.known() || plan.anchor < s.futures.report_tick()) return false;
  s.futures.add(plan, expected, numbering);
  return true;
}

Refusal Coordinator::announce(const Announcement& m, double now, bool* announced, AgentStatusReport* status) {
  (void)now;
  if (announced) *announced = false;
  const std::string& id = m.agent_id;
  if (!(std::isfinite(m.radius) && m.radius > 0 && std::isfinite(m.max_accel) && m.max_accel > 0 &&
        std::isfinite(m.max_speed) && m.max_speed > 0))
    return {true, "radius, max_accel and max_speed must be finite and > 0"};
  auto it = index_.find(id);
  if (it != index_.end()) {
    Slot& s = slots_[it->second];
    if (s.has_owner && s.owner != m.sender && !s.stale) {
      log(LogLevel::Warn, "agent '" + id + "': a second process announced the same id; ignoring it");
      s.reason = "duplicate agent id: a second process announced '" + id + "' and is ignored";
      return {};
    }
    s.owner = m.sender;
    s.has_owner = true;
    s.connected = true;
    return {};
  }
  // A new agent holds its slot (the caller's gate admitted it) but enters the world
  // only with its first state: until then its position is unknown, and an obstacle
  // at a made-up place would push the others around.
  const bool first = pending_joins_.count(id) == 0;
  pending_joins_[id] = m;
  if (!first) return {};
  std::ostringstream os;
  os << "agent '" << id << "' announced (radius " << m.radius << " m, alpha " << m.max_accel << " m/s^2, v_max "
     << m.max_speed << " m/s); it joins with its first state";
  log(LogLevel::Info, os.str());
  if (announced) *announced = true;
  if (status) {
    *status = {};
    status->agent_id = id;
    status->mode = StatusMode::Idle;
    status->reason = "announced: joins the fleet with its first state";
  }
  return {};
}

std::size_t Coordinator::join(const std::string& id, const Vec2& at, double now) {
  auto pj = pending_joins_.find(id);
  AgentSpec spec;
  spec.id = id;
  spec.radius = pj->second.radius;
  spec.max_accel = pj->second.max_accel;
  spec.max_speed = pj->second.max_speed;
  spec.start = at;
  spec.goal = at;
  const std::size_t i = controller_.add_agent(spec, false, nullptr);
  index_[id] = i;
  Slot s;
  s.validity = CommandValidity(options_.validity);
  s.connected = true;
  s.owner = pj->second.sender;
  s.has_owner = true;
  s.last_seen = now;
  s.state = {at, Vec2::Zero()};
  s.reason = "joined at " + fmt_point(at);
  s.futures = PossibleFutures({spec.max_accel, spec.max_speed, scenario_.controller.dt}, spec.radius);
  s.futures.confirm(0, s.state, Plan::none());
  slots_.push_back(s);
  watch_.add(spec.radius);
  controller_.set_obstacle(i, true, /*plan_around=*/false);  // until the state is accepted
  pending_joins_.erase(pj);
  log(LogLevel::Info, "agent '" + id + "' joined at " + fmt_point(at));
  return i;
}

std::string Coordinator::implausible_join(const Announcement& a, const StateReport& m, double now) const {
  std::string why;
  if (!is_finite(m.position) || !is_finite(m.velocity)) {
    why = "non-finite position or velocity";
  } else {
    AgentSpec spec;
    spec.radius = a.radius;
    spec.max_accel = a.max_accel;
    spec.max_speed = a.max_speed;
    spec.start = spec.goal = m.position;
    const Slot none;  // no state yet: only the checks of a first state apply
    why = implausible(none, spec, m, now, false);
  }
  if (why.empty()) return why;
  return "first state rejected: " + why + "; the agent joins with its first state that passes the checks";
}

std::string Coordinator::implausible(const Slot& s, const AgentSpec& spec, const StateReport& m, double now,
                                     bool renumbered) const {
  std::ostringstream os;
  const Vec2& p = m.position;
  const Vec2& v = m.velocity;
  const Aabb& world = scenario_.world.bounds;
  if (p.x() < world.min.x() || p.y() < world.min.y() || p.x() > world.max.x() || p.y() > world.max.y()) {
    os << "position " << fmt_point(p) << " is outside the world";
    return os.str();
  }
  // An agent keeps its own speed limit; a little over it is rounding.
  if (v.norm() > spec.max_speed * 1.05 + 1e-6) {
    os << "speed " << v.norm() << " m/s is above the agent's limit " << spec.max_speed << " m/s";
    return os.str();
  }
  if (m.tick > kMaxPlausibleTick) {
    os << "tick " << m.tick << " is implausible (above " << kMaxPlausibleTick << ")";
    return os.str();
  }
  const double dt = scenario_.controller.dt;
  if (!s.have_state) {
    // A scenario agent starts at its start; one that has driven for `tick` periods
    // (a restarted daemon finds it on its way) is at most that far from it. (A joiner's
    // start is where this very state put it.)
    const double t = static_cast<double>(m.tick) * dt;
    const double reach = spec.max_speed * t + options_.jump_margin;
    const double away = (p - spec.start).norm();
    if (away > reach) {
      os << "first state at " << fmt_point(p) << " is " << away << " m from the scenario's start "
         << fmt_point(spec.start) << ", farther than it can drive by tick " << m.tick << " (" << reach << " m)";
      return os.str();
    }
    return {};
  }
  const double silence = now - s.last_seen;
  if (!s.stale && !renumbered) {  // a stale agent's id may be carried by a new process, counting afresh
    // Ticks go forward (a repeated or older sample is not news), by at most what the
    // time since the last state allows, or up to the coordinator's own tick numbers
    // (a real-time agent takes them with its first command).
    // Backwards only from another coordinator's numbering onto ours (an agent
    // realigning to a restarted coordinator).
    const bool ours = s.tick > latest_tick_ + 20 && m.tick + 20 >= latest_tick_ && m.tick <= latest_tick_ + 20;
    if (m.tick < s.tick && !ours) return "tick goes backwards (last accepted " + std::to_string(s.tick) + ")";
    const double allowed = std::max(static_cast<double>(s.tick) + 2.0 * silence / dt + 20.0,
                                    static_cast<double>(latest_tick_) + 20.0);
    if (static_cast<double>(m.tick) > allowed)
      return "tick jumps ahead by " + std::to_string(m.tick - s.tick) + " after " + std::to_string(silence) + " s";
  }
  // However long it was silent, it cannot have moved faster than its limits allow.
  const double ticks = m.tick > s.tick ? static_cast<double>(m.tick - s.tick) : 0.0;
  const double elapsed = s.stale ? silence : std::max(ticks * dt, silence);
  const double reach = spec.max_speed * elapsed + 0.5 * spec.max_accel * elapsed * elapsed + options_.jump_margin;
  const double reach_capped = std::min(reach, spec.max_speed * elapsed + options_.jump_margin +
                                                  0.5 * spec.max_speed * spec.max_speed / spec.max_accel);
  const double jump = (p - s.state.position).norm();
  if (jump > reach_capped) {
    os << "jumped " << jump << " m in " << elapsed << " s (at most " << reach_capped << " m possible)";
    return os.str();
  }
  return {};
}

void Coordinator::refuse_state(Slot& s, const std::string& id, const std::string& why, double now) {
  s.reason = why;
  if (now - s.last_refusal_log >= 1.0) {  // a stream of them is one line a second
    log(LogLevel::Warn, "agent '" + id + "': " + why);
    s.last_refusal_log = now;
  }
}

bool Coordinator::refuse(const std::string& id, const std::string& why, double now) {
  auto it = index_.find(id);
  if (it == index_.end()) return false;
  refuse_state(slots_[it->second], id, why, now);
  return true;
}

Coordinator::Intake Coordinator::receive_state(const StateReport& m, double now, std::string* reason) {
  auto it = index_.find(m.agent_id);
  if (it == index_.end()) {
    auto unknown = [&](const std::string& why) {
      if (reason) *reason = why;
      return Intake::Unknown;
    };
    auto pj = pending_joins_.find(m.agent_id);
    if (pj == pending_joins_.end()) return unknown("unknown agent id: publish AgentInfo first");
    // A joiner's start is where its first state puts it, so only a state of the
    // process that announced it, and one that passes every check, may put it there:
    // a refused one would have fixed the start for good, and every genuine state
    // after it would have failed the reach check (issue 25).
    if (pj->second.sender != m.sender) return Intake::Ignored;
    if (const std::string why = implausible_join(pj->second, m, now); !why.empty()) return unknown(why);
    join(m.agent_id, m.position, now);
    it = index_.find(m.agent_id);
  }
  const std::size_t i = it->second;
  Slot& s = slots_[i];
  if (s.has_owner && s.owner != m.sender && !s.stale) return Intake::Ignored;  // a duplicate while the owner lives
  // A state from before the robot renumbered its ticks (still on its way) is old news;
  // a new process carrying the id counts afresh.
  if (s.has_owner && s.owner != m.sender) s.numbering = 0;
  if (s.have_state && m.numbering < s.numbering) return Intake::Ignored;
  const bool renumbered = s.have_state && m.numbering > s.numbering;
  s.owner = m.sender;
  s.has_owner = true;
  s.connected = true;
  const Vec2& p = m.position;
  const Vec2& v = m.velocity;
  if (!is_finite(p) || !is_finite(v)) {
    s.reason = "state of tick " + std::to_string(m.tick) + " rejected: non-finite position or velocity";
    log(LogLevel::Warn, "agent '" + m.agent_id + "': " + s.reason);
    return Intake::Refused;
  }
  const AgentSpec& spec = controller_.spec(i);
  if (const std::string why = implausible(s, spec, m, now, renumbered); !why.empty()) {
    refuse_state(s, m.agent_id, "state of tick " + std::to_string(m.tick) + " rejected: " + why, now);
    return Intake::Refused;
  }
  const bool first = !s.have_state;
  const bool was_stale = s.stale;
  if (s.reason.rfind("state of tick ", 0) == 0) s.reason.clear();  // its states are good again
  s.state = {p, v};
  s.tick = m.tick;
  s.numbering = m.numbering;
  robots_term_ = std::max(robots_term_, m.term);
  // A robot that received a command in the step before this state is being commanded.
  if (m.heard_tick > 0 && m.tick >= m.heard_at && m.tick - m.heard_at <= 1)
    robots_commanded_at_ = std::max(robots_commanded_at_, now);
  robots_heard_at_ = std::max(robots_heard_at_, now);
  s.have_state = true;
  s.last_seen = now;
  s.received_at = now;
  if (s.commanded) s.validity.report(m.command_lag);
  if (!options_.lockstep) {
    s.futures.confirm(m.tick, s.state, m.plan, m.numbering);
    // How late the newest plan it heard of came: its tick then, against the plan's anchor.
    s.heard_any |= m.heard_tick > 0;
    if (m.heard_tick > s.heard_checked) {
      s.heard_checked = m.heard_tick;
      for (const auto& [id, anchor] : s.sent)
        if (id == m.heard_tick) {
          s.lateness.push_back(m.heard_at > anchor ? m.heard_at - anchor : 0);
          if (s.lateness.size() > kLatenessWindow) s.lateness.pop_front();
        }
    }
  }
  s.stale = false;
  s.unheard = false;
  controller_.set_obstacle(i, false);
  if (was_stale && !first) log(LogLevel::Info, "agent '" + m.agent_id + "' is back at " + fmt_point(p));
  // Held stale, it still waits for the command of its own tick, which is past: were it
  // waited for again it would be held stale again, and never hear from us.
  s.rejoining = options_.lockstep && was_stale && !first && s.tick <= latest_tick_;
  // A restarted daemon (or a late agent) finds it away from where its plan starts.
  if (first && !take_restored_goal(i, p) && controller_.has_goal(i) &&
      (controller_.path(i).front() - p).norm() > 1e-9) {
    std::string error;
    if (!controller_.set_goal(i, p, controller_.spec(i).goal, &error)) s.reason = "replan failed: " + error;
  }
  watch_.set_stale(i, false);
  seen_.clear();
  watch_.observe(i, m.tick, p, seen_);
  if (!seen_.empty()) raise(seen_);
  return Intake::Accepted;
}

void Coordinator::raise(const std::vector<SafetyViolation>& seen) {
  auto mm = [](double gap) {
    std::ostringstream os;
    os << std::fixed << std::setprecision(4) << -gap << " m";
    return os.str();
  };
  for (const SafetyViolation& v : seen) {
    const std::string& a = id(v.a);
    const std::string& b = id(v.b);
    const std::string what = v.kind == SafetyViolation::Kind::Pair ? "'" + a + "' and '" + b + "' overlap"
                                                                   : "'" + a + "' is inside a wall";
    if (v.begins) {
      log(LogLevel::Warn, "safety violation: " + what + " by " + mm(v.gap) + " in their states of tick " +
                              std::to_string(v.tick));
      if (v.kind == SafetyViolation::Kind::Pair) {
        slots_[v.a].alarm = "overlapping '" + b + "' since tick " + std::to_string(v.tick);
        slots_[v.b].alarm = "overlapping '" + a + "' since tick " + std::to_string(v.tick);
      } else {
        slots_[v.a].alarm = "inside a wall since tick " + std::to_string(v.tick);
      }
    } else {
      const std::string subject = v.kind == SafetyViolation::Kind::Pair ? "'" + a + "' and '" + b + "' overlapped"
                                                                        : "'" + a + "' was inside a wall";
      log(LogLevel::Warn, "safety violation ended: " + subject + " from tick " + std::to_string(v.since) + " to " + std::to_string(v.tick) +
                              ", by up to " + mm(v.gap));
      slots_[v.a].alarm.clear();
      slots_[v.b].alarm.clear();
    }
  }
}

void Coordinator::watch_deferrals(std::uint64_t k, const FleetTick& t) {
  // Said at once, then at most every 5 s with what the interval added up to: a crowd
  // whose solves outgrow the budget must not go unnoticed, nor flood the log.
  deferral_since_log_.first += static_cast<std::uint64_t>(t.stats.qp_deferred);
  deferral_since_log_.second += static_cast<std::uint64_t>(t.stats.agents_deferred);
  if (deferral_since_log_.first == 0) return;
  const double dt = scenario_.controller.dt;
  const auto every = static_cast<std::uint64_t>(std::ceil(5.0 / dt));
  if (deferral_logged_ && k < last_deferral_log_ + every) return;
  std::ostringstream os;
  os << "safety filter: " << deferral_since_log_.first << " component(s), " << deferral_since_log_.second
     << " robot-tick(s), not solved within the budget of " << 1e3 * options_.filter_budget * dt << " ms "
     << (deferral_logged_ ? "since tick " + std::to_string(last_deferral_log_) : "at tick " + std::to_string(k))
     << " (this tick: " << t.stats.agents_deferred << " robots); their robots kept the plans they had";
  log(LogLevel::Warn, os.str());
  deferral_logged_ = true;
  last_deferral_log_ = k;
  deferral_since_log_ = {0, 0};
}

void Coordinator::watch_fallbacks(const FleetTick& t) {
  const double dt = scenario_.controller.dt;
  const auto alarm_after = static_cast<std::uint32_t>(std::ceil(kFallbackAlarmSeconds / dt - 1e-9));
  for (std::size_t i = 0; i < slots_.size() && i < t.agents.size(); ++i) {
    Slot& s = slots_[i];
    if (t.agents[i].fallback) {
      if (++s.fallback_run == alarm_after)
        log(LogLevel::Warn, "agent '" + id(i) + "': braking fallback for " + std::to_string(alarm_after) +
                                " ticks in a row: the safety filter certifies no command for it");
      continue;
    }
    if (s.fallback_run >= alarm_after)
      log(LogLevel::Info, "agent '" + id(i) + "': braking fallback ended after " + std::to_string(s.fallback_run) +
                              " ticks");
    s.fallback_run = 0;
  }
}

GoalDecision Coordinator::decide_goal(const std::string& id, const std::string& request, const Vec2& goal) {
  using Kind = GoalDecision::Kind;
  auto it = index_.find(id);
  if (it == index_.end()) {
    const std::string why = request + " rejected: " +
                            (pending_joins_.count(id) ? "the agent has sent no state yet" : "unknown agent id");
    return {Kind::UnknownAgent, why};
  }
  const std::size_t i = it->second;
  Slot& s = slots_[i];
  bool accepted = false;
  if (const Task* t = tasks_.board().task_of(i)) {
    // The task would send it elsewhere at its next stop: one master at a time.
    s.reason = request + " rejected: agent '" + id + "' is doing task '" + t->id + "' (cancel the task first)";
    log(LogLevel::Info, "agent '" + id + "': " + s.reason);
    return {Kind::Rejected, s.reason};
  }
  if (!is_finite(goal)) {
    s.reason = request + " rejected: goal is not finite";
  } else if (const PlanResult plan = controller_.plan_goal(i, s.state.position, goal); !plan.ok()) {
    s.reason = request + " rejected: " + plan.message;
  } else if (std::string error; journal_ && !journal_->record({id, goal, request}, &error)) {
    // "Accepted" promises the goal outlives this process: without the record, it is not.
    s.reason = request + " rejected: the goal journal could not record it: " + error;
    log(LogLevel::Error, "agent '" + id + "': " + s.reason);
    return {GoalDecision::Kind::Rejected, s.reason};
  } else {
    controller_.take_goal(i, goal, plan);
    tasks_.forget_trip(i);
    restored_.erase(id);
    accepted = true;
    s.reason = request + " accepted: goal " + fmt_point(goal);
  }
  log(LogLevel::Info, "agent '" + id + "': " + s.reason);
  return {accepted ? Kind::Accepted : Kind::Rejected, s.reason};
}

std::string Coordinator::task_route_problem(const Task& task) const {
  if (slots_.empty()) return "no agent in the fleet to check it with";
  std::size_t i = 0;
  if (!task.agent.empty()) {
    const auto it = index_.find(task.agent);
    if (it == index_.end()) return "agent '" + task.agent + "' is not in the fleet";
    i = it->second;
  }
  const AgentSpec& spec = controller_.spec(i);
  double radius = spec.radius;
  if (task.agent.empty())
    for (std::size_t j = 0; j < slots_.size(); ++j) radius = std::max(radius, controller_.spec(j).radius);
  const std::string geometry = task_problem(task, scenario_.world, walls_, radius, scenario_.controller.planner_margin);
  if (!geometry.empty()) return geometry;
  // Each leg, as the planner sees it (the first from the last stop, as a patrol goes round).
  for (std::size_t k = 0; k < task.stops.size(); ++k) {
    if (k == 0 && (!task.repeat || task.stops.size() == 1)) continue;
    const Vec2& from = task.stops[k == 0 ? task.stops.size() - 1 : k - 1].position;
    // The first try decides reachability (NominalPlanner::step_plan): the other tries of
    // a shortest-of-N plan only shorten, and here they cost a tick's period.
    GoalPlan leg = controller_.begin_goal_plan(i, from, task.stops[k].position);
    controller_.step_goal_plan(leg, 1);
    const PlanResult& plan = leg.steps.result;
    if (!plan.ok())
      return "stop " + std::to_string(k + 1) + " " + fmt_point(task.stops[k].position) + " is unreachable from stop " +
             std::to_string(k == 0 ? task.stops.size() : k) + ": " + plan.message;
  }
  return "";
}

TaskDecision Coordinator::add_task(Task task, const std::string& request) {
  const std::string id = task.id;
  std::string why = task_route_problem(task);
  const double now = static_cast<double>(latest_tick_) * scenario_.controller.dt;
  std::vector<std::string> known;
  for (const auto& [served, i] : index_) known.push_back(served);
  if (why.empty() && tasks_.board().status(id)) why = "task '" + id + "' exists already";
  if (why.empty() && task_journal_) {
    JournaledTask j{task, TaskState::Queued, 0, 0, "", ""};
    if (std::string error; !task_journal_->record_task(j, &error)) {
      why = "the task journal could not record it: " + error;
      log(LogLevel::Error, "task '" + id + "': " + request + " rejected: " + why);
      return {false, request + " rejected: " + why};
    }
  }
  if (why.empty()) why = tasks_.add(std::move(task), now, known);
  if (!why.empty()) {
    log(LogLevel::Info, request + " rejected: " + why);
    return {false, request + " rejected: " + why};
  }
  tasks_used_ = true;
  just_journaled_ = id;
  collect_task_changes();
  const std::string reason = request + " accepted: task '" + id + "' queued";
  log(LogLevel::Info, reason);
  return {true, reason};
}

TaskDecision Coordinator::cancel_task(const std::string& id, const std::string& request) {
  std::vector<AgentState> states;
  for (const Slot& s : slots_) states.push_back(s.state);
  const double now = static_cast<double>(latest_tick_) * scenario_.controller.dt;
  const std::string why = tasks_.cancel(id, now, controller_, states);
  if (!why.empty()) return {false, request + " rejected: " + why};
  task_notes_[id] = "cancelled by " + request;
  collect_task_changes();
  log(LogLevel::Info, "task '" + id + "' cancelled by " + request);
  return {true, request + " accepted: task '" + id + "' cancelled"};
}

std::size_t Coordinator::restore_tasks(const std::vector<JournaledTask>& tasks) {
  std::size_t restored = 0;
  std::vector<std::string> known;
  for (const auto& [served, i] : index_) known.push_back(served);
  for (const JournaledTask& j : tasks) {
    if (j.state == TaskState::Done || j.state == TaskState::Cancelled) continue;
    if (tasks_.board().status(j.task.id)) continue;  // held already (a takeover after a restart)
    std::string why = task_problem(j.task, scenario_.world, walls_, slots_.empty() ? 0.0 : controller_.spec(0).radius,
                                   scenario_.controller.planner_margin);
    // An active task resumes with the robot that had it (it is on its way there, or
    // dwells there); a joiner it names may not have joined yet.
    Task task = j.task;
    if (j.state == TaskState::Active && !j.agent.empty()) task.agent = j.agent;
    std::vector<std::string> named = known;
    if (!task.agent.empty()) named.push_back(task.agent);
    if (why.empty()) why = tasks_.add(task, 0.0, named, j.stop, j.laps);
    if (why.empty() && j.state == TaskState::Active) resuming_.insert(task.agent);
    if (!why.empty()) {
      log(LogLevel::Warn, "task '" + j.task.id + "' not restored from the task journal: " + why);
      continue;
    }
    ++restored;
    tasks_used_ = true;
  }
  return restored;
}

void Coordinator::journal_task(const std::string& id) {
  if (!task_journal_) return;
  const TaskStatus* s = tasks_.board().status(id);
  const Task* t = tasks_.board().task(id);
  if (!s || !t) return;
  JournaledTask j{*t, s->state, s->stop, s->laps, s->agent, task_reason(id)};
  if (std::string error; !task_journal_->record_task(j, &error))
    log(LogLevel::Error, "task '" + id + "': the task journal could not record its progress: " + error);
}

void Coordinator::collect_task_changes() {
  for (std::string& id : tasks_.take_changed()) {
    if (id != just_journaled_) journal_task(id);
    just_journaled_.clear();
    task_changes_.push_back(std::move(id));
  }
  for (std::string& id : tasks_.forget_ended(kTasksKeptEnded)) {
    task_notes_.erase(id);
    tasks_forgotten_.push_back(std::move(id));
  }
}

std::vector<std::string> Coordinator::take_task_changes() {
  collect_task_changes();
  std::vector<std::string> out;
  out.swap(task_changes_);
  return out;
}

std::vector<std::string> Coordinator::take_forgotten_tasks() {
  std::vector<std::string> out;
  out.swap(tasks_forgotten_);
  return out;
}

std::string Coordinator::task_reason(const std::string& id) const {
  const std::string abandoned = tasks_.board().reason(id);
  if (!abandoned.empty()) return abandoned;
  const auto it = task_notes_.find(id);
  return it == task_notes_.end() ? "" : it->second;
}

Coordinator::TaskCounts Coordinator::task_counts() const {
  TaskCounts n;
  n.queued = static_cast<std::uint32_t>(tasks_.board().queued());
  for (std::size_t i = 0; i < slots_.size(); ++i) {
    if (!tasks_.busy(i)) continue;
    ++n.active;
    n.stalled += tasks_.stalled(i);
  }
  n.done = tasks_.totals().completed;
  return n;
}

bool Coordinator::task_stalled(const std::string& id) const {
  const TaskStatus* s = tasks_.board().status(id);
  if (!s || s->state != TaskState::Active) return false;
  const auto it = index_.find(s->agent);
  return it != index_.end() && tasks_.stalled(it->second);
}

void Coordinator::run_tasks(std::uint64_t k) {
  if (!tasks_used_) return;
  const double now = static_cast<double>(k) * scenario_.controller.dt;
  for (; homes_set_ < slots_.size(); ++homes_set_) tasks_.set_home(homes_set_, controller_.spec(homes_set_).start);
  std::vector<AgentState> states;
  std::vector<char> available(slots_.size(), 0);
  for (std::size_t i = 0; i < slots_.size(); ++i) {
    const Slot& s = slots_[i];
    states.push_back(s.state);
    // Heard from, and not driving to an operator's goal (a robot going home is free).
    available[i] = s.have_state && !s.stale && !s.unheard &&
                   (tasks_.idle(i) || !controller_.has_goal(i) || controller_.arrived(i, s.state) ||
                    resuming_.count(controller_.spec(i).id));
  }
  tasks_.advance(now, controller_, states);
  tasks_.dispatch(now, controller_, states, available);
  for (auto r = resuming_.begin(); r != resuming_.end();) {
    const auto it = index_.find(*r);
    r = it != index_.end() && tasks_.busy(it->second) ? resuming_.erase(r) : std::next(r);
  }
  collect_task_changes();
  for (const StallReport& r : tasks_.take_stalls())
    log(LogLevel::Warn, "agent '" + r.agent + "'" + (r.task.empty() ? " on its way home" : " doing task '" + r.task + "'") +
                            ": no progress since " + std::to_string(r.since) + " s, at " + fmt_point(r.position) +
                            ", to " + fmt_point(r.target));
}

void Coordinator::restore_goals(const std::vector<JournaledGoal>& goals) {
  for (const JournaledGoal& g : goals) restored_[g.agent_id] = g;
}

bool Coordinator::take_restored_goal(std::size_t i, const Vec2& p) {
  auto it = restored_.find(id(i));
  if (it == restored_.end()) return false;
  const JournaledGoal g = it->second;
  restored_.erase(it);
  Slot& s = slots_[i];
  const PlanResult plan = is_finite(g.goal) ? controller_.plan_goal(i, p, g.goal) : PlanResult{};
  if (!plan.ok()) {
    const std::string why = is_finite(g.goal) ? plan.message : "goal is not finite";
    log(LogLevel::Warn, "agent '" + g.agent_id + "': journaled " + g.request + " (goal " + fmt_point(g.goal) +
                            ") not restored: " + why + "; it keeps the scenario's goal");
    return false;
  }
  controller_.take_goal(i, g.goal, plan);
  s.reason = g.request + " restored from the goal journal: goal " + fmt_point(g.goal);
  log(LogLevel::Info, "agent '" + g.agent_id + "': " + s.reason);
  return true;
}

void Coordinator::update_staleness(double now) {
  for (auto& [id, i] : index_) {
    Slot& s = slots_[i];
    if (!s.have_state || s.stale || now - s.last_seen <= options_.stale_after) continue;
    s.stale = true;
    watch_.set_stale(i, true);
    controller_.set_obstacle(i, true);
    std::ostringstream os;
    os << "no state for " << now - s.last_seen << " s: kept as a static obstacle at " << fmt_point(s.state.position);
    s.reason = os.str();
    log(LogLevel::Warn, "agent '" + id + "' is stale: " + s.reason);
  }
}

bool Coordinator::any_live() const {
  for (const Slot& s : slots_)
    if (s.have_state && !s.stale) return true;
  return false;
}

bool Coordinator::tick_ready(std::uint64_t k) const {
  for (const Slot& s : slots_)
    if (!s.stale && s.have_state && !s.rejoining && s.tick < k) return false;
  return true;
}

void Coordinator::mark_lockstep_stale(std::uint64_t k) {
  for (auto& [id, i] : index_) {
    Slot& s = slots_[i];
    if (s.stale || !s.have_state || s.rejoining || s.tick >= k) continue;
    s.stale = true;
    watch_.set_stale(i, true);
    controller_.set_obstacle(i, true);
    s.reason = "no state for tick " + std::to_string(k) + " within " + std::to_string(options_.lockstep_timeout) +
               " s: kept as a static obstacle";
    log(LogLevel::Warn, "agent '" + id + "' is stale: " + s.reason);
  }
}

LoopStep Coordinator::poll(double now, bool ready_to_start) {
  LoopStep step;
  if (finished_) {
    step.finished = true;
    return step;
  }
  if (t_start_ < 0.0) t_start_ = waiting_since_ = now;
  if (options_.lockstep) {
    if (!started_) {
      // Wait for the scenario's agents (all of them, or until the startup timeout),
      // and for the caller's command writers to have matched each of their readers.
      bool all = ready_to_start;
      for (const Slot& s : slots_) all &= s.have_state;
      if (!all && now - t_start_ < options_.startup_timeout) {
        step.wait_s = 0.01;
        return step;
      }
      for (const Slot& s : slots_) k_ = std::max(k_, s.tick);
      started_ = true;
      waiting_since_ = paced_from_ = now;
      paced_tick_ = k_;
    }
    if (idle_) {
      waiting_since_ = now;
      idle_ = false;
    }
    // A standby that just took over gives the robots a whole timeout to answer the
    // commands it sends them now (the tick they wait at), however long it had waited.
    if (sending_ && !was_sending_) waiting_since_ = now;
    was_sending_ = sending_;
    if (!any_live()) {  // nobody to serve: wait instead of spinning through ticks
      idle_ = true;
      step.wait_s = 0.01;
      return step;
    }
    if (!tick_ready(k_)) {
      if (!(sending_ || k_ < commander_tick_) || now - waiting_since_ <= options_.lockstep_timeout) {
        step.wait_s = 0.005;
        return step;
      }
      mark_lockstep_stale(k_);
    }
    if (options_.lockstep_pace > 0.0) {  // not before its time on the paced clock
      const double due = paced_from_ + static_cast<double>(k_ - paced_tick_) / options_.lockstep_pace;
      if (now < due) {
        step.wait_s = std::min(due - now, 0.01);
        return step;
      }
    }
    step.run_tick = true;
    return step;
  }
  if (!started_) {
    std::uint64_t first = 0;
    bool restarted = false;
    if (!fleet_ready(now, first, &restarted)) {
      if (restarted && now - waiting_logged_ >= 5.0) {
        waiting_logged_ = now;
        std::string missing;
        for (std::size_t i = 0; i < slots_.size(); ++i)
          if (!slots_[i].have_state) missing += (missing.empty() ? "'" : ", '") + id(i) + "'";
        log(LogLevel::Warn, "the fleet was driven before this coordinator started: the first tick waits until every "
                            "robot is heard from (not yet: " + missing + ")");
      }
      step.wait_s = 0.01;
      return step;
    }
    schedule_.start(now, first);
    started_ = true;
  }
  // Due at T_k; the agents' phase locks put their states just before it, and the
  // tick starts as soon as the last of them is in.
  // A standby (not sending) never starts early: it decides on the grid itself
  // (FailoverRole::may_send relies on it), and an early start buys it nothing.
  const bool all_in = tick_ready(schedule_.next_tick());
  if (!schedule_.due(now, all_in && sending_)) {
    step.wait_s = std::clamp(schedule_.scheduled() - now, 0.0002, 0.002);  // or a state arrives
    return step;
  }
  // A state of this period still on its way is waited for a little: answered a
  // tick later, it would cost its agent a whole period and a step of lag.
  const double grace_end = schedule_.scheduled() + options_.state_grace;
  if (now < grace_end && !all_in) {
    step.wait_s = std::clamp(grace_end - now, 0.0002, 0.001);
    return step;
  }
  step.run_tick = true;
  return step;
}

const CoordinatorTick& Coordinator::begin_tick(double start) {
  tick_start_ = start;
  if (options_.lockstep) {
    compute(k_++, start, start);
  } else {
    update_staleness(start);
    compute(schedule_.next_tick(), start, schedule_.scheduled());
  }
  return out_;
}

TickTiming Coordinator::end_tick(double end) {
  TickTiming timing;
  const double dt = scenario_.controller.dt;
  if (options_.lockstep) {
    // Lockstep has no clock to keep: a tick is never late nor an overrun; the
    // schedule only counts it.
    waiting_since_ = end;
    timing.tick = out_.tick;
    timing.compute_s = end - tick_start_;
    schedule_.finish(schedule_.scheduled(), schedule_.scheduled());
  } else {
    timing = schedule_.finish(tick_start_, end);
    k_ = schedule_.next_tick();
  }
  if (options_.max_time > 0 && static_cast<double>(k_) * dt >= options_.max_time) finished_ = true;
  return timing;
}

bool Coordinator::fleet_ready(double now, std::uint64_t& first_tick, bool* restarted) const {
  // A fresh fleet is at rest where it starts, and its first states say so: nobody needs
  // waiting for (one not heard yet is where it starts). A robot that moves, reports a
  // plan or hearing one was driven by a coordinator before this one (this one
  // restarted): the others may be anywhere, so every robot must be heard from before
  // any plan is checked against it, up to `startup_timeout` (docs/math.md, A2; poll's
  // log names the robots it waits for).
  // Nobody heard yet is no fleet to tick for: were it a restart, the robots' first states
  // would come ahead of a numbering started at 0 (they realign to it, but every one of
  // them at once, and only from rest).
  bool all = true, any = slots_.empty(), moving = false, driven = false;
  first_tick = 0;
  for (const Slot& s : slots_) {
    all &= s.have_state;
    if (!s.have_state) continue;
    any = true;
    first_tick = std::max(first_tick, s.tick + 1);
    moving |= !s.state.velocity.isZero() || s.futures.reported_plan().drives(s.tick);
    driven |= s.heard_any || s.futures.reported_plan().id != 0;
  }
  if (restarted) *restarted = driven;
  return all || (any && !driven && !moving) || now - t_start_ >= options_.startup_timeout;
}

void Coordinator::predict(std::uint64_t k, std::vector<AgentState>& states) {
  const double dt = scenario_.controller.dt;
  const std::uint64_t max_lead = static_cast<std::uint64_t>(std::max(0, options_.max_lead));
  futures_view_.assign(slots_.size(), nullptr);
  // Its ticks are ours once it has heard from us (or, after a restart of ours, from the
  // coordinator before us, whose numbering this one carries on); before, it has never
  // been driven: at rest, where any numbering will do.
  auto aligned = [](const Slot& s) { return s.have_state && (s.heard_any || s.futures.reported_plan().id != 0); };
  // No plan is anchored before the newest tick a robot has reported: its futures start
  // there, and the certificate compares futures only where both are defined. (A robot
  // that reports farther ahead than our plans can be anchored is held, below.)
  std::uint64_t present = k;
  for (const Slot& s : slots_)
    if (aligned(s)) present = std::max(present, std::min(s.futures.report_tick(), k + max_lead));
  for (std::size_t i = 0; i < slots_.size(); ++i) {
    Slot& s = slots_[i];
    const AgentSpec& spec = controller_.spec(i);
    const PossibleFutures& f = s.futures;
    const std::uint64_t report = f.report_tick();
    // At rest with its plan done but far behind our numbering (its process was suspended
    // longer than it catches up): any numbering will do again, and it realigns.
    const bool resting = s.state.velocity.isZero() && !f.reported_plan().drives(report);
    const bool ours = aligned(s) && !(resting && report + max_lead + 2 < k);
    // Anchored where its plan can reach it: this tick, plus the steps its plans have been
    // coming late; never before the present.
    std::uint64_t lead = 0;
    for (const std::uint64_t l : s.lateness) lead = std::max(lead, l);
    s.anchor = std::max({k + std::min(lead, max_lead), present, ours ? report : 0});
    const bool ahead = ours && report > present;
    s.commandable = s.have_state && !s.stale && !ahead && f.pending() < kMaxPending &&
                    (!ours || s.anchor - report <= max_lead + 2);
    // At rest with its plan done but far ahead of our numbering (this coordinator
    // restarted and ticked before the robot's first state came): held, since its futures
    // start at its report, after the present; and answered, with a plan it cannot take,
    // so that it realigns its numbering to ours (SimulatedAgent::answered). Unanswered,
    // it was held for good.
    s.answer_only = ahead && resting && !s.stale && report > k + max_lead + 2;
    s.expected = f.predict(ours ? s.anchor : report);
    states[i] = s.expected;
    futures_view_[i] = &s.futures;
    if (s.commandable || !s.have_state) {
      s.unheard = false;
      continue;
    }
    // Held: no plan of ours can reach it in time (or it is stale). An obstacle for the
    // others' barrier rows where its futures can take it; for the certificate, its
    // futures as they are, or, when they start after the present (it runs ahead of our
    // ticks) or are in another numbering than ours, a disc over everywhere it can have
    // been since the present and can still go.
    if (!s.unheard && !s.stale)
      log(LogLevel::Debug, "agent '" + spec.id + "': last heard at tick " + std::to_string(report) +
                               ", no plan can reach it in time; held where its futures can take it");
    s.unheard = true;
    const Vec2 centre = ahead ? f.reported_state().position : s.expected.position;
    double reach = f.reach(centre, ours ? std::min(s.anchor, report) : report);
    if (ahead) reach += spec.max_speed * dt * static_cast<double>(report - k);
    controller_.set_obstacle(i, true, /*plan_around=*/s.stale);
    controller_.set_obstacle_reach(i, reach);
    if (ahead || (!ours && !s.expected.velocity.isZero())) {
      s.held = PossibleFutures({spec.max_accel, spec.max_speed, dt}, spec.radius + reach);
      s.held.confirm(0, {centre, Vec2::Zero()}, Plan::none());
      futures_view_[i] = &s.held;
    }
  }
}

void Coordinator::certify(std::uint64_t k, double due_at, const FleetTick& t) {
  const double dt = scenario_.controller.dt;
  verifier_.begin(futures_view_);
  for (std::size_t i = 0; i < slots_.size(); ++i) {
    Slot& s = slots_[i];
    if (!s.commandable) {
      if (s.answer_only) answer_only(i, k, due_at, t.agents[i].mode);
      continue;
    }
    if (t.agents[i].deferred) {  // no answer within the budget: it keeps the plan it has
      ++out_.deferred;
      continue;
    }
    const AgentSpec& spec = controller_.spec(i);
    const RobotLimits limits{spec.max_accel, spec.max_speed, dt};
    // The longest drive the certificate admits, down to one step: the longer, the more
    // lost plans it rides through.
    const Future& current = s.futures.futures().front();
    bool sent = false;
    for (int steps = s.validity.steps(); steps >= 1 && !sent; --steps) {
      const Plan plan{k, s.anchor, t.agents[i].u, s.anchor + static_cast<std::uint64_t>(steps - 1)};
      const Future f(s.anchor, s.expected, plan, limits, spec.radius);
      if (!verifier_.admissible(i, f, current)) continue;
      verifier_.accept(i, f);
      if (sending_) s.sent.push_back({k, s.anchor});
      if (s.sent.size() > 64) s.sent.pop_front();
      AgentCommandOut c;
      c.agent = i;
      c.agent_id = spec.id;
      c.acceleration = plan.u;
      c.tick = k;
      c.mode = t.agents[i].mode;
      c.state_tick = s.futures.report_tick();
      c.valid_through = plan.last;
      c.state_wait = due_at - s.received_at;  // against T_k, not the start: the phase locks aim at the grid
      c.anchor = s.anchor;
      c.expected = s.expected;
      c.numbering = s.numbering;
      c.term = term_;
      out_.commands.push_back(std::move(c));
      s.commanded = true;
      sent = true;
    }
    if (!sent) ++out_.refused;
  }
  // Added once every check is done: the verifier holds pointers to the futures. A
  // standby's are not sent: no robot can take them.
  for (const AgentCommandOut& c : out_.commands)
    if (sending_ && !slots_[c.agent].answer_only)
      slots_[c.agent].futures.add({c.tick, c.anchor, c.acceleration, c.valid_through}, c.expected, c.numbering);
}

void Coordinator::answer_only(std::size_t i, std::uint64_t k, double due_at, AgentMode mode) {
  Slot& s = slots_[i];
  // Anchored before the robot's own tick: it cannot drive it (SimulatedAgent::receive
  // finds it late), in this numbering or the next. Not one of its futures, then.
  AgentCommandOut c;
  c.agent = i;
  c.agent_id = id(i);
  c.acceleration = Vec2::Zero();
  c.tick = k;
  c.mode = mode;
  c.state_tick = s.futures.report_tick();
  c.anchor = s.anchor;
  c.valid_through = s.anchor;
  c.state_wait = due_at - s.received_at;
  c.expected = s.futures.reported_state();
  c.numbering = s.numbering;
  c.term = term_;
  out_.commands.push_back(std::move(c));
}

void Coordinator::compute(std::uint64_t k, double tick_start, double due_at) {
  const double dt = scenario_.controller.dt;
  std::vector<AgentState> states;
  states.reserve(slots_.size());
  double oldest = 0.0;
  std::uint32_t stale = 0;
  for (std::size_t i = 0; i < slots_.size(); ++i) {
    const Slot& s = slots_[i];
    states.push_back(s.state);
    stale += s.have_state && s.stale;
    if (s.have_state && !s.stale) oldest = std::max(oldest, tick_start - s.received_at);
  }
  if (!options_.lockstep) predict(k, states);
  latest_tick_ = k;
  run_tasks(k);
  const FleetTick& t = controller_.tick(static_cast<double>(k) * dt, states);
  out_.tick = k;
  out_.commands.clear();
  out_.held = out_.refused = out_.deferred = 0;
  out_.new_pseudo_goals = t.new_pseudo_goals;
  for (const auto& [i, e] : t.new_pseudo_goals)
    log(LogLevel::Info, "agent '" + controller_.spec(i).id + "' deadlocked at " + fmt_point(e.from) +
                            ": pseudo-goal " + fmt_point(e.pseudo_goal));
  modes_.resize(slots_.size());
  for (std::size_t i = 0; i < slots_.size(); ++i) {
    modes_[i] = t.agents[i].mode;
    out_.held += slots_[i].have_state && slots_[i].unheard;
  }
  if (options_.lockstep) {
    for (std::size_t i = 0; i < slots_.size(); ++i) {
      Slot& s = slots_[i];
      if (!s.have_state || s.stale) continue;
      AgentCommandOut c;
      c.agent = i;
      c.agent_id = controller_.spec(i).id;
      c.acceleration = t.agents[i].u;
      c.tick = k;
      c.mode = t.agents[i].mode;
      c.state_tick = s.tick;
      c.valid_through = s.tick;  // the agent waits for exactly this command
      c.anchor = s.tick;
      c.expected = s.state;
      c.term = term_;
      out_.commands.push_back(std::move(c));
      s.commanded = true;
      s.rejoining = false;
    }
  } else {
    certify(k, due_at, t);
  }
  out_.served = static_cast<std::uint32_t>(out_.commands.size());
  out_.stale = stale;
  out_.stats = t.stats;
  out_.oldest_state_s = oldest;
  out_.max_margin_m = 0.0;
  totals_.qp_components += static_cast<std::uint64_t>(t.stats.qp_solves);
  totals_.qp_fast += static_cast<std::uint64_t>(t.stats.fast_solves);
  totals_.qp_ipopt += static_cast<std::uint64_t>(t.stats.ipopt_components);
  totals_.ipopt_calls += static_cast<std::uint64_t>(t.stats.ipopt_calls);
  totals_.fallbacks += static_cast<std::uint64_t>(t.stats.fallbacks);
  totals_.qp_deferred += static_cast<std::uint64_t>(t.stats.qp_deferred);
  totals_.agents_deferred += static_cast<std::uint64_t>(t.stats.agents_deferred);
  watch_fallbacks(t);
  watch_deferrals(k, t);
  out_.violations = watch_.count();
  out_.violations_active = static_cast<std::uint32_t>(watch_.active());
  totals_.plans_sent += options_.lockstep ? 0 : out_.served;
  totals_.plans_refused += out_.refused;
}

void Coordinator::command_not_sent(std::size_t i) {
  if (i >= slots_.size()) return;
  slots_[i].reason =
      "command of tick " + std::to_string(out_.tick) + " not sent: the command writer refused it (see daemon log)";
}

const std::vector<AgentStatusReport>& Coordinator::statuses() {
  statuses_.clear();
  for (std::size_t i = 0; i < slots_.size(); ++i)
    if (slots_[i].connected || slots_[i].have_state) status_of(i, out_.tick, i < modes_.size() ? modes_[i] : AgentMode::Idle);
  return statuses_;
}

void Coordinator::status_of(std::size_t i, std::uint64_t k, AgentMode mode) {
  Slot& s = slots_[i];
  AgentStatusReport st;
  st.agent_id = controller_.spec(i).id;
  st.tick = k;
  st.mode = s.stale || s.unheard ? StatusMode::Stale : status_mode(mode);
  st.goal = controller_.spec(i).goal;
  st.has_pseudo_goal = controller_.perturbing(i);
  st.pseudo_goal = controller_.pseudo_goal(i);
  st.reason = s.alarm.empty() ? s.reason : s.alarm + (s.reason.empty() ? "" : "; " + s.reason);
  // On a change, and once a second otherwise: a status per agent and tick was half
  // of the daemon's DDS writes, and nobody needs it at 20 Hz.
  const AgentStatusReport& last = s.last_status;
  const bool changed = !s.status_sent || st.mode != last.mode || st.reason != last.reason ||
                       st.has_pseudo_goal != last.has_pseudo_goal || st.goal != last.goal ||
                       st.pseudo_goal != last.pseudo_goal;
  if (!changed && k < last.tick + kStatusRefreshTicks) return;
  statuses_.push_back(st);
  s.last_status = st;
  s.status_sent = true;
}

}  // namespace fleet
