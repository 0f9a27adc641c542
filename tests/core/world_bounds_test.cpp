// The world's bounds as walls (WorldSpec::enclosed_wall_map): a world without perimeter
// walls still holds its agents a radius inside, and leaving it is a measured collision.
#include <gtest/gtest.h>

#include <string>
#include <tuple>

#include "fleet/metrics/measured_safety.hpp"
#include "fleet/metrics/run_metrics.hpp"
#include "fleet/scenario/scenario_loader.hpp"
#include "fleet/sim/simulator.hpp"

namespace fleet {
namespace {

// Two pairs swap along the lower edge of a world without walls: the outer pair starts
// 0.02 m from the edge's keep-out line and each side steps aside from its oncoming
// agent. Before the bounds were barrier rows, SPGP's crowd put a centre at y = -0.962,
// 0.162 m of its disc beyond the world.
Scenario edge_swap() {
  return parse_scenario(R"(name: edge_swap
world:
  bounds: {min: [-4, -1], max: [4, 3]}
agent_defaults: {radius: 0.2, max_accel: 1.0, max_speed: 0.5}
agents:
  - {id: a, start: [-3, -0.78], goal: [3, -0.78]}
  - {id: b, start: [3, -0.78], goal: [-3, -0.78]}
  - {id: c, start: [-3, -0.3], goal: [3, -0.3]}
  - {id: d, start: [3, -0.3], goal: [-3, -0.3]}
run: {time_limit: 60, seed: 1}
)",
                        "edge_swap.yaml");
}

TEST(WorldBounds, EachSideIsAWallAlongItsOwnLineAndTheScenarioWallsKeepTheirIndices) {
  WorldSpec w;
  w.bounds = {Vec2(-4.0, -1.0), Vec2(4.0, 3.0)};
  w.walls.push_back({"pillar", Polygon({{0, 0}, {1, 0}, {1, 1}, {0, 1}})});
  const WallMap map = w.enclosed_wall_map();
  ASSERT_EQ(map.walls().size(), 5u);
  std::vector<WallContact> c;
  map.contacts(Vec2(0.5, 0.5), 0.1, c);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].wall, 0u) << "the scenario's wall comes first";
  // Inside, near each side and in a corner: the clearance is the distance to the bound.
  for (const Vec2& p : {Vec2(-3.7, 2.0), Vec2(3.9, 2.0), Vec2(2.0, -0.8), Vec2(-2.0, 2.75), Vec2(-3.8, -0.9)}) {
    EXPECT_NEAR(map.clearance(p, 1.0), w.bounds.inner_clearance(p), 1e-12) << p.transpose();
    map.contacts(p, 1.0, c);
    for (const WallContact& k : c)
      if (k.wall > 0) {
        EXPECT_TRUE(k.closest.x() == -4.0 || k.closest.x() == 4.0 || k.closest.y() == -1.0 || k.closest.y() == 3.0)
            << "closest point on a bound's line, not a slab's end: " << k.closest.transpose();
      }
  }
  // Just outside the world its centre is inside a bound's wall.
  EXPECT_LT(map.clearance(Vec2(2.0, -1.3), 1.0), 0.0);
}

class CrowdAtTheEdge : public ::testing::TestWithParam<ControllerKind> {};

TEST_P(CrowdAtTheEdge, EveryAgentStaysARadiusInsideTheWorld) {
  const Scenario s = edge_swap();
  SimulatorOptions o;
  o.controller = GetParam();
  Simulator sim(s, o);
  const RunRecord& r = sim.run();
  double worst = 1e9;
  std::string where;
  for (std::size_t i = 0; i < r.agents.size(); ++i)
    for (std::size_t k = 0; k < r.agents[i].position.size(); ++k) {
      const double gap = s.world.bounds.inner_clearance(r.agents[i].position[k]) - s.agents[i].radius;
      if (gap < worst) {
        worst = gap;
        where = s.agents[i].id + " at tick " + std::to_string(k);
      }
    }
  EXPECT_GE(worst, -1e-6) << where << " is " << -worst << " m of its disc beyond the world";
  const RunMetrics m = compute_metrics(s, r, {});
  EXPECT_EQ(m.collisions, 0);
  EXPECT_GE(m.min_wall_clearance, -1e-6);
  if (GetParam() != ControllerKind::Sbc) EXPECT_TRUE(m.success) << "SBC may deadlock; the others arrive";
}

INSTANTIATE_TEST_SUITE_P(Controllers, CrowdAtTheEdge,
                         ::testing::Values(ControllerKind::Spgp, ControllerKind::Orca, ControllerKind::Sbc),
                         [](const auto& info) { return std::string(to_string(info.param)); });

TEST(WorldBounds, AStateBeyondTheBoundsIsAMeasuredCollision) {
  const Scenario s = edge_swap();
  std::vector<MeasuredTrack> t(s.agents.size());
  for (std::size_t i = 0; i < t.size(); ++i) t[i][0] = {s.agents[i].start, Vec2::Zero()};
  t[0][1] = {Vec2(-2.9, -0.9), Vec2::Zero()};  // 0.1 m of a's disc beyond y = -1
  for (std::size_t i = 1; i < t.size(); ++i) t[i][1] = {s.agents[i].start, Vec2::Zero()};
  const MeasuredSafety m = measured_safety(s, t, 0.05);
  EXPECT_EQ(m.collisions, 1);
  EXPECT_NEAR(m.min_wall_clearance, -0.1, 1e-9);
}

}  // namespace
}  // namespace fleet
