// Issue 23: tasks, the dispatcher's rule, and lifelong runs in process.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "fleet/lifelong/dispatcher.hpp"
#include "fleet/lifelong/lifelong_run.hpp"
#include "fleet/lifelong/task_validation.hpp"

namespace fleet {
namespace {

Task task(const std::string& id, std::vector<Vec2> stops, int priority = 0, const std::string& agent = "") {
  Task t;
  t.id = id;
  for (const Vec2& p : stops) t.stops.push_back({p, 1.0});
  t.priority = priority;
  t.agent = agent;
  return t;
}

const std::vector<std::string> kIds{"a", "b", "c"};

std::vector<DispatchAgent> agents_at(std::vector<Vec2> where) {
  std::vector<DispatchAgent> out;
  for (std::size_t i = 0; i < where.size(); ++i) out.push_back({kIds[i], where[i], true});
  return out;
}

TEST(Dispatcher, GivesATaskToTheNearestFreeAgent) {
  Dispatcher d;
  ASSERT_EQ(d.add(task("t1", {{9, 0}}), 0.0, kIds), "");
  const auto a = d.assign(agents_at({{0, 0}, {10, 0}, {5, 0}}), 1.0);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].agent, 1u);
  EXPECT_EQ(d.status("t1")->state, TaskState::Active);
  EXPECT_EQ(d.status("t1")->agent, "b");
  EXPECT_DOUBLE_EQ(d.status("t1")->assigned_s, 1.0);
  // b is busy now: the next task goes to the nearest of the others.
  ASSERT_EQ(d.add(task("t2", {{9, 0}}), 2.0, kIds), "");
  const auto b = d.assign(agents_at({{0, 0}, {10, 0}, {5, 0}}), 2.0);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(b[0].agent, 2u);
}

TEST(Dispatcher, TakesHigherPriorityFirstThenOrderOfAcceptance) {
  Dispatcher d;
  ASSERT_EQ(d.add(task("low", {{0, 0}}, 0), 0.0, kIds), "");
  ASSERT_EQ(d.add(task("high", {{0, 0}}, 5), 1.0, kIds), "");
  ASSERT_EQ(d.add(task("low2", {{0, 0}}, 0), 2.0, kIds), "");
  const auto a = d.assign(agents_at({{1, 0}}), 3.0);  // one agent: the high one
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].task, "high");
  EXPECT_EQ(d.queued(), 2u);
  d.stop_done(0, 4.0);
  const auto b = d.assign(agents_at({{1, 0}}), 4.0);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(b[0].task, "low");
}

TEST(Dispatcher, ATaskForANamedAgentWaitsForItWithoutHoldingUpTheOthers) {
  Dispatcher d;
  ASSERT_EQ(d.add(task("for_a", {{0, 0}}, 9, "a"), 0.0, kIds), "");
  ASSERT_EQ(d.add(task("any", {{0, 0}}), 0.0, kIds), "");
  std::vector<DispatchAgent> agents = agents_at({{0, 0}, {3, 0}});
  agents[0].free = false;  // a is busy elsewhere
  const auto a = d.assign(agents, 1.0);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].task, "any");
  EXPECT_EQ(a[0].agent, 1u);
  EXPECT_EQ(d.status("for_a")->state, TaskState::Queued);
  agents[0].free = true;
  const auto b = d.assign(agents, 2.0);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(b[0].task, "for_a");
  EXPECT_EQ(b[0].agent, 0u);
}

TEST(Dispatcher, RefusesWithTheReasonAndChangesNothing) {
  Dispatcher d;
  ASSERT_EQ(d.add(task("t1", {{0, 0}}), 0.0, kIds), "");
  EXPECT_NE(d.add(task("t1", {{1, 1}}), 0.0, kIds).find("exists already"), std::string::npos);
  EXPECT_NE(d.add(task("", {{1, 1}}), 0.0, kIds).find("needs an id"), std::string::npos);
  EXPECT_NE(d.add(task("t2", {}), 0.0, kIds).find("no stops"), std::string::npos);
  EXPECT_NE(d.add(task("t3", {{1, 1}}, 0, "zed"), 0.0, kIds).find("agent 'zed'"), std::string::npos);
  EXPECT_EQ(d.list().size(), 1u);
  EXPECT_EQ(d.list()[0].stop, 0u);
  EXPECT_NE(d.cancel("nope", 0.0).find("no task 'nope'"), std::string::npos);
}

