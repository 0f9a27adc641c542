// Verdicts from measured states (fleet/metrics/measured_safety): what a recording with
// gaps says, and that a complete one says what compute_metrics says.
#include <gtest/gtest.h>

#include "fleet/control/fleet_controller.hpp"
#include "fleet/metrics/measured_safety.hpp"
#include "fleet/metrics/run_metrics.hpp"
#include "fleet/scenario/scenario_loader.hpp"
#include "fleet/sim/simulator.hpp"

namespace fleet {
namespace {

const double kArrivalSpeed = FleetControllerOptions{}.arrival_speed;

Scenario two_in_the_open() {
  Scenario s;
  s.name = "open";
  s.world.bounds = {Vec2(-5.0, -5.0), Vec2(5.0, 5.0)};
  s.agents = {{"a", Vec2(-2.0, 0.0), Vec2(2.0, 0.0)}, {"b", Vec2(2.0, 1.0), Vec2(-2.0, 1.0)}};
  return s;
}

std::vector<MeasuredTrack> apart_then_arrived(const Scenario& s) {
  std::vector<MeasuredTrack> t(2);
  for (std::uint64_t k = 0; k <= 40; ++k) {
    const double w = std::min(1.0, k / 30.0);
    t[0][k] = {(1 - w) * s.agents[0].start + w * s.agents[0].goal, Vec2::Zero()};
    t[1][k] = {(1 - w) * s.agents[1].start + w * s.agents[1].goal, Vec2::Zero()};
  }
  return t;
}

TEST(MeasuredSafety, AGapInTheRecordingIsNeitherAFailureNorAHidingPlace) {
  const Scenario s = two_in_the_open();
  std::vector<MeasuredTrack> t = apart_then_arrived(s);
  for (std::uint64_t k = 5; k < 12; ++k) t[1].erase(k);  // lost by the recorder
  MeasuredSafety m = measured_safety(s, t, kArrivalSpeed);
  EXPECT_TRUE(m.success());
  EXPECT_EQ(m.arrived, 2);
  EXPECT_EQ(m.missing, 7u);
  EXPECT_EQ(m.states, 41u + 34u);
  EXPECT_NEAR(m.makespan, 30 * s.controller.dt, 1e-12);
  EXPECT_NEAR(m.min_separation, 1.0 - 0.4, 1e-12);  // side by side at 1 m when they pass

  // An overlap after the gap, seen by the states both measured at that tick.
  t[1][20].position = t[0][20].position + Vec2(0.3, 0.0);
  m = measured_safety(s, t, kArrivalSpeed);
  EXPECT_FALSE(m.success());
  EXPECT_EQ(m.collisions, 1);
  EXPECT_NEAR(m.min_separation, -0.1, 1e-12);
  EXPECT_EQ(m.closest_pair, "a and b at tick 20");
  // Not hidden by a gap in the other agent's recording at the same tick either: that
  // tick has no pair, and the rest still counts.
  t[0].erase(7);
  EXPECT_EQ(measured_safety(s, t, kArrivalSpeed).collisions, 1);
  // A state the recorder filled in is no measurement: neither an overlap nor a state.
  FilledTicks filled(2);
  filled[1].insert(20);
  m = measured_safety(s, t, kArrivalSpeed, &filled);
  EXPECT_EQ(m.collisions, 0);
  EXPECT_EQ(m.missing, 9u);  // b: 5-11 and the filled 20; a: 7
}

TEST(MeasuredSafety, AnAgentLastSeenAwayFromItsGoalHasNotArrived) {
  const Scenario s = two_in_the_open();
  std::vector<MeasuredTrack> t = apart_then_arrived(s);
  for (std::uint64_t k = 25; k <= 40; ++k) t[1].erase(k);  // its recording ends on the way
  const MeasuredSafety m = measured_safety(s, t, kArrivalSpeed);
  EXPECT_EQ(m.arrived, 1);
  EXPECT_FALSE(m.success());
  EXPECT_EQ(m.makespan, -1.0);
  EXPECT_EQ(m.missing, 0u) << "ticks after its last state are not a gap";
}

TEST(MeasuredSafety, AgreesWithTheRunMetricsOnACompleteRecord) {
  for (const char* name : {"doorway", "l_corner_5"}) {
    const Scenario s = load_scenario(std::string(FLEET_SCENARIO_DIR) + "/" + name + ".yaml");
    SimulatorOptions o;
    Simulator sim(s, o);
    const RunRecord& r = sim.run();
    std::vector<MeasuredTrack> t(r.agents.size());
    for (std::size_t i = 0; i < r.agents.size(); ++i)
      for (std::size_t k = 0; k < r.agents[i].position.size(); ++k)
        t[i][k] = {r.agents[i].position[k], r.agents[i].velocity[k]};
    const RunMetrics want = compute_metrics(s, r, {});
    const MeasuredSafety got = measured_safety(s, t, kArrivalSpeed);
    EXPECT_EQ(got.collisions, want.collisions) << name;
    EXPECT_EQ(got.arrived, want.arrived) << name;
    EXPECT_EQ(got.success(), want.success) << name;
    EXPECT_DOUBLE_EQ(got.min_separation, want.min_separation) << name;
    EXPECT_DOUBLE_EQ(got.min_wall_clearance, want.min_wall_clearance) << name;
    EXPECT_NEAR(got.makespan, want.makespan, 1e-9) << name;
    EXPECT_EQ(got.missing, 0u);
  }
}

}  // namespace
}  // namespace fleet
