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
#include "fleet/lifelong/task_runner.hpp"
#include "fleet/lifelong/task_validation.hpp"
#include "fleet/metrics/percentile.hpp"
#include "fleet/metrics/stopwatch.hpp"
#include "fleet/planning/nominal_planner.hpp"
#include "fleet/random/derive_seed.hpp"
#include "fleet/scenario/scenario_generator.hpp"

namespace fleet {

namespace {
constexpr double kPerimeter = 0.1;  ///< m, the thickness of the walls round the warehouse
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
  // A warehouse has walls round it (they came before the bounds were barrier rows, when a
  // crowd at the stations pushed robots out of the world; kept so that the world, its
  // stations and the figures of docs/results.md stay the same).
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
}  // namespace

std::vector<std::pair<double, Task>> lifelong_tasks(const LifelongWorld& w, double rate, double duration_s,
                                                    std::uint64_t seed, double dwell_s) {
  std::vector<std::pair<double, Task>> out;
  if (!(rate > 0.0)) return out;
  std::mt19937_64 rng(derive_seed(seed, kTaskStream));
  std::exponential_distribution<double> gap(rate);
  std::uniform_int_distribution<std::size_t> pick(0, w.picks.size() - 1), station(0, w.stations.size() - 1);
  for (double t = gap(rng); t < duration_s; t += gap(rng)) {
    Task task;
    task.id = "t" + std::to_string(out.size() + 1);
    task.stops = {{w.picks[pick(rng)], dwell_s}, {w.stations[station(rng)], dwell_s}};
    out.push_back({t, std::move(task)});
  }
  return out;
}

namespace {

FleetControllerOptions with_planner_tries(FleetControllerOptions o) {
  if (o.planner_tries < 2) o.planner_tries = kPlannerTries;
  return o;
}

TaskRunnerOptions runner_options(const LifelongOptions& o) {
  TaskRunnerOptions r;
  r.stall_report_s = o.stall_report_s;
  r.progress_step = o.progress_step;
  r.hold_stops_from = o.hold_stops_from;
  r.replan_after_s = o.replan_after_s;
  r.plan_tries_per_tick = o.plan_tries_per_tick;
  return r;
}

class LifelongRun {
 public:
  LifelongRun(const LifelongWorld& w, const LifelongOptions& o)
      : w_(w), o_(o), walls_(w.scenario.world.wall_map()),
        enclosure_(w.scenario.world.enclosed_wall_map()),
        controller_(w.scenario.world, w.scenario.controller, with_planner_tries(o.controller)),
        runner_(runner_options(o)) {
    for (const AgentSpec& a : w.scenario.agents) {
      std::string error;
      runner_.set_home(controller_.add_agent(a, false, &error), a.start);
      ids_.push_back(a.id);
      states_.push_back({a.start, Vec2::Zero()});
      r_max_ = std::max(r_max_, a.radius);
    }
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
    arrivals_ = lifelong_tasks(w_, o_.arrival_rate, o_.duration_s, o_.task_seed, o_.dwell_s);
    arrivals_.insert(arrivals_.end(), o_.tasks.begin(), o_.tasks.end());
    std::stable_sort(arrivals_.begin(), arrivals_.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
  }

  void accept_arrivals(double now) {
    for (; next_arrival_ < arrivals_.size() && arrivals_[next_arrival_].first <= now; ++next_arrival_) {
      Task& task = arrivals_[next_arrival_].second;
      ++res_.tasks_arrived;
      std::string why = task_problem(task, w_.scenario.world, walls_, r_max_, w_.scenario.controller.planner_margin);
      if (why.empty()) why = runner_.add(std::move(task), now, ids_);
      if (!why.empty()) ++res_.tasks_refused;
    }
  }

  /// Completed tasks' latencies, from the statuses that changed.
  void account_tasks() {
    for (const std::string& id : runner_.take_changed()) {
      const TaskStatus* s = runner_.board().status(id);
      if (!s || s->state != TaskState::Done) continue;
      latencies_.push_back(s->finished_s - s->arrived_s);
      waits_.push_back(s->assigned_s - s->arrived_s);
    }
    for (StallReport& r : runner_.take_stalls()) res_.stalls.push_back(std::move(r));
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
      const double wall = enclosure_.clearance(positions_[i], ri + 1.0) - ri;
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
    runner_.dispatch(now, controller_, states_);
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
    for (std::size_t i = 0; i < states_.size(); ++i) idle_robot_ticks_ += !runner_.busy(i);
    runner_.advance(after, controller_, states_);
    account_tasks();
  }

  void finish(double end) {
    res_.simulated_s = end;
    const TaskRunner::Totals& t = runner_.totals();
    res_.tasks_completed = t.completed;
    res_.tasks_abandoned = t.abandoned;
    res_.stall_replans = t.stall_replans;
    res_.longest_without_progress_s = t.longest_without_progress_s;
    res_.longest_without_progress = t.longest_without_progress;
    for (const TaskStatus& s : runner_.board().list())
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
  WallMap walls_;      ///< the scenario's walls (tasks' stops)
  WallMap enclosure_;  ///< and the world's bounds (the measured verdict)
  FleetController controller_;
  TaskRunner runner_;
  std::vector<std::string> ids_;
  std::vector<AgentState> states_;
  std::vector<std::pair<double, Task>> arrivals_;
  std::size_t next_arrival_ = 0;
  double r_max_ = 0.0;
  LifelongResult res_;
  std::vector<double> latencies_, waits_, filter_ms_, tick_ms_;
  std::uint64_t idle_robot_ticks_ = 0;
  NeighbourGrid grid_;
  std::vector<Vec2> positions_;
  std::vector<std::size_t> near_;
  std::set<std::pair<std::size_t, std::size_t>> overlapping_, overlapping_now_;  ///< pairs overlapping: last tick, this tick
  std::set<std::size_t> wall_overlapping_;
};

}  // namespace

LifelongResult run_lifelong(const LifelongWorld& world, const LifelongOptions& options) {
  if (!(options.duration_s > 0.0)) throw std::invalid_argument("lifelong: duration must be > 0 s");
  if (!(options.arrival_rate >= 0.0)) throw std::invalid_argument("lifelong: arrival rate must be >= 0 per s");
  return LifelongRun(world, options).run();
}

}  // namespace fleet