TEST(Dispatcher, GoesThroughTheStopsAndAPatrolRepeatsUntilCancelled) {
  Dispatcher d;
  ASSERT_EQ(d.add(task("route", {{1, 0}, {2, 0}}), 0.0, kIds), "");
  Task patrol = task("patrol", {{5, 5}, {6, 6}});
  patrol.repeat = true;
  ASSERT_EQ(d.add(patrol, 0.0, kIds), "");
  ASSERT_EQ(d.assign(agents_at({{0, 0}, {5, 5}}), 0.0).size(), 2u);
  const auto next = d.stop_done(0, 1.0);
  ASSERT_TRUE(next);
  EXPECT_EQ(next->position, Vec2(2, 0));
  EXPECT_FALSE(d.stop_done(0, 2.0));  // the last stop: done, the agent free
  EXPECT_EQ(d.status("route")->state, TaskState::Done);
  EXPECT_EQ(d.task_of(0), nullptr);
  for (int k = 0; k < 5; ++k) ASSERT_TRUE(d.stop_done(1, 3.0 + k));
  EXPECT_EQ(d.status("patrol")->laps, 2u);
  EXPECT_EQ(d.status("patrol")->stop, 1u);
  EXPECT_EQ(d.cancel("patrol", 9.0), "");
  EXPECT_EQ(d.status("patrol")->state, TaskState::Cancelled);
  EXPECT_EQ(d.task_of(1), nullptr);
  EXPECT_NE(d.cancel("patrol", 9.0).find("already ended"), std::string::npos);
}

TEST(TaskValidation, NamesTheStopThatIsOutsideTheWorldInsideAWallOrNotFinite) {
  const LifelongWorld w = make_lifelong_warehouse(20, 1);
  const WallMap walls = w.scenario.world.wall_map();
  auto problem = [&](Vec2 p, double dwell = 1.0) {
    Task t = task("t", {w.picks.front(), p});
    t.stops[1].dwell_s = dwell;
    return task_problem(t, w.scenario.world, walls, 0.2, 0.05);
  };
  EXPECT_EQ(problem(w.stations.front()), "");
  const Aabb shelf = w.scenario.world.walls.front().shape.bounds();
  const Vec2 inside = shelf.min + 0.5 * shelf.size();
  EXPECT_NE(problem(inside).find("stop 2: "), std::string::npos);
  EXPECT_NE(problem(inside).find("inside or against a wall"), std::string::npos);
  EXPECT_NE(problem({-5, 3}).find("outside the world"), std::string::npos);
  EXPECT_NE(problem({std::nan(""), 3}).find("not finite"), std::string::npos);
  EXPECT_NE(problem(w.stations.front(), -1.0).find("dwell"), std::string::npos);
  EXPECT_NE(problem(w.stations.front(), std::numeric_limits<double>::infinity()).find("dwell"), std::string::npos);
}

