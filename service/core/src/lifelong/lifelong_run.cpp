#include "fleet/lifelong/lifelong_run.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <map>
#include <set>
#include <stdexcept>

#include "fleet/dynamics/double_integrator.hpp"
#include "fleet/geometry/neighbour_grid.hpp"
#include "fleet/lifelong/dispatcher.hpp"
#include "fleet/lifelong/task_validation.hpp"
#include "fleet/metrics/percentile.hpp"
#include "fleet/metrics/stopwatch.hpp"
#include "fleet/planning/nominal_planner.hpp"
#include "fleet/random/derive_seed.hpp"
#include "fleet/scenario/scenario_generator.hpp"

namespace fleet {

namespace {
constexpr double kPerimeter = 0.1;  ///< m, the thickness of the walls round the warehouse
constexpr double kParkedRange = 3.0;  ///< m: robots at rest this near are planned round after a stall
constexpr double kParkedSpeed = 0.05; ///< m/s: "at rest"
constexpr double kHomeClearOfStops = 1.0;  ///< m between a home and any pick or station
constexpr std::uint64_t kHomeStream = 1ULL << 41;
/// RRT-Connect tries per path: in a generated warehouse a single try often goes round
/// the far end of a shelf row (a 19-20 m trip planned 44.5-61.9 m on 5 of 8 seeds:
/// LifelongWarehouse.TheShortestOfSeveralTries...); about 0.6 ms a try.
constexpr std::uint32_t kPlannerTries = 24;
}  // namespace

/// Homes (where idle robots park) away from every pick and station: a robot parked on
/// a stop kept the robot sent there from reaching it for minutes. The generator's starts
/// that are too near one are drawn again, clear of the walls and of the other homes.
void place_homes(LifelongWorld& w, std::uint64_t seed) {
  const double r = w.scenario.agents.front().radius;
  const double keep_out = r + w.scenario.controller.planner_margin + 0.05;
  const double from_stops = kHomeClearOfStops, from_homes = 2.0 * r + 0.2;
  const WallMap walls = w.scenario.world.wall_map();
  const Aabb& b = w.scenario.world.bounds;
  auto near_any = [](const Vec2& p, const std::vector<Vec2>& points, double d) {
    return std::any_of(points.begin(), points.end(), [&](const Vec2& q) { return (p - q).norm() < d; });
  };
  std::vector<Vec2> homes;
  for (const AgentSpec& a : w.scenario.agents) homes.push_back(a.start);
  std::mt19937_64 rng(derive_seed(seed, kHomeStream));
  std::uniform_real_distribution<double> ux(b.min.x(), b.max.x()), uy(b.min.y(), b.max.y());
  for (std::size_t i = 0; i < homes.size(); ++i) {
    if (!near_any(homes[i], w.picks, from_stops) && !near_any(homes[i], w.stations, from_stops)) continue;
    bool placed = false;
    for (int attempt = 0; attempt < 100000 && !placed; ++attempt) {
      const Vec2 q(ux(rng), uy(rng));
      if (b.inner_clearance(q) < keep_out || walls.clearance(q, keep_out) < keep_out) continue;
      if (near_any(q, w.picks, from_stops) || near_any(q, w.stations, from_stops) || near_any(q, homes, from_homes))
        continue;
      homes[i] = q;
      placed = true;
    }
    if (!placed) throw std::invalid_argument("lifelong warehouse: no room for a home clear of the stops");
  }
  for (std::size_t i = 0; i < homes.size(); ++i) w.scenario.agents[i].start = w.scenario.agents[i].goal = homes[i];
}

LifelongWorld make_lifelong_warehouse(std::size_t agents, std::uint64_t seed, double area_per_agent) {
  GeneratorParams g;
  g.kind = GeneratedKind::Warehouse;
  g.agents = agents;
  g.seed = seed;
  g.area_per_agent = area_per_agent;
  LifelongWorld w;
  w.scenario = generate_scenario(g);
  w.scenario.name = "lifelong_warehouse_" + std::to_string(agents);
  // A warehouse has walls round it: the generator's bounds bind the planner, not the
  // safety filter, and a crowd at the stations pushed robots out of the world.
  const Aabb& world = w.scenario.world.bounds;
  const double t = kPerimeter;
  auto wall = [&](const std::string& name, Vec2 lo, Vec2 hi) {
    w.scenario.world.walls.push_back({name, Polygon({lo, Vec2(hi.x(), lo.y()), hi, Vec2(lo.x(), hi.y())})});
  };
  const std::size_t shelves = w.scenario.world.walls.size();
  // Picks on the shelves' long faces, staggered so that no two face each other across
  // an aisle (two robots dwelling there would leave too little room to pass).
  const double off = 0.45;
  for (std::size_t k = 0; k < shelves; ++k) {
    const Aabb& b = w.scenario.world.walls[k].shape.bounds();
    for (const double y : {1.0, 3.0, 5.0}) w.picks.push_back({b.min.x() - off, b.min.y() + y});
    for (const double y : {2.0, 4.0}) w.picks.push_back({b.max.x() + off, b.min.y() + y});
  }
  wall("perimeter_south", world.min, Vec2(world.max.x(), world.min.y() + t));
  wall("perimeter_north", Vec2(world.min.x(), world.max.y() - t), world.max);
  wall("perimeter_west", world.min, Vec2(world.min.x() + t, world.max.y()));
  wall("perimeter_east", Vec2(world.max.x() - t, world.min.y()), world.max);
  // Stations in the bottom and top cross aisles, one below and one above each aisle.
  const double r = w.scenario.agents.front().radius;
  const double in = t + r + w.scenario.controller.planner_margin + 0.1;
  for (double x = 1.0; x < world.max.x() - 0.5; x += 3.0) {
    w.stations.push_back({x, world.min.y() + in});
    w.stations.push_back({x, world.max.y() - in});
  }
  const WallMap walls = w.scenario.world.wall_map();
  auto bad = [&](const Vec2& p) {
    Task t{"check", {{p, 0.0}}, false, 0, ""};
    return !task_problem(t, w.scenario.world, walls, r, w.scenario.controller.planner_margin).empty();
  };
  w.picks.erase(std::remove_if(w.picks.begin(), w.picks.end(), bad), w.picks.end());
  w.stations.erase(std::remove_if(w.stations.begin(), w.stations.end(), bad), w.stations.end());
  if (w.picks.empty() || w.stations.empty()) throw std::invalid_argument("lifelong warehouse: no room for picks or stations");
  place_homes(w, seed);
  return w;
}

namespace {

constexpr std::uint64_t kTaskStream = 1ULL << 40;

/// What one robot is doing, as the run sees it.
struct Robot {
  Vec2 target{0.0, 0.0};
  bool travelling = false;     ///< has somewhere to go (a stop, or home)
  bool to_stop = false;        ///< that place is its task's stop
  double dwell_until = -1.0;   ///< dwelling at a stop until then (s)
  double best = 0.0;           ///< nearest it came to target, m
  double progress_at = 0.0;    ///< s, when it last came progress_step nearer
  bool reported = false;
  bool waiting = false;        ///< its next stop is another robot's: it stays where it is until freed
  int replans = 0;             ///< new plans for lack of progress, this episode
};

/// A task's stop as a place one robot holds at a time (the key: its position).
using Place = std::pair<double, double>;
Place place_of(const Vec2& p) { return {p.x(), p.y()}; }

FleetControllerOptions with_planner_tries(FleetControllerOptions o) {
  if (o.planner_tries < 2) o.planner_tries = kPlannerTries;
  return o;
}

class LifelongRun {
 public:
  LifelongRun(const LifelongWorld& w, const LifelongOptions& o)
      : w_(w), o_(o), walls_(w.scenario.world.wall_map()),
        controller_(w.scenario.world, w.scenario.controller, with_planner_tries(o.controller)) {
    for (const AgentSpec& a : w.scenario.agents) {
      std::string error;
      controller_.add_agent(a, false, &error);
      ids_.push_back(a.id);
      states_.push_back({a.start, Vec2::Zero()});
      r_max_ = std::max(r_max_, a.radius);
    }
    robots_.resize(states_.size());
    draw_arrivals();
  }

