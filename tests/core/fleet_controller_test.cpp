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

}  // namespace
}  // namespace fleet