TEST(LifelongWarehouse, HasValidPicksAndStationsInsideItsWalls) {
  const LifelongWorld w = make_lifelong_warehouse(50, 3);
  const WallMap walls = w.scenario.world.wall_map();
  EXPECT_GT(w.picks.size(), 50u);
  EXPECT_GE(w.stations.size(), 4u);
  for (const Vec2& p : w.picks) EXPECT_EQ(task_problem(task("t", {p}), w.scenario.world, walls, 0.2, 0.05), "");
  for (const Vec2& p : w.stations) EXPECT_EQ(task_problem(task("t", {p}), w.scenario.world, walls, 0.2, 0.05), "");
  // Homes (where idle robots park) keep 1 m from every stop: a robot parked on a pick
  // kept the one sent there from reaching it for minutes.
  for (const AgentSpec& a : w.scenario.agents) {
    EXPECT_EQ(a.start, a.goal);
    for (const Vec2& p : w.picks) EXPECT_GE((a.start - p).norm(), 1.0) << a.id;
    for (const Vec2& p : w.stations) EXPECT_GE((a.start - p).norm(), 1.0) << a.id;
  }
  // Enclosed: a point just inside the bounds' edge is against the perimeter wall.
  EXPECT_LT(walls.clearance(w.scenario.world.bounds.min + Vec2(0.05, 5.0), 1.0), 0.0);
}

LifelongOptions quick(double minutes, double rate) {
  LifelongOptions o;
  o.duration_s = 60.0 * minutes;
  o.arrival_rate = rate;
  return o;
}

TEST(LifelongRun, KeepsAFleetWorkingWithoutACollisionOrALongStall) {
  const LifelongWorld w = make_lifelong_warehouse(20, 1);
  const LifelongResult r = run_lifelong(w, quick(5.0, 0.05));
  EXPECT_GE(r.tasks_arrived, 10u);
  EXPECT_GE(r.tasks_completed, r.tasks_arrived - 5);
  EXPECT_EQ(r.tasks_refused + r.tasks_abandoned, 0u);
  EXPECT_EQ(r.collisions, 0u) << r.min_separation;
  EXPECT_EQ(r.wall_collisions, 0u) << r.min_wall_clearance;
  EXPECT_LT(r.longest_without_progress_s, 120.0) << r.longest_without_progress;
  EXPECT_GT(r.latency_median, 0.0);
  EXPECT_LE(r.latency_median, r.latency_p95);
  EXPECT_LE(r.latency_p95, r.latency_max);
  EXPECT_NEAR(r.throughput_per_hour, 12.0 * static_cast<double>(r.tasks_completed), 1e-9);
  EXPECT_GT(r.idle_share, 0.0);
  EXPECT_LT(r.idle_share, 1.0);
}

TEST(LifelongRun, IsDeterministic) {
  const LifelongWorld w = make_lifelong_warehouse(20, 2);
  const LifelongResult a = run_lifelong(w, quick(2.0, 0.1));
  const LifelongResult b = run_lifelong(w, quick(2.0, 0.1));
  EXPECT_EQ(a.tasks_completed, b.tasks_completed);
  EXPECT_EQ(a.latency_max, b.latency_max);
  EXPECT_EQ(a.min_separation, b.min_separation);
  EXPECT_EQ(a.perturbations, b.perturbations);
  EXPECT_EQ(a.longest_without_progress, b.longest_without_progress);
}

// Twelve robots sent to one station at once: it is a place one holds at a time, and the
// others wait for it 2 m away; with stops not held, a crowd round the station keeps the
// robot at it from settling (and from leaving) for minutes.
TEST(LifelongRun, RobotsSentToOneStationTakeTurns) {
  const LifelongWorld w = make_lifelong_warehouse(12, 1);
  LifelongOptions o = quick(4.0, 0.0);
  for (int k = 0; k < 12; ++k) o.tasks.push_back({0.0, task("s" + std::to_string(k), {w.stations.front()})});
  const LifelongResult r = run_lifelong(w, o);
  std::printf("%llu of 12 done, latency max %.1f s, longest without progress %.1f s (%s)\n",
              static_cast<unsigned long long>(r.tasks_completed), r.latency_max, r.longest_without_progress_s,
              r.longest_without_progress.c_str());
  EXPECT_EQ(r.tasks_completed, 12u);
  EXPECT_EQ(r.collisions, 0u);
  EXPECT_LT(r.longest_without_progress_s, 60.0) << r.longest_without_progress;
  o.hold_stops_from = 0.0;  // the crowd it replaced
  const LifelongResult crowd = run_lifelong(w, o);
  std::printf("stops not held: %llu of 12 done, longest without progress %.1f s (%s)\n",
              static_cast<unsigned long long>(crowd.tasks_completed), crowd.longest_without_progress_s,
              crowd.longest_without_progress.c_str());
  EXPECT_LT(crowd.tasks_completed, 12u);
}

