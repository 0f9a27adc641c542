#include "fleet/control/fleet_controller.hpp"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace fleet
