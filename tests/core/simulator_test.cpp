#include "fleet/sim/simulator.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "fleet/metrics/run_metrics.hpp"
#include "fleet/scenario/scenario_loader.hpp"
#include "fleet/sim/experiment.hpp"
#include "scenario_test_support.hpp"

using namespace fleet;
using namespace fleet::test;

namespace {
SimulatorOptions options(ControllerKind c, std::uint64_t seed) {
  SimulatorOptions o;
  o.controller = c;
  o.seed = seed;
  return o;
}
}  // namespace

TEST(Simulator, SbcDeadlocksInTheSymmetricDoorwayAndSpgpResolvesIt) {
  const Scenario s = load_scenario(scenario_path("doorway"));
  Simulator sbc(s, options(ControllerKind::Sbc, 1));
  const RunRecord& plain = sbc.run();
  EXPECT_GT(plain.deadlocks_detected, 0);
  for (const AgentTrack& t : plain.agents) EXPECT_TRUE(t.pseudo_goals.empty());

  Simulator spgp(s, options(ControllerKind::Spgp, 1));
  const RunRecord& r = spgp.run();
  const RunMetrics m = compute_metrics(s, r, {});
  EXPECT_TRUE(m.success);
  EXPECT_EQ(m.collisions, 0);
  EXPECT_GT(m.perturbations, 0);
  EXPECT_FALSE(r.timed_out);
}

TEST(Simulator, SameSeedGivesIdenticalTrajectories) {
  const Scenario s = load_scenario(scenario_path("doorway"));
  Simulator a(s, options(ControllerKind::Spgp, 3)), b(s, options(ControllerKind::Spgp, 3));
  const RunRecord& ra = a.run();
  const RunRecord& rb = b.run();
  ASSERT_EQ(ra.ticks, rb.ticks);
  for (std::size_t i = 0; i < ra.agents.size(); ++i) {
    EXPECT_EQ(ra.agents[i].position, rb.agents[i].position);  // bit-identical
    EXPECT_EQ(ra.agents[i].control, rb.agents[i].control);
  }
}

// Every controller, every mini-game, every tick: ||u_i|| <= alpha_i and
// ||v_i|| <= v_max (to Ipopt's constraint tolerance). The first 10 s hold the
// approach, the standstill at the choke point and, for SPGP, the perturbation.
class ControllerLimits : public ::testing::TestWithParam<std::tuple<ControllerKind, std::string>> {};

TEST_P(ControllerLimits, AccelerationAndSpeedStayWithinLimitsEveryTick) {
  const auto [controller, game] = GetParam();
  Scenario s = load_scenario(scenario_path(game));
  s.run.time_limit = 10.0;
  Simulator sim(s, options(controller, 2));
  const RunRecord& r = sim.run();
  ASSERT_GT(r.ticks, 0);
  for (std::size_t i = 0; i < r.agents.size(); ++i) {
    const AgentTrack& t = r.agents[i];
    ASSERT_EQ(static_cast<int>(t.control.size()), r.ticks);
    for (std::size_t k = 0; k < t.control.size(); ++k)
      ASSERT_LE(t.control[k].norm(), s.agents[i].max_accel + 1e-6) << t.id << " tick " << k;
    for (std::size_t k = 0; k < t.velocity.size(); ++k)
      ASSERT_LE(t.velocity[k].norm(), s.agents[i].max_speed + 1e-6) << t.id << " tick " << k;
  }
}

INSTANTIATE_TEST_SUITE_P(
    AllControllersAllGames, ControllerLimits,
    ::testing::Combine(::testing::Values(ControllerKind::Sbc, ControllerKind::Spgp, ControllerKind::Orca,
                                         ControllerKind::NhTtc, ControllerKind::SpgpYield),
                       ::testing::Values("doorway", "intersection", "hallway", "l_corner")),
    [](const auto& info) {
      return std::string(to_string(std::get<0>(info.param))) + "_" + std::get<1>(info.param);
    });

TEST(Simulator, UnknownControllerIsAClearError) {
  EXPECT_THROW(parse_controller("rvo"), std::invalid_argument);
  EXPECT_EQ(parse_controller("nhttc"), ControllerKind::NhTtc);
  EXPECT_EQ(parse_controller("sbc"), ControllerKind::Sbc);
}

TEST(Metrics, HausdorffByHand) {
  const std::vector<Vec2> a{{0, 0}, {1, 0}, {2, 0}};
  const std::vector<Vec2> b{{0, 1}, {2, 0.5}};
  // a->b: (0,0)->1, (1,0)->min(sqrt2, sqrt(1.25)) = 1.118, (2,0)->0.5; b->a: 1, 0.5.
  EXPECT_NEAR(hausdorff(a, b), std::sqrt(1.25), 1e-12);
  EXPECT_DOUBLE_EQ(hausdorff(a, a), 0.0);
}