TEST(LifelongRun, RefusesAGivenTaskWithAStopInAShelfAndServesTheRest) {
  const LifelongWorld w = make_lifelong_warehouse(6, 1);
  LifelongOptions o = quick(2.0, 0.0);
  o.tasks.push_back({1.0, task("bad", {w.scenario.world.walls.front().shape.bounds().min + 0.5 * w.scenario.world.walls.front().shape.bounds().size()})});
  o.tasks.push_back({1.0, task("good", {w.picks.front(), w.stations.front()})});
  const LifelongResult r = run_lifelong(w, o);
  EXPECT_EQ(r.tasks_refused, 1u);
  EXPECT_EQ(r.tasks_completed, 1u);
}

TEST(LifelongRun, RunsOrcaInTheSameHarness) {
  const LifelongWorld w = make_lifelong_warehouse(20, 1);
  LifelongOptions o = quick(2.0, 0.05);
  o.controller.controller = ControllerKind::Orca;
  const LifelongResult r = run_lifelong(w, o);
  EXPECT_GT(r.tasks_arrived, 0u);
  EXPECT_EQ(r.ticks, 2400u);
}

}  // namespace
}  // namespace fleet

namespace fleet {
namespace {

// A robot parked in a corridor's only lane: planned past it as if it were a wall.
TEST(FleetControllerPlanning, PlansAroundGivenDiscsForOneQuery) {
  WorldSpec world;
  world.bounds = {Vec2(0, 0), Vec2(10, 4)};
  world.walls.push_back({"island", Polygon({Vec2(3, 1), Vec2(7, 1), Vec2(7, 3), Vec2(3, 3)})});
  ControllerParams params;
  FleetController c(world, params, {});
  AgentSpec a;
  a.id = "a";
  a.start = {1, 2};
  a.goal = {9, 2};
  c.add_agent(a, false, nullptr);
  auto longest_y = [](const std::vector<Vec2>& path) {
    double y = 2.0;
    for (const Vec2& p : path) y = std::abs(p.y() - 2.0) > std::abs(y - 2.0) ? p.y() : y;
    return y;
  };
  const PlanResult free = c.plan_goal_around(0, a.start, a.goal, {});
  ASSERT_TRUE(free.ok());
  const bool went_below = longest_y(free.waypoints) < 2.0;
  // Block the side it took: the plan takes the other.
  const Vec2 block(5.0, went_below ? 0.5 : 3.5);
  const PlanResult around = c.plan_goal_around(0, a.start, a.goal, {{block, 0.45}});
  ASSERT_TRUE(around.ok()) << around.message;
  EXPECT_EQ(longest_y(around.waypoints) < 2.0, !went_below);
  // Nothing changed for the agent: a query, not a goal.
  EXPECT_FALSE(c.has_goal(0));
}

}  // namespace
}  // namespace fleet

#include "fleet/planning/nominal_planner.hpp"

