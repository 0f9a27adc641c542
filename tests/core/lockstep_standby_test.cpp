// A lockstep coordinator that stands by (Coordinator::set_sending(false)): it runs a
// tick without every agent's state only once the commander has run it
// (Coordinator::follow_lockstep), so it never runs ahead of the robots.
#include <gtest/gtest.h>

#include "fleet/coordination/coordinator.hpp"
#include "fleet/scenario/crowd_scenarios.hpp"

namespace fleet {
namespace {

StateReport at_start(const AgentSpec& a, std::uint64_t tick) {
  StateReport m;
  m.agent_id = a.id;
  m.position = a.start;
  m.tick = tick;
  return m;
}

/// Polls from `from` for `seconds`: whether a tick was asked for, and when.
bool runs_within(Coordinator& core, double& now, double seconds) {
  for (const double end = now + seconds; now < end; now += 0.01)
    if (core.poll(now).run_tick) return true;
  return false;
}

/// Runs tick 0 on both agents' states at rest, then gives only the first agent's state
/// of tick 1: the second is silent.
void tick_zero_then_one_silent(Coordinator& core, const Scenario& s, double& now) {
  for (const AgentSpec& a : s.agents) core.receive_state(at_start(a, 0), now);
  ASSERT_TRUE(runs_within(core, now, 0.1));
  core.begin_tick(now);
  core.end_tick(now);
  core.receive_state(at_start(s.agents[0], 1), now);
}

TEST(LockstepStandby, WaitsForEveryStateUntilTheCommanderHasRunTheTick) {
  const Scenario s = make_crowd(CrowdKind::CircleSwap, 2, AgentSpec{}, 2.0);
  CoordinatorOptions o;
  o.lockstep = true;
  o.lockstep_timeout = 0.3;
  for (const bool standby : {false, true}) {
    Coordinator core(s, o, nullptr);
    core.set_sending(!standby);
    double now = 0.0;
    tick_zero_then_one_silent(core, s, now);
    if (!standby) {
      EXPECT_TRUE(runs_within(core, now, 1.0)) << "a commander holds the silent agent as stale after its timeout";
      EXPECT_EQ(core.begin_tick(now).commands.size(), 1u);
      continue;
    }
    EXPECT_FALSE(runs_within(core, now, 1.0)) << "a standby ran a tick the commander has not";
    core.follow_lockstep(0);
    EXPECT_FALSE(runs_within(core, now, 1.0)) << "the commander ran tick 0, not 1";
    core.follow_lockstep(1);
    EXPECT_TRUE(runs_within(core, now, 0.5)) << "the commander has run tick 1: so does the standby, without the state";
    const CoordinatorTick& t = core.begin_tick(now);
    EXPECT_EQ(t.tick, 1u);
    EXPECT_EQ(t.commands.size(), 1u) << "the silent agent is stale, as for the commander";
  }
}

TEST(LockstepStandby, ThatTakesOverGivesTheRobotsAWholeTimeoutToAnswer) {
  const Scenario s = make_crowd(CrowdKind::CircleSwap, 2, AgentSpec{}, 2.0);
  CoordinatorOptions o;
  o.lockstep = true;
  o.lockstep_timeout = 0.3;
  Coordinator core(s, o, nullptr);
  core.set_sending(false);
  double now = 0.0;
  tick_zero_then_one_silent(core, s, now);
  EXPECT_FALSE(runs_within(core, now, 1.0));
  core.set_sending(true);  // it took over, and resends the commands of tick 0
  EXPECT_FALSE(runs_within(core, now, 0.25)) << "the robots had no time to answer the takeover's commands";
  EXPECT_TRUE(runs_within(core, now, 0.2));
}

}  // namespace
}  // namespace fleet
