#include "fleet/control/fleet_controller.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace fleet {
namespace {

// Agent 1 stands on agent 0's straight line to its goal, in an open room.
struct BlockedLine {
  WorldSpec world{Aabb{{-4.0, -4.0}, {4.0, 4.0}}, {}};
  ControllerParams params;
  FleetController c{world, params, FleetControllerOptions{}};
  std::vector<AgentState> states{{{-2.0, 0.0}, Vec2::Zero()}, {{0.0, 0.0}, Vec2::Zero()}};
  BlockedLine() {
    std::string error;
    c.add_agent(AgentSpec{"a", {-2.0, 0.0}, {2.0, 0.0}}, true, &error);
    c.add_agent(AgentSpec{"b", {0.0, 0.0}, {0.0, 3.0}}, true, &error);
  }
};

TEST(FleetController, AnAbsentAgentIsNotPlannedAroundButADeadOneIs) {
  BlockedLine f;
  f.c.set_obstacle(1, true, /*plan_around=*/false);  // not shown up yet
  f.c.tick(0.0, f.states);
  EXPECT_EQ(f.c.path(0).size(), 2u) << "the straight line, through b's start";
  f.c.set_obstacle(1, true);  // gone: the others' paths avoid it
  f.c.tick(f.params.dt, f.states);
  const std::vector<Vec2>& around = f.c.path(0);
  ASSERT_GT(around.size(), 2u);
  for (const Vec2& w : around) EXPECT_GT((w - f.states[1].position).norm(), 0.2) << w.transpose();
}


// A goal the controller refuses (outside the world) leaves no trace: later replans
// draw the same random streams, so the run stays the one without that request
// (a lockstep run over DDS must stay the in-process simulator's whatever operators send).
TEST(FleetController, ARefusedGoalChangesNothingLater) {
  BlockedLine plain, refused;
  std::string error;
  EXPECT_FALSE(refused.c.set_goal(0, refused.states[0].position, Vec2(9.0, 9.0), &error));
  EXPECT_FALSE(error.empty());
  for (BlockedLine* f : {&plain, &refused}) {
    f->c.set_obstacle(1, true);  // b is gone: a replans around it
    f->c.tick(0.0, f->states);
  }
  ASSERT_GT(plain.c.path(0).size(), 2u);
  EXPECT_EQ(plain.c.path(0), refused.c.path(0));
  EXPECT_EQ(plain.c.spec(0).goal, refused.c.spec(0).goal);
}

TEST(FleetController, AnUnheardAgentIsADiscWhereItCanBeAndShrinksBackWhenHeard) {
  // a drives at 0.5 m/s straight at b, 0.75 m away (centres). Bodies of 0.2 m leave
  // 0.35 m, more than its 0.125 m braking distance; b held 0.3 m wider leaves 0.05 m.
  auto a_command = [](double reach) {
    BlockedLine f;
    f.c.set_obstacle(1, true, /*plan_around=*/false);
    f.c.set_obstacle_reach(1, reach);
    f.states[0] = {{-0.75, 0.0}, {0.5, 0.0}};
    const Vec2 u = f.c.tick(0.0, f.states).agents[0].u;
    EXPECT_DOUBLE_EQ(f.c.last_barrier_agents()[1].radius, 0.2 + reach);
    EXPECT_DOUBLE_EQ(f.c.last_barrier_agents()[1].max_accel, 0.0) << "an obstacle takes no share of braking";
    return u;
  };
  const double plain = a_command(0.0).x(), wide = a_command(0.3).x();
  EXPECT_LT(wide, plain - 0.3) << "brakes harder for where b can be";
  EXPECT_LT(wide, -0.99) << "at full authority: 0.05 m left against 0.125 m to stop";
  BlockedLine f;
  f.c.set_obstacle(1, true, false);
  f.c.set_obstacle_reach(1, 0.3);
  f.c.set_obstacle(1, false);  // heard again
  f.c.tick(0.0, f.states);
  EXPECT_GT(f.c.last_barrier_agents()[1].max_accel, 0.0);
  EXPECT_LT(f.c.last_barrier_agents()[1].radius, 0.5) << "the reach is gone with the obstacle";
}


// A state that is not finite says nothing about the agent: it gets no command (u = 0,
// the braking flag) and the others keep being served as if it were not there
// (tests/fuzz/regressions/controller/nan_velocity gave a NaN command).
TEST(FleetController, ANonFiniteStateGetsNoCommandAndHarmsNoOne) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const auto kind : {ControllerKind::Sbc, ControllerKind::Spgp, ControllerKind::Orca, ControllerKind::NhTtc}) {
    BlockedLine f;
    FleetControllerOptions options;
    options.controller = kind;
    FleetController c{f.world, f.params, options};
    std::string error;
    c.add_agent(AgentSpec{"a", {-2.0, 0.0}, {2.0, 0.0}}, true, &error);
    c.add_agent(AgentSpec{"b", {0.0, 2.0}, {0.0, -2.0}}, true, &error);
    const FleetTick& clean = c.tick(0.0, {{{-2.0, 0.0}, Vec2::Zero()}, {{0.0, 2.0}, Vec2::Zero()}});
    const Vec2 u_a = clean.agents[0].u;
    const FleetTick& t = c.tick(0.0, {{{-2.0, 0.0}, Vec2::Zero()}, {{0.0, 2.0}, {nan, 0.0}}});
    EXPECT_EQ(t.agents[1].u, Vec2::Zero()) << to_string(kind);
    EXPECT_TRUE(t.agents[1].fallback);
    EXPECT_EQ(t.agents[1].mode, AgentMode::Braking);
    EXPECT_TRUE(is_finite(t.agents[0].u)) << to_string(kind);
    EXPECT_FALSE(t.agents[0].fallback);
    if (kind == ControllerKind::Sbc || kind == ControllerKind::Spgp) {  // no barrier row binds a at 2.8 m
      EXPECT_NEAR((t.agents[0].u - u_a).norm(), 0.0, 1e-9) << "b did not constrain a before either";
    }
  }
}