namespace fleet {
namespace {

double length(const std::vector<Vec2>& path) {
  double l = 0.0;
  for (std::size_t k = 1; k < path.size(); ++k) l += (path[k] - path[k - 1]).norm();
  return l;
}

// One RRT-Connect try in a warehouse often goes round the far end of a shelf row: from a
// pick to a station 19-20 m away by the short way, single tries planned 44.5-61.9 m on 5
// of 8 seeds. The shortest of 24 (the lifelong runs' setting) finds the short way on every
// seed here.
TEST(LifelongWarehouse, TheShortestOfSeveralTriesGoesTheShortWayRoundTheShelves) {
  const LifelongWorld w = make_lifelong_warehouse(200, 1);
  const WallMap walls = w.scenario.world.wall_map();
  PlannerOptions one{0.05, 1.0}, many{0.05, 1.0};
  many.tries = 24;
  const NominalPlanner single(walls, w.scenario.world.bounds, one), shortest(walls, w.scenario.world.bounds, many);
  const Vec2 from(10.55, 14.0), to(19.0, 0.45);
  int long_ways = 0;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const PlanResult a = single.plan(from, to, 0.2, seed), b = shortest.plan(from, to, 0.2, seed);
    ASSERT_TRUE(a.ok() && b.ok());
    long_ways += length(a.waypoints) > 30.0;
    std::printf("seed %llu: one try %.1f m, the shortest of 24 %.1f m\n", static_cast<unsigned long long>(seed),
                length(a.waypoints), length(b.waypoints));
    EXPECT_LT(length(b.waypoints), 22.0) << "seed " << seed;
    EXPECT_LE(length(b.waypoints), length(a.waypoints) + 1e-9) << "seed " << seed;
  }
  EXPECT_GT(long_ways, 0) << "no single try went the long way: the query shows nothing";
}

// Real time plans a path a few tries per tick (TaskRunnerOptions::plan_tries_per_tick):
// the tries in steps give the very path the whole plan gives.
TEST(PlanSteps, TriesInStepsGiveTheSamePathAsTheWholePlan) {
  const LifelongWorld w = make_lifelong_warehouse(200, 1);
  const WallMap walls = w.scenario.world.wall_map();
  PlannerOptions o{0.05, 1.0};
  o.tries = 24;
  const NominalPlanner planner(walls, w.scenario.world.bounds, o);
  const Vec2 from(10.55, 14.0), to(19.0, 0.45);
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const PlanResult whole = planner.plan(from, to, 0.2, seed);
    PlanSteps steps = planner.begin_plan(from, to, 0.2, seed);
    ASSERT_EQ(steps.tries, 24u) << "the straight line is blocked: it must sample";
    int calls = 0;
    while (!steps.done()) {
      planner.step_plan(steps, 5);
      ++calls;
    }
    EXPECT_EQ(calls, 5) << "24 tries, 5 a step";
    ASSERT_TRUE(whole.ok() && steps.result.ok());
    EXPECT_EQ(steps.result.waypoints, whole.waypoints) << "seed " << seed;
  }
  // The straight line needs no step; an unreachable goal ends at the first try.
  EXPECT_TRUE(planner.begin_plan(Vec2(1.0, 0.5), Vec2(1.0, 1.5), 0.2, 1).done());
  const Aabb& shelf = w.scenario.world.walls[0].shape.bounds();
  EXPECT_EQ(planner.begin_plan(from, 0.5 * (shelf.min + shelf.max), 0.2, 1).result.status, PlanStatus::GoalInvalid);
}

TEST(LifelongRun, PlansSpreadOverTicksStillDoTheWork) {
  const LifelongWorld w = make_lifelong_warehouse(20, 1);
  LifelongOptions whole = quick(3.0, 0.05), steps = whole;
  steps.plan_tries_per_tick = 6;
  const LifelongResult a = run_lifelong(w, whole), b = run_lifelong(w, steps);
  std::printf("whole plans: %llu of %llu done, latency median %.1f s; 6 tries a tick: %llu done, %.1f s\n",
              static_cast<unsigned long long>(a.tasks_completed), static_cast<unsigned long long>(a.tasks_arrived),
              a.latency_median, static_cast<unsigned long long>(b.tasks_completed), b.latency_median);
  EXPECT_EQ(b.collisions + b.wall_collisions, 0u);
  EXPECT_EQ(b.tasks_abandoned, 0u);
  EXPECT_GE(b.tasks_completed + 1, a.tasks_completed) << "planning in steps lost tasks";
  EXPECT_LT(b.longest_without_progress_s, 120.0);
}

}  // namespace
}  // namespace fleet