  LifelongResult run() {
    const Stopwatch wall;
    const double dt = w_.scenario.controller.dt;
    const auto ticks = static_cast<std::uint64_t>(o_.duration_s / dt + 0.5);
    for (std::uint64_t k = 0; k < ticks; ++k) step(static_cast<double>(k) * dt, dt);
    finish(static_cast<double>(ticks) * dt);
    res_.wall_s = wall.wall_s();
    return res_;
  }

 private:
  void draw_arrivals() {
    std::mt19937_64 rng(derive_seed(o_.task_seed, kTaskStream));
    std::exponential_distribution<double> gap(o_.arrival_rate > 0.0 ? o_.arrival_rate : 1.0);
    std::uniform_int_distribution<std::size_t> pick(0, w_.picks.size() - 1), station(0, w_.stations.size() - 1);
    for (double t = gap(rng); o_.arrival_rate > 0.0 && t < o_.duration_s; t += gap(rng)) {
      Task task;
      task.id = "t" + std::to_string(arrivals_.size() + 1);
      task.stops = {{w_.picks[pick(rng)], o_.dwell_s}, {w_.stations[station(rng)], o_.dwell_s}};
      arrivals_.push_back({t, std::move(task)});
    }
    arrivals_.insert(arrivals_.end(), o_.tasks.begin(), o_.tasks.end());
    std::stable_sort(arrivals_.begin(), arrivals_.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
  }

  /// Robot i drives to `to`: a stop of its task, or home. It gives up the place it held.
  void go(std::size_t i, const Vec2& to, bool to_stop, double now) {
    Robot& r = robots_[i];
    release(i);
    std::string error;
    if (!controller_.set_goal(i, states_[i].position, to, &error)) {
      if (to_stop) {
        board_.abandon(i, "unreachable from " + ids_[i] + ": " + error, now);
        if (std::getenv("FLEET_LIFELONG_TRACE")) std::fprintf(stderr, "abandoned at %.1f s: %s\n", now, error.c_str());
        ++res_.tasks_abandoned;
        reassign_ = true;
      }
      r.travelling = false;
      return;
    }
    r = Robot{to, true, to_stop, -1.0, (states_[i].position - to).norm(), now, false};
  }

  void release(std::size_t i) {
    const auto h = held_.find(i);
    if (h == held_.end()) return;
    holder_.erase(h->second);
    held_.erase(h);
  }

  void accept_arrivals(double now) {
    for (; next_arrival_ < arrivals_.size() && arrivals_[next_arrival_].first <= now; ++next_arrival_) {
      Task& task = arrivals_[next_arrival_].second;
      ++res_.tasks_arrived;
      std::string why = task_problem(task, w_.scenario.world, walls_, r_max_, w_.scenario.controller.planner_margin);
      if (why.empty()) why = board_.add(std::move(task), now, ids_);
      if (!why.empty()) {
        ++res_.tasks_refused;
        continue;
      }
      reassign_ = true;
    }
  }

  void dispatch(double now) {
    if (!reassign_) return;
    reassign_ = false;
    std::vector<DispatchAgent> agents(states_.size());
    for (std::size_t i = 0; i < agents.size(); ++i)
      agents[i] = {ids_[i], states_[i].position, board_.task_of(i) == nullptr};
    for (const TaskAssignment& a : board_.assign(agents, now)) go(a.agent, a.stop.position, true, now);
  }

  /// After the tick: stops reached, dwells over, progress.
  void advance(std::size_t i, double now) {
    Robot& r = robots_[i];
    if (r.dwell_until >= 0.0) {
      if (now < r.dwell_until) return;
      r.dwell_until = -1.0;
      const Task* task = board_.task_of(i);
      const std::string id = task ? task->id : "";
      if (const auto next = board_.stop_done(i, now)) {
        go(i, next->position, true, now);
      } else {
        ++res_.tasks_completed;
        if (const TaskStatus* s = board_.status(id)) {
          latencies_.push_back(now - s->arrived_s);
          waits_.push_back(s->assigned_s - s->arrived_s);
        }
        go(i, w_.scenario.agents[i].start, false, now);
        reassign_ = true;
      }
      return;
    }
    if (r.waiting) {
      if (holder_.count(place_of(r.target))) return;
      r.waiting = false;
      std::string error;
      controller_.set_goal(i, states_[i].position, r.target, &error);
      r.progress_at = now;
    }
    if (!r.travelling) return;
    // A stop is a place one robot holds at a time, from hold_stops_from metres away: the
    // next one waits there, out of its way (a crowd round a station kept the robot at it
    // from ever settling, and from leaving).
    if (r.to_stop && !held_.count(i) && (states_[i].position - r.target).norm() <= o_.hold_stops_from) {
      const auto [at, free] = holder_.emplace(place_of(r.target), i);
      if (free) {
        held_[i] = at->first;
      } else {
        r.waiting = true;
        std::string error;
        controller_.set_goal(i, states_[i].position, states_[i].position, &error);
        return;
      }
    }
    if (controller_.arrived(i, states_[i])) {
      r.travelling = false;
      if (r.to_stop) {
        const Task* t = board_.task_of(i);
        const TaskStatus* s = t ? board_.status(t->id) : nullptr;
        r.dwell_until = now + (t && s ? t->stops[s->stop].dwell_s : 0.0);
      }
      return;
    }
    const double d = (states_[i].position - r.target).norm();
    if (d < r.best - o_.progress_step) {
      r.best = d;
      r.progress_at = now;
      r.reported = false;
      r.replans = 0;
    }
    const double without = now - r.progress_at;
    if (o_.replan_after_s > 0.0 && without >= o_.replan_after_s * static_cast<double>(r.replans + 1) &&
        !controller_.perturbing(i)) {
      ++r.replans;
      ++res_.stall_replans;
      replan_past_parked(i, r.target);
    }
    if (without > res_.longest_without_progress_s) {
      res_.longest_without_progress_s = without;
      char buf[128];
      std::snprintf(buf, sizeof buf, "%s from %.1f s to %.1f s", ids_[i].c_str(), r.progress_at, now);
      res_.longest_without_progress = buf;
    }
    if (without > o_.stall_report_s && !r.reported) {
      r.reported = true;
      const Task* t = board_.task_of(i);
      res_.stalls.push_back({ids_[i], r.to_stop && t ? t->id : "", r.progress_at, now});
      if (std::getenv("FLEET_LIFELONG_TRACE"))
        std::fprintf(stderr, "%.1f s: %s without progress since %.1f s at (%.2f, %.2f), %.3f m/s, to (%.2f, %.2f)%s\n",
                     now, ids_[i].c_str(), r.progress_at, states_[i].position.x(), states_[i].position.y(),
                     states_[i].velocity.norm(), r.target.x(), r.target.y(), controller_.perturbing(i) ? ", perturbing" : "");
    }
  }

  /// Stuck for a while (a robot parked at an aisle's mouth on the corner its path
  /// hugs, a crowd): a new plan from where it is, round the robots at rest within
  /// kParkedRange as if they were walls; failing that, a plain new plan (its own seed).
  void replan_past_parked(std::size_t i, const Vec2& target) {
    grid_.query(states_[i].position, kParkedRange, i, near_);
    std::vector<std::pair<Vec2, double>> parked;
    for (const std::size_t j : near_)
      if (states_[j].velocity.norm() < kParkedSpeed) parked.push_back({states_[j].position, controller_.spec(j).radius});
    const PlanResult plan = controller_.plan_goal_around(i, states_[i].position, target, parked);
    if (plan.ok()) {
      controller_.take_goal(i, target, plan);
      return;
    }
    std::string error;
    controller_.set_goal(i, states_[i].position, target, &error);
  }

  /// The verdict on the robots' states of this tick.
  void measure() {
    positions_.resize(states_.size());
    for (std::size_t i = 0; i < states_.size(); ++i) positions_[i] = states_[i].position;
    grid_.build(positions_, 2.0 * r_max_ + 0.5);
    std::set<std::pair<std::size_t, std::size_t>>& now_overlapping = overlapping_now_;
    now_overlapping.clear();
    for (std::size_t i = 0; i < states_.size(); ++i) {
      const double ri = w_.scenario.agents[i].radius;
      grid_.query(positions_[i], 2.0 * r_max_ + 0.5, i, near_);
      for (const std::size_t j : near_) {
        if (j < i) continue;
        const double gap = (positions_[i] - positions_[j]).norm() - ri - w_.scenario.agents[j].radius;
        res_.min_separation = std::min(res_.min_separation, gap);
        if (gap < -1e-6) {
          now_overlapping.insert({i, j});
          if (!overlapping_.count({i, j})) ++res_.collisions;
        }
      }
      const double wall = walls_.clearance(positions_[i], ri + 1.0) - ri;
      res_.min_wall_clearance = std::min(res_.min_wall_clearance, wall);
      const bool touching = wall < -1e-6;
      if (touching && !wall_overlapping_.count(i)) ++res_.wall_collisions;
      if (touching) {
        wall_overlapping_.insert(i);
      } else {
        wall_overlapping_.erase(i);
      }
    }
    overlapping_.swap(now_overlapping);
  }

  void step(double now, double dt) {
    accept_arrivals(now);
    dispatch(now);
    const Stopwatch tick_clock;
    const FleetTick& t = controller_.tick(now, states_);
    tick_ms_.push_back(1e3 * tick_clock.cpu_s());
    filter_ms_.push_back(1e3 * t.stats.filter_cpu_s);
    res_.largest_component = std::max(res_.largest_component, t.stats.largest_component);
    res_.deadlocks += static_cast<std::uint64_t>(t.deadlocks);
    res_.perturbations += t.new_pseudo_goals.size();
    for (std::size_t i = 0; i < states_.size(); ++i) {
      const AgentSpec& spec = controller_.spec(i);
      const Vec2 u = within_limits(states_[i].velocity, t.agents[i].u, spec.max_accel, spec.max_speed, dt);
      states_[i] = integrate(states_[i], u, dt);
    }
    ++res_.ticks;
    const double after = now + dt;
    measure();
    for (std::size_t i = 0; i < states_.size(); ++i) {
      if (board_.task_of(i) == nullptr) idle_robot_ticks_ += 1;
      advance(i, after);
    }
  }

  void finish(double end) {
    res_.simulated_s = end;
    for (const TaskStatus& s : board_.list())
      res_.tasks_open += s.state == TaskState::Queued || s.state == TaskState::Active;
    res_.throughput_per_hour = end > 0.0 ? 3600.0 * static_cast<double>(res_.tasks_completed) / end : 0.0;
    if (!latencies_.empty()) {
      res_.latency_median = percentile(latencies_, 0.5);
      res_.latency_p95 = percentile(latencies_, 0.95);
      res_.latency_max = percentile(latencies_, 1.0);
      res_.wait_median = percentile(waits_, 0.5);
    }
    const double robot_ticks = static_cast<double>(res_.ticks) * static_cast<double>(states_.size());
    res_.idle_share = robot_ticks > 0.0 ? static_cast<double>(idle_robot_ticks_) / robot_ticks : 0.0;
    res_.filter_ms_median = percentile(filter_ms_, 0.5);
    res_.filter_ms_p99 = percentile(filter_ms_, 0.99);
    res_.filter_ms_max = percentile(filter_ms_, 1.0);
    res_.tick_ms_median = percentile(tick_ms_, 0.5);
    res_.tick_ms_p99 = percentile(tick_ms_, 0.99);
  }

  const LifelongWorld& w_;
  LifelongOptions o_;
  WallMap walls_;
  FleetController controller_;
  Dispatcher board_;
  std::vector<std::string> ids_;
  std::vector<AgentState> states_;
  std::vector<Robot> robots_;
  std::vector<std::pair<double, Task>> arrivals_;
  std::size_t next_arrival_ = 0;
  bool reassign_ = false;
  double r_max_ = 0.0;
  LifelongResult res_;
  std::vector<double> latencies_, waits_, filter_ms_, tick_ms_;
  std::uint64_t idle_robot_ticks_ = 0;
  NeighbourGrid grid_;
  std::vector<Vec2> positions_;
  std::vector<std::size_t> near_;
  std::set<std::pair<std::size_t, std::size_t>> overlapping_, overlapping_now_;  ///< pairs overlapping: last tick, this tick
  std::set<std::size_t> wall_overlapping_;
  std::map<Place, std::size_t> holder_;  ///< place -> the robot driving to it or at it
  std::map<std::size_t, Place> held_;    ///< robot -> the place it holds
};

}  // namespace

LifelongResult run_lifelong(const LifelongWorld& world, const LifelongOptions& options) {
  if (!(options.duration_s > 0.0)) throw std::invalid_argument("lifelong: duration must be > 0 s");
  if (!(options.arrival_rate >= 0.0)) throw std::invalid_argument("lifelong: arrival rate must be >= 0 per s");
  return LifelongRun(world, options).run();
}

}  // namespace fleet
