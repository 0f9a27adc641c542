#include "fleet/scenario/crowd_scenarios.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "fleet/metrics/run_metrics.hpp"
#include "fleet/qp/safety_filter.hpp"
#include "fleet/scenario/scenario_validation.hpp"
#include "fleet/sim/simulator.hpp"

namespace fleet {
namespace {

double min_start_gap(const Scenario& s) {
  double gap = INFINITY;
  for (std::size_t i = 0; i < s.agents.size(); ++i)
    for (std::size_t j = i + 1; j < s.agents.size(); ++j)
      gap = std::min({gap, (s.agents[i].start - s.agents[j].start).norm() - 0.4,
                      (s.agents[i].goal - s.agents[j].goal).norm() - 0.4});
  return gap;
}

TEST(CrowdScenarios, CircleSwapUsesTheIssuesRadiiAndAntipodalGoals) {
  const std::pair<std::size_t, double> sizes[] = {{100, 12.0}, {200, 20.0}, {500, 48.0}, {1000, 96.0}};
  for (const auto& [n, radius] : sizes) {
    const Scenario s = make_crowd(CrowdKind::CircleSwap, n);
    ASSERT_EQ(s.agents.size(), n);
    for (const AgentSpec& a : s.agents) {
      EXPECT_NEAR(a.start.norm(), radius, 1e-9) << n;
      EXPECT_NEAR((a.goal + a.start).norm(), 0.0, 1e-9);
    }
    EXPECT_GT(min_start_gap(s), 0.15) << n;
  }
  EXPECT_NEAR(make_crowd(CrowdKind::CircleSwap, 10, {}, 3.0).agents[0].start.norm(), 3.0, 1e-12);
}

TEST(CrowdScenarios, EveryCrowdIsAValidScenario) {
  for (const CrowdKind kind : {CrowdKind::CircleSwap, CrowdKind::Crossing, CrowdKind::ChokePoint}) {
    for (const std::size_t n : {2, 31, 200}) {
      const Scenario s = make_crowd(kind, n);
      EXPECT_EQ(s.agents.size(), n);
      EXPECT_TRUE(find_limit_problems(s).empty()) << s.name;
      const auto problems = find_scenario_problems(s);
      EXPECT_TRUE(problems.empty()) << s.name << ": " << (problems.empty() ? "" : problems.front().to_string());
      EXPECT_GT(min_start_gap(s), 0.15) << s.name;  // the 200-circle: 0.63 m apart
    }
  }
}

TEST(CrowdScenarios, TheCrossingGroupsMeetAtRightAnglesInTheSquare) {
  const Scenario s = make_crowd(CrowdKind::Crossing, 50);
  int east = 0, north = 0;
  for (const AgentSpec& a : s.agents) {
    const Vec2 d = a.goal - a.start;
    if (std::abs(d.y()) < 1e-12 && d.x() > 0) ++east;
    if (std::abs(d.x()) < 1e-12 && d.y() > 0) ++north;
  }
  EXPECT_EQ(east, 25);
  EXPECT_EQ(north, 25);
}

TEST(CrowdScenarios, NamesParseBackAndUnknownOnesAreRefused) {
  for (const char* name : {"circle", "crossing", "choke_point"})
    EXPECT_EQ(crowd_kind_name(parse_crowd_kind(name)), name);
  EXPECT_THROW(parse_crowd_kind("stadium"), std::invalid_argument);
  EXPECT_THROW(make_crowd(CrowdKind::CircleSwap, 1), std::invalid_argument);
}

// The congestion regression (issue 21): a 100-agent circle swap used to send 367
// components of the whole crowd to Ipopt, each refused by the certificate. Now every
// component is certified on the fast path, some only after the extended-precision
// refinement, and the run still succeeds from measured states.
TEST(CrowdScenarios, ACircleSwapOfOneHundredIsCertifiedOnTheFastPathThroughout) {
  const Scenario s = make_crowd(CrowdKind::CircleSwap, 100);
  SimulatorOptions o;
  o.controller = ControllerKind::Spgp;
  Simulator sim(s, o);
  const RunRecord& r = sim.run();
  long solves = 0, fast = 0, refined = 0, ipopt = 0, largest = 0;
  for (const TickStats& st : r.stats) {
    solves += st.qp_solves;
    fast += st.fast_solves;
    refined += st.fast_refined;
    ipopt += st.ipopt_components;
    largest = std::max<long>(largest, st.largest_component);
  }
  EXPECT_EQ(ipopt, 0);
  EXPECT_EQ(fast, solves);
  EXPECT_GT(refined, 0);
  EXPECT_GE(largest, 90);
  const RunMetrics m = compute_metrics(s, r, {});
  EXPECT_TRUE(m.success);
  EXPECT_EQ(m.collisions, 0);
}

// Warm starts change where the dual iteration begins, not where it ends: on every tick
// of a crowd the warm-started filter's answer equals a cold filter's.
TEST(CrowdScenarios, WarmStartedAnswersEqualColdOnesOnEveryTickOfACrowd) {
  const Scenario s = make_crowd(CrowdKind::Crossing, 60);
  SimulatorOptions o;
  o.controller = ControllerKind::Spgp;
  Simulator sim(s, o);
  const WallMap walls = s.world.wall_map();
  SafetyFilterParams fp;
  fp.barrier.gamma = s.controller.barrier_gain;
  fp.barrier.dt = s.controller.dt;
  int compared = 0;
  for (int k = 0; k < 600 && !sim.done(); ++k) {
    sim.step();
    const TickStats& st = sim.record().stats.back();
    if (st.fast_solves == 0 || st.fallbacks > 0) continue;
    SafetyFilter cold(walls, fp);  // no history: every multiplier starts at 0
    const FilterOutput out = cold.filter(sim.controller().last_barrier_agents(), sim.controller().last_nominal());
    for (std::size_t i = 0; i < s.agents.size(); ++i)
      ASSERT_LT((out.u[i] - sim.record().agents[i].control.back()).norm(), 1e-6) << "tick " << k << " agent " << i;
    ++compared;
  }
  EXPECT_GT(compared, 100);
}

}  // namespace
}  // namespace fleet
