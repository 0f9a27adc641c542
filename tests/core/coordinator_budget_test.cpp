// The safety filter's time budget in the real-time coordinator: the robots of a
// component left unsolved get no plan that tick (they keep the one they follow,
// docs/math.md "Time budget"); every other robot is answered as without a budget.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "fleet/coordination/coordinator.hpp"
#include "fleet/scenario/crowd_scenarios.hpp"

namespace fleet {
namespace {

std::uint64_t g_readings = 0;
double counting_clock() { return static_cast<double>(g_readings++) / 1024.0; }

/// Two robots at rest 5 cm apart, driving through each other, and a third far off.
Scenario pair_and_loner() {
  Scenario s = make_crowd(CrowdKind::CircleSwap, 2, AgentSpec{}, 0.225);
  s.world.bounds = {Vec2(-3, -3), Vec2(3, 3)};
  AgentSpec loner = s.agents.front();
  loner.id = "loner";
  loner.start = Vec2(0, 2.5);
  loner.goal = Vec2(2, 2.5);
  s.agents.push_back(loner);
  return s;
}

/// The ids commanded in the first real-time tick, with `budget` (share of the period).
std::set<std::string> first_tick_commands(double budget, std::uint32_t* deferred) {
  const Scenario s = pair_and_loner();
  CoordinatorOptions o;
  o.filter_budget = budget;
  o.controller.filter_clock = counting_clock;
  Coordinator core(s, o, nullptr);
  for (const AgentSpec& a : s.agents) {
    StateReport m;
    m.agent_id = a.id;
    m.position = a.start;
    m.tick = 0;
    EXPECT_EQ(core.receive_state(m, 0.0), Coordinator::Intake::Accepted) << a.id;
  }
  double now = 0.0;
  while (!core.poll(now).run_tick) now += 0.001;
  const CoordinatorTick& t = core.begin_tick(now);
  std::set<std::string> ids;
  for (const AgentCommandOut& c : t.commands) ids.insert(c.agent_id);
  *deferred = t.deferred;
  EXPECT_EQ(t.stats.qp_deferred, budget > 0.0 ? 1 : 0);
  core.end_tick(now);
  return ids;
}

TEST(CoordinatorBudget, TheRobotsOfAComponentLeftUnsolvedGetNoPlanAndTheOthersTheirs) {
  std::uint32_t deferred = 0;
  const std::set<std::string> all = first_tick_commands(0.0, &deferred);
  EXPECT_EQ(all.size(), 3u) << "without a budget every robot is answered";
  EXPECT_EQ(deferred, 0u);
  // Half a reading: the deadline has passed at the first look, so the pair's component
  // is not solved; the loner's nominal needs no solve.
  const std::set<std::string> some = first_tick_commands(0.5 / 1024.0 / 0.05, &deferred);
  EXPECT_EQ(some, std::set<std::string>{"loner"});
  EXPECT_EQ(deferred, 2u);
}

TEST(CoordinatorBudget, LockstepHasNoBudget) {
  const Scenario s = pair_and_loner();
  CoordinatorOptions o;
  o.lockstep = true;
  o.filter_budget = 0.5;
  o.controller.filter_clock = counting_clock;
  Coordinator core(s, o, nullptr);
  const std::uint64_t before = g_readings;
  for (const AgentSpec& a : s.agents) {
    StateReport m;
    m.agent_id = a.id;
    m.position = a.start;
    m.tick = 0;
    core.receive_state(m, 0.0);
  }
  double now = 0.0;
  while (!core.poll(now).run_tick) now += 0.001;
  const CoordinatorTick& t = core.begin_tick(now);
  EXPECT_EQ(t.commands.size(), 3u);
  EXPECT_EQ(t.stats.qp_deferred, 0);
  EXPECT_EQ(g_readings, before) << "a lockstep tick read the budget's clock";
}

}  // namespace
}  // namespace fleet
