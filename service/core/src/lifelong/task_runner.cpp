#include "fleet/lifelong/task_runner.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>

namespace fleet {

namespace {
constexpr double kParkedRange = 3.0;   ///< m: robots at rest this near are planned round after a stall
constexpr double kParkedSpeed = 0.05;  ///< m/s: "at rest"
constexpr double kRedispatchPeriod = 1.0;  ///< s between dispatches while tasks wait and nothing changed

bool tracing() { return std::getenv("FLEET_LIFELONG_TRACE") != nullptr; }
}  // namespace

TaskRunner::Robot& TaskRunner::robot(std::size_t i) {
  if (i >= robots_.size()) robots_.resize(i + 1);
  return robots_[i];
}

void TaskRunner::set_home(std::size_t i, const Vec2& home) {
  if (i >= homes_.size()) homes_.resize(i + 1);
  homes_[i] = home;
}

bool TaskRunner::idle(std::size_t i) const {
  if (busy(i)) return false;
  return i >= robots_.size() || !robots_[i].travelling || !robots_[i].to_stop;
}

void TaskRunner::changed(const std::string& id) {
  if (changed_.empty() || changed_.back() != id) changed_.push_back(id);
}

std::vector<std::string> TaskRunner::take_changed() {
  std::vector<std::string> out;
  out.swap(changed_);
  return out;
}

std::vector<StallReport> TaskRunner::take_stalls() {
  std::vector<StallReport> out;
  out.swap(stalls_);
  return out;
}

std::string TaskRunner::add(Task task, double now, const std::vector<std::string>& known_agents,
                            std::size_t resume_stop, std::uint64_t laps) {
  const std::string id = task.id;
  const std::string why = board_.resume(std::move(task), now, known_agents, resume_stop, laps);
  if (why.empty()) {
    reassign_ = true;
    changed(id);
  }
  return why;
}

std::string TaskRunner::cancel(const std::string& id, double now, FleetController& c,
                               const std::vector<AgentState>& states) {
  const TaskStatus* s = board_.status(id);
  std::size_t agent = robots_.size();
  if (s && s->state == TaskState::Active)
    for (std::size_t i = 0; i < robots_.size(); ++i)
      if (const Task* t = board_.task_of(i); t && t->id == id) agent = i;
  const std::string why = board_.cancel(id, now);
  if (!why.empty()) return why;
  changed(id);
  if (agent < robots_.size() && agent < states.size()) go_home(agent, now, c, states);
  reassign_ = true;
  return "";
}

void TaskRunner::forget_trip(std::size_t i) {
  if (busy(i)) return;
  release(i);
  robot(i) = Robot{};  // a pending plan with it: step_plans skips the robot
}

void TaskRunner::release(std::size_t i) {
  const auto h = held_.find(i);
  if (h == held_.end()) return;
  holder_.erase(h->second);
  held_.erase(h);
}

void TaskRunner::leg_failed(std::size_t i, const std::string& error, bool to_stop, double now, FleetController& c) {
  if (to_stop) {
    const Task* t = board_.task_of(i);
    if (t) changed(t->id);
    board_.abandon(i, "unreachable from " + c.spec(i).id + ": " + error, now);
    if (tracing()) std::fprintf(stderr, "abandoned at %.1f s: %s\n", now, error.c_str());
    ++totals_.abandoned;
    reassign_ = true;
  }
  robot(i).travelling = false;
}

void TaskRunner::go(std::size_t i, const Vec2& to, bool to_stop, double now, FleetController& c,
                    const std::vector<AgentState>& states) {
  Robot& r = robot(i);
  release(i);
  if (o_.plan_tries_per_tick > 0) {
    r = Robot{};  // a new leg: the plan is made over the next ticks
    r.target = to;
    r.to_stop = to_stop;
    r.best = (states[i].position - to).norm();
    r.progress_at = now;
    r.plan_target = to;
    r.plan_to_stop = to_stop;
    start_plan(i, c.begin_goal_plan(i, states[i].position, to), now, c, states);
    return;
  }
  std::string error;
  if (!c.set_goal(i, states[i].position, to, &error)) {
    leg_failed(i, error, to_stop, now, c);
    return;
  }
  r = Robot{};
  r.target = to;
  r.travelling = true;
  r.to_stop = to_stop;
  r.best = (states[i].position - to).norm();
  r.progress_at = now;
}

void TaskRunner::start_plan(std::size_t i, GoalPlan p, double now, FleetController& c,
                            const std::vector<AgentState>& states) {
  Robot& r = robot(i);
  r.plan = std::move(p);
  r.planning = true;
  if (r.plan.steps.done()) {
    finish_plan(i, now, c, states);
    return;
  }
  plan_queue_.push_back(i);
}

void TaskRunner::step_plans(double now, FleetController& c, const std::vector<AgentState>& states) {
  std::uint32_t budget = o_.plan_tries_per_tick;
  while (budget > 0 && !plan_queue_.empty()) {
    const std::size_t i = plan_queue_.front();
    Robot& r = robot(i);
    if (!r.planning) {  // superseded (a cancel, an operator's goal)
      plan_queue_.erase(plan_queue_.begin());
      continue;
    }
    const std::uint32_t n = std::min(budget, r.plan.steps.tries - r.plan.steps.next_try);
    c.step_goal_plan(r.plan, n);
    budget -= n;
    if (!r.plan.steps.done()) break;
    plan_queue_.erase(plan_queue_.begin());
    finish_plan(i, now, c, states);
  }
}

void TaskRunner::finish_plan(std::size_t i, double now, FleetController& c, const std::vector<AgentState>& states) {
  Robot& r = robot(i);
  r.planning = false;
  const PlanResult& plan = r.plan.steps.result;
  if (plan.ok()) {
    c.take_goal(i, r.plan_target, plan);
    r.travelling = true;
    if (!r.plan_replan) {
      r.best = (states[i].position - r.plan_target).norm();
      r.progress_at = now;
    }
  } else if (r.plan_replan && r.plan_around) {
    // No way past the parked robots: a plain new plan (its own seed).
    r.plan_around = false;
    start_plan(i, c.begin_goal_plan(i, states[i].position, r.plan_target), now, c, states);
    return;
  } else if (!r.plan_replan) {
    leg_failed(i, plan.message, r.plan_to_stop, now, c);
  }
  r.plan = GoalPlan{};
}

void TaskRunner::go_home(std::size_t i, double now, FleetController& c, const std::vector<AgentState>& states) {
  if (i < homes_.size() && homes_[i]) {
    go(i, *homes_[i], false, now, c, states);
    return;
  }
  // No home known: it stays where it is.
  release(i);
  std::string error;
  c.set_goal(i, states[i].position, states[i].position, &error);
  robot(i) = Robot{};
}

void TaskRunner::dispatch(double now, FleetController& c, const std::vector<AgentState>& states,
                          const std::vector<char>& available) {
  const bool periodic = board_.queued() > 0 && now >= last_dispatch_ + kRedispatchPeriod;
  if (!reassign_ && !periodic) return;
  reassign_ = false;
  last_dispatch_ = now;
  std::vector<DispatchAgent> agents(states.size());
  for (std::size_t i = 0; i < agents.size(); ++i)
    agents[i] = {c.spec(i).id, states[i].position,
                 board_.task_of(i) == nullptr && (available.empty() || (i < available.size() && available[i]))};
  for (const TaskAssignment& a : board_.assign(agents, now)) {
    changed(a.task);
    go(a.agent, a.stop.position, true, now, c, states);
  }
}

void TaskRunner::advance(double now, FleetController& c, const std::vector<AgentState>& states) {
  if (o_.plan_tries_per_tick > 0) step_plans(now, c, states);
  for (std::size_t i = 0; i < states.size() && i < c.size(); ++i) advance_one(i, now, c, states);
}

void TaskRunner::advance_one(std::size_t i, double now, FleetController& c, const std::vector<AgentState>& states) {
  Robot& r = robot(i);
  if (r.dwell_until >= 0.0) {
    if (now < r.dwell_until) return;
    r.dwell_until = -1.0;
    const Task* task = board_.task_of(i);
    if (!task) return;  // cancelled while it dwelt
    const std::string id = task->id;
    changed(id);
    if (const auto next = board_.stop_done(i, now)) {
      go(i, next->position, true, now, c, states);
    } else {
      ++totals_.completed;
      go_home(i, now, c, states);
      reassign_ = true;
    }
    return;
  }
  if (r.waiting) {
    if (holder_.count({r.target.x(), r.target.y()})) return;
    if (o_.plan_tries_per_tick > 0) {
      go(i, r.target, r.to_stop, now, c, states);
      return;
    }
    r.waiting = false;
    std::string error;
    c.set_goal(i, states[i].position, r.target, &error);
    r.progress_at = now;
  }
  if (r.planning || !r.travelling) return;
  // A stop is a place one robot holds at a time, from hold_stops_from metres away: the
  // next one waits there, out of its way (a crowd round a station kept the robot at it
  // from ever settling, and from leaving).
  if (r.to_stop && !held_.count(i) && (states[i].position - r.target).norm() <= o_.hold_stops_from) {
    const auto [at, free] = holder_.emplace(Place{r.target.x(), r.target.y()}, i);
    if (free) {
      held_[i] = at->first;
    } else {
      r.waiting = true;
      std::string error;
      c.set_goal(i, states[i].position, states[i].position, &error);
      return;
    }
  }
  if (c.arrived(i, states[i])) {
    r.travelling = false;
    if (r.to_stop) {
      const Task* t = board_.task_of(i);
      const TaskStatus* s = t ? board_.status(t->id) : nullptr;
      r.dwell_until = now + (t && s ? t->stops[s->stop].dwell_s : 0.0);
    }
    return;
  }
  const double d = (states[i].position - r.target).norm();
  if (d < r.best - o_.progress_step) {
    r.best = d;
    r.progress_at = now;
    r.reported = false;
    r.replans = 0;
  }
  const double without = now - r.progress_at;
  if (o_.replan_after_s > 0.0 && without >= o_.replan_after_s * static_cast<double>(r.replans + 1) &&
      !c.perturbing(i)) {
    ++r.replans;
    ++totals_.stall_replans;
    replan_past_parked(i, r.target, now, c, states);
  }
  if (without > totals_.longest_without_progress_s) {
    totals_.longest_without_progress_s = without;
    char buf[128];
    std::snprintf(buf, sizeof buf, "%s from %.1f s to %.1f s", c.spec(i).id.c_str(), r.progress_at, now);
    totals_.longest_without_progress = buf;
  }
  if (without > o_.stall_report_s && !r.reported) {
    r.reported = true;
    ++totals_.stall_reports;
    const Task* t = board_.task_of(i);
    stalls_.push_back({c.spec(i).id, r.to_stop && t ? t->id : "", r.progress_at, now, states[i].position, r.target});
    if (t && r.to_stop) changed(t->id);
    if (tracing())
      std::fprintf(stderr, "%.1f s: %s without progress since %.1f s at (%.2f, %.2f), %.3f m/s, to (%.2f, %.2f)%s\n",
                   now, c.spec(i).id.c_str(), r.progress_at, states[i].position.x(), states[i].position.y(),
                   states[i].velocity.norm(), r.target.x(), r.target.y(), c.perturbing(i) ? ", perturbing" : "");
  }
}

/// Stuck for a while (a robot parked at an aisle's mouth on the corner its path hugs, a
/// crowd): a new plan from where it is, round the robots at rest within kParkedRange as
/// if they were walls; failing that, a plain new plan (its own seed).
void TaskRunner::replan_past_parked(std::size_t i, const Vec2& target, double now, FleetController& c,
                                    const std::vector<AgentState>& states) {
  std::vector<std::pair<Vec2, double>> parked;
  for (std::size_t j = 0; j < states.size(); ++j) {
    if (j == i || (states[j].position - states[i].position).norm() > kParkedRange) continue;
    if (states[j].velocity.norm() < kParkedSpeed) parked.push_back({states[j].position, c.spec(j).radius});
  }
  if (o_.plan_tries_per_tick > 0) {
    Robot& r = robot(i);
    r.plan_target = target;
    r.plan_to_stop = r.to_stop;
    r.plan_replan = r.plan_around = true;
    start_plan(i, c.begin_goal_plan_around(i, states[i].position, target, parked), now, c, states);
    return;
  }
  const PlanResult plan = c.plan_goal_around(i, states[i].position, target, parked);
  if (plan.ok()) {
    c.take_goal(i, target, plan);
    return;
  }
  std::string error;
  c.set_goal(i, states[i].position, target, &error);
}

}  // namespace fleet