TEST(Metrics, CountsCollisionsAndArrivals) {
  Scenario s;
  s.world.bounds = {Vec2(-5, -5), Vec2(5, 5)};
  RunRecord r;
  r.dt = 0.5;
  r.ticks = 2;
  AgentTrack a, b;
  a.radius = b.radius = 0.2;
  a.position = {{0, 0}, {0.5, 0}, {1, 0}};
  b.position = {{2, 0}, {0.8, 0}, {1.5, 0}};  // 0.3 apart at tick 1: overlap
  a.velocity = b.velocity = {{0, 0}, {1, 0}, {1, 0}};
  a.goal = {1, 0};
  b.goal = {3, 0};
  a.arrival_time = 1.0;
  r.agents = {a, b};
  const RunMetrics m = compute_metrics(s, r, {});
  EXPECT_EQ(m.collisions, 1);
  EXPECT_NEAR(m.min_separation, 0.3 - 0.4, 1e-12);
  EXPECT_EQ(m.arrived, 1);
  EXPECT_FALSE(m.success);
  EXPECT_NEAR(m.avg_delta_velocity, 0.5, 1e-12);  // |1-0| and |1-1| per agent
}

namespace {
// The recording fleet_launch crashed on (issue 10): tracks of different lengths,
// both shorter than the record's ticks + 1, as a DDS recorder leaves them when
// the last samples of some agents did not arrive.
RunRecord unequal_recording() {
  RunRecord r;
  r.dt = 0.5;
  r.ticks = 5;
  AgentTrack a, b, c;
  a.id = "a";
  b.id = "b";
  c.id = "c";
  a.radius = b.radius = c.radius = 0.2;
  a.position = {{0, 0}, {0.5, 0}, {1, 0}, {1, 0}, {1, 0}, {1, 0}};  // complete
  b.position = {{2, 0}, {1.9, 0}, {1.8, 0}};                        // ends early
  c.position = {{0, 2}, {0.5, 2}, {1, 2}, {1.5, 2}};
  a.velocity = {{0, 0}, {1, 0}, {1, 0}, {0, 0}, {0, 0}, {0, 0}};
  b.velocity = {{0, 0}, {-0.2, 0}};  // shorter still than its positions
  c.velocity = {{0, 0}, {1, 0}, {1, 0}, {1, 0}};
  a.goal = {1, 0};
  b.goal = {1.8, 0};
  c.goal = {3, 2};
  r.agents = {a, b, c};
  return r;
}
}  // namespace

TEST(Metrics, UnequalTrackLengthsUseTheAlignedPartAndReportTheGap) {
  Scenario s;
  s.world.bounds = {Vec2(-5, -5), Vec2(5, 5)};
  RunRecord r = unequal_recording();
  for (AgentTrack& t : r.agents) t.arrival_time = arrival_time(t, r.dt, 0.1);
  const RunMetrics m = compute_metrics(s, r, {{{0, 0}, {1, 0}}, {{2, 0}}, {{0, 2}, {3, 2}}});
  EXPECT_EQ(m.aligned_samples, 3);           // b has 3 positions
  EXPECT_EQ(m.missing_samples, 0 + 3 + 2);   // of 6 each
  EXPECT_FALSE(m.success) << "an incomplete recording cannot prove the run safe";
  // Ticks 0-2 only: the closest pair is a-b at tick 2 (0.8 apart, radii 0.4).
  EXPECT_NEAR(m.min_separation, 0.8 - 0.4, 1e-12);
  EXPECT_EQ(m.collisions, 0);
  EXPECT_EQ(m.arrived, 2);  // a and b are at their goals where their tracks end
}

TEST(Metrics, AnAgentWithoutSamplesLeavesNothingToCompare) {
  Scenario s;
  s.world.bounds = {Vec2(-5, -5), Vec2(5, 5)};
  RunRecord r = unequal_recording();
  r.agents[1].position.clear();
  r.agents[1].velocity.clear();
  const RunMetrics m = compute_metrics(s, r, {});
  EXPECT_EQ(m.aligned_samples, 0);
  EXPECT_EQ(m.missing_samples, 0 + 6 + 2);
  EXPECT_EQ(m.collisions, 0);
  EXPECT_TRUE(std::isinf(m.min_separation));  // no pair compared
  EXPECT_FALSE(m.success);
}

TEST(Metrics, CompleteRecordingHasNoGap) {
  const Scenario s = load_scenario(scenario_path("hallway"));
  Simulator sim(s, options(ControllerKind::Spgp, 1));
  const RunRecord& r = sim.run();
  const RunMetrics m = compute_metrics(s, r, {});
  EXPECT_EQ(m.aligned_samples, r.ticks + 1);
  EXPECT_EQ(m.missing_samples, 0);
}

TEST(Simulator, SpgpThatGivesWayPerturbsOneAgentOfADeadlockedPairAndArrives) {
  // ControllerKind::SpgpYield: of the two agents deadlocked in each game, one gives way
  // and the other waits; the paper's SPGP perturbs both at the same tick.
  for (const std::string game : {"doorway", "intersection", "hallway", "l_corner"})
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      const Scenario s = load_scenario(scenario_path(game));
      Simulator sim(s, options(ControllerKind::SpgpYield, seed));
      const RunRecord& r = sim.run();
      const RunMetrics m = compute_metrics(s, r, {});
      const std::string what = game + " seed " + std::to_string(seed);
      EXPECT_TRUE(m.success) << what;
      EXPECT_EQ(m.collisions, 0) << what;
      EXPECT_GT(m.perturbations, 0) << what;
      ASSERT_EQ(r.agents.size(), 2u);
      for (const PseudoGoalEvent& e : r.agents[0].pseudo_goals)
        for (const PseudoGoalEvent& f : r.agents[1].pseudo_goals)
          EXPECT_NE(e.time, f.time) << what << ": both agents perturbed at " << e.time << " s";
    }
}