// A far agent (a first state 1e300 m away joins the daemon where it was seen) neither
// crashes the tick nor stops the others.
TEST(FleetController, AFarAgentIsHarmless) {
  BlockedLine f;
  f.states[1] = {{1e300, -1e300}, Vec2::Zero()};
  for (const bool obstacle : {false, true}) {
    f.c.set_obstacle(1, obstacle);
    const FleetTick& t = f.c.tick(0.0, f.states);
    EXPECT_TRUE(is_finite(t.agents[0].u));
    EXPECT_GT(t.agents[0].u.x(), 0.5) << "a drives on towards its goal";
  }
}

// Braking an agent whose velocity is near the largest double: gain * v overflows to
// inf, and inf * (alpha / inf) was NaN (tests/fuzz/regressions/controller/).
TEST(ClampNorm, HugeAndInfiniteVectorsKeepTheirDirection) {
  const double big = std::numeric_limits<double>::max(), inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(clamp_norm(Vec2(0.3, -0.4), 1.0), Vec2(0.3, -0.4));
  EXPECT_TRUE(clamp_norm(Vec2(3.0, -4.0), 1.0).isApprox(Vec2(0.6, -0.8)));
  EXPECT_TRUE(clamp_norm(Vec2(big, -big), 2.0).isApprox(Vec2(std::sqrt(2.0), -std::sqrt(2.0))));
  EXPECT_TRUE(clamp_norm(Vec2(1.0, -inf), 2.0).isApprox(Vec2(0.0, -2.0)));
  EXPECT_TRUE(clamp_norm(Vec2(inf, inf), 1.0).isApprox(Vec2(1.0, 1.0) / std::sqrt(2.0)));
  EXPECT_EQ(clamp_norm(Vec2(std::nan(""), 1.0), 1.0), Vec2::Zero());
}


// A standby's controller (issue 22): SPGP fires no perturbation of its own; it takes the
// commander's, and drops one the commander ended. Two agents head-on deadlock; the
// follower sees the same states as the commander and follows its pseudo-goals.
TEST(FleetController, AFollowerPerturbsOnlyAsTheCommanderDoes) {
  const WorldSpec world{Aabb{{-4.0, -4.0}, {4.0, 4.0}}, {}};
  const ControllerParams params;
  FleetController commander{world, params, FleetControllerOptions{}};
  FleetController follower{world, params, FleetControllerOptions{}};
  std::string error;
  for (FleetController* c : {&commander, &follower}) {
    c->add_agent(AgentSpec{"a", {-1.0, 0.0}, {1.0, 0.0}}, true, &error);
    c->add_agent(AgentSpec{"b", {1.0, 0.0}, {-1.0, 0.0}}, true, &error);
  }
  follower.set_follower(true);
  std::vector<AgentState> states{{{-1.0, 0.0}, Vec2::Zero()}, {{1.0, 0.0}, Vec2::Zero()}};
  bool perturbed = false, ended = false;
  for (int k = 0; k < 2000 && !ended; ++k) {
    const double now = k * params.dt;
    const FleetTick& t = commander.tick(now, states);
    follower.tick(now, states);
    for (std::size_t i = 0; i < 2; ++i) {
      if (!perturbed) {
        EXPECT_FALSE(follower.perturbing(i)) << "tick " << k << ": the follower perturbed on its own";
      }
      follower.follow_perturbation(i, commander.perturbing(i), commander.pseudo_goal(i), now, states[i].position);
      EXPECT_EQ(follower.perturbing(i), commander.perturbing(i)) << "tick " << k;
      if (commander.perturbing(i)) {
        EXPECT_EQ(follower.pseudo_goal(i), commander.pseudo_goal(i)) << "tick " << k;
      }
      ended |= perturbed && !commander.perturbing(0) && !commander.perturbing(1);
      perturbed |= commander.perturbing(i);
    }
    for (std::size_t i = 0; i < 2; ++i) {  // the commander's commands drive both
      states[i].position += params.dt * states[i].velocity + 0.5 * params.dt * params.dt * t.agents[i].u;
      states[i].velocity += params.dt * t.agents[i].u;
    }
  }
  EXPECT_TRUE(perturbed) << "the head-on pair never deadlocked: nothing was followed";
  EXPECT_TRUE(ended) << "the commander's perturbation never ended";
}

}  // namespace
}  // namespace fleet
