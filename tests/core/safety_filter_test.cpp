#include "fleet/qp/safety_filter.hpp"

#include <gtest/gtest.h>

#include <random>

#include "fleet/control/nominal_controller.hpp"
#include "fleet/scenario/scenario_generator.hpp"
#include "fleet/scenario/scenario_loader.hpp"
#include "fleet/sim/simulator.hpp"

using namespace fleet;

namespace {

SafetyFilterParams params(QpSolverKind solver = QpSolverKind::Auto) {
  SafetyFilterParams p;
  p.barrier = {1.0, 0.05, 1e-4};
  p.solver = solver;
  return p;
}

double max_difference(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  double d = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) d = std::max(d, (a[k] - b[k]).norm());
  return d;
}

/// 40 agents in a 9 m square around a block, full-strength nominals in random
/// directions; every `obstacle_every`-th agent cannot move (alpha = 0, u_hat = 0).
void random_crowd(std::mt19937& rng, const WallMap& walls, int obstacle_every,
                  std::vector<BarrierAgent>& agents, std::vector<Vec2>& u_hat) {
  std::uniform_real_distribution<double> pos(0, 9), vel(-0.2, 0.2), ang(0, 2 * M_PI);
  agents.clear();
  u_hat.clear();
  while (agents.size() < 40) {
    BarrierAgent a{{Vec2(pos(rng), pos(rng)), Vec2(vel(rng), vel(rng))}, 0.2, 1.0, 0.5};
    if (walls.clearance(a.state.position, 1.0) < 0.3) continue;
    bool ok = true;
    for (const auto& b : agents) ok &= (a.state.position - b.state.position).norm() > 0.7;
    if (!ok) continue;
    const double th = ang(rng);
    if (obstacle_every > 0 && agents.size() % static_cast<std::size_t>(obstacle_every) == 0) {
      a.max_accel = 0.0;
      a.state.velocity = Vec2::Zero();
      u_hat.push_back(Vec2::Zero());
    } else {
      u_hat.push_back(Vec2(std::cos(th), std::sin(th)));
    }
    agents.push_back(a);
  }
}

double worst_violation(const std::vector<LinearRow>& rows, const std::vector<Vec2>& u) {
  double worst = 0.0;
  for (const LinearRow& r : rows) worst = std::max(worst, -r.slack(u));
  return worst;
}

}  // namespace

TEST(SafetyFilter, FeasibleNominalPassesThroughWithoutASolve) {
  const WallMap walls(std::vector<Polygon>{});
  SafetyFilter filter(walls, params());
  std::vector<BarrierAgent> agents{{{Vec2(0, 0), Vec2(0, 0)}, 0.2, 1, 0.5},
                                   {{Vec2(5, 0), Vec2(0, 0)}, 0.2, 1, 0.5}};
  const std::vector<Vec2> u_hat{Vec2(0.3, 0.1), Vec2(-0.2, 0.4)};
  const FilterOutput out = filter.filter(agents, u_hat);
  EXPECT_EQ(out.u, u_hat);
  EXPECT_EQ(out.stats.qp_solves, 0);
}

TEST(SafetyFilter, DecomposedSolveEqualsMonolithicOnRandomInstances) {
  const WallMap walls(std::vector<Polygon>{Polygon({{3, 3}, {5, 3}, {5, 5}, {3, 5}})});
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> pos(0, 9), vel(-0.2, 0.2), ang(0, 2 * M_PI);
  int compared = 0, with_solves = 0;
  for (int inst = 0; inst < 12; ++inst) {
    std::vector<BarrierAgent> agents;
    while (agents.size() < 40) {
      BarrierAgent a{{Vec2(pos(rng), pos(rng)), Vec2(vel(rng), vel(rng))}, 0.2, 1.0, 0.5};
      if (walls.clearance(a.state.position, 1.0) < 0.3) continue;
      bool ok = true;
      for (const auto& b : agents) ok &= (a.state.position - b.state.position).norm() > 0.7;
      if (ok) agents.push_back(a);
    }
    std::vector<Vec2> u_hat;
    for (std::size_t i = 0; i < agents.size(); ++i) {
      const double th = ang(rng);
      u_hat.push_back(Vec2(std::cos(th), std::sin(th)));  // full-strength nominal
    }
    SafetyFilter a(walls, params()), b(walls, params());
    const FilterOutput dec = a.filter(agents, u_hat);
    const FilterOutput mono = b.filter_monolithic(agents, u_hat);
    ASSERT_EQ(mono.stats.fallbacks, 0);
    ASSERT_EQ(dec.stats.fallbacks, 0);
    EXPECT_LE(worst_violation(b.last_rows(), dec.u), 1e-6);
    for (std::size_t i = 0; i < agents.size(); ++i)
      EXPECT_NEAR((dec.u[i] - mono.u[i]).norm(), 0.0, 1e-6) << "instance " << inst << " agent " << i;
    with_solves += dec.stats.qp_solves > 0;
    EXPECT_LE(dec.stats.agents_in_qp, static_cast<int>(agents.size()));
    ++compared;
  }
  EXPECT_EQ(compared, 12);
  EXPECT_GT(with_solves, 6);
}

TEST(SafetyFilter, ForwardInvarianceInRandomEncounters) {
  // Pairs aimed at each other and agents driven into a wall, at full nominal
  // acceleration: under the filter no pair and no wall gets closer than safe.
  const WallMap walls(std::vector<Polygon>{Polygon::thick_segment({-20, -1}, {20, -1}, 0.2)});
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> off(-0.3, 0.3), spd(0.0, 0.5);
  const double dt = 0.05;
  for (int trial = 0; trial < 4; ++trial) {
    SafetyFilter filter(walls, params());
    std::vector<AgentState> s{{Vec2(-2, off(rng)), Vec2(spd(rng), 0)},
                              {Vec2(2, off(rng)), Vec2(-spd(rng), 0)},
                              {Vec2(off(rng) + 6, 1.0), Vec2(0, -spd(rng))}};
    std::vector<Vec2> goal{Vec2(3, 0), Vec2(-3, 0), Vec2(6, -3)};  // the third is beyond the wall
    for (int k = 0; k < 100; ++k) {
      std::vector<BarrierAgent> agents;
      std::vector<Vec2> u_hat;
      for (std::size_t i = 0; i < s.size(); ++i) {
        agents.push_back({s[i], 0.2, 1.0, 0.5});
        u_hat.push_back(nominal_acceleration(s[i], goal[i], false, {1.0, 0.5}, {}));
      }
      const FilterOutput out = filter.filter(agents, u_hat);
      for (std::size_t i = 0; i < s.size(); ++i) {
        ASSERT_TRUE(is_finite(out.u[i]));
        ASSERT_LE(out.u[i].norm(), 1.0 + 1e-6);
        s[i] = integrate(s[i], out.u[i], dt);
        ASSERT_LE(s[i].velocity.norm(), 0.5 + 1e-6);
        ASSERT_GE(walls.clearance(s[i].position, 1.0) - 0.2, -1e-6) << "trial " << trial << " tick " << k;
      }
      ASSERT_GE((s[0].position - s[1].position).norm() - 0.4, -1e-6) << "trial " << trial << " tick " << k;
    }
  }
}

TEST(SafetyFilter, InfeasibleSolveGivesTheBrakingFallbackNotNaN) {
  // Overlapping agents closing fast with tiny authority: no u within alpha meets the row.
  const WallMap walls(std::vector<Polygon>{});
  SafetyFilter filter(walls, params());
  std::vector<BarrierAgent> agents{{{Vec2(0, 0), Vec2(0.5, 0)}, 0.2, 0.05, 0.5},
                                   {{Vec2(0.38, 0), Vec2(-0.5, 0)}, 0.2, 0.05, 0.5}};
  const FilterOutput out = filter.filter(agents, {Vec2(0.05, 0), Vec2(-0.05, 0)});
  ASSERT_EQ(out.stats.fallbacks, 2);
  EXPECT_EQ(out.stats.fast_infeasible, 1);  // proved on the fast path: no Ipopt call
  EXPECT_EQ(out.stats.ipopt_calls, 0);
  SafetyFilter ipopt(walls, params(QpSolverKind::Ipopt));
  const FilterOutput ref = ipopt.filter(agents, {Vec2(0.05, 0), Vec2(-0.05, 0)});
  EXPECT_EQ(ref.stats.fallbacks, 2);  // Ipopt agrees: no solution
  EXPECT_EQ(ref.stats.ipopt_calls, 1);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_TRUE(out.fallback[i]);
    EXPECT_TRUE(is_finite(out.u[i]));
    EXPECT_TRUE(out.u[i].isApprox(braking_acceleration(agents[i].state.velocity, 0.05, 0.05)));
  }
}

TEST(SafetyFilter, AComponentNeitherPathSolvesKeepsAFeasibleFastIterateInsteadOfBraking) {
  // The doorway of 128 agents (docs/results.md, seed 2 at c495fbc): crowds whose fast
  // answers the certificate refused and whose Ipopt calls failed braked, and braking
  // does not keep the barrier rows: 4 overlaps, down to -3.2 cm. Here both paths are
  // made to fail on a head-on pair: a certificate nothing passes (distance bound < 0)
  // and Ipopt stopped after one iteration.
  const WallMap walls(std::vector<Polygon>{});
  SafetyFilterParams failing = params();
  failing.certificate.distance_bound = -1.0;
  IpoptQpOptions one_iteration;
  one_iteration.max_iterations = 1;
  const std::vector<BarrierAgent> agents{{{Vec2(0, 0), Vec2(0.5, 0)}, 0.2, 1.0, 0.5},
                                         {{Vec2(1.0, 0.05), Vec2(-0.5, 0)}, 0.2, 1.0, 0.5}};
  const std::vector<Vec2> u_hat{Vec2(1.0, 0), Vec2(-1.0, 0)};
  SafetyFilter reference(walls, params());
  const FilterOutput optimum = reference.filter(agents, u_hat);
  ASSERT_EQ(optimum.stats.fast_solves, 1);
  SafetyFilter filter(walls, failing, one_iteration);
  const FilterOutput out = filter.filter(agents, u_hat);
  EXPECT_EQ(out.stats.fast_rejected, 1);
  EXPECT_EQ(out.stats.ipopt_calls, 1);
  EXPECT_EQ(out.stats.feasible_fallbacks, 1);
  EXPECT_EQ(out.stats.fallbacks, 0);
  EXPECT_FALSE(out.fallback[0] || out.fallback[1]);
  EXPECT_LT(max_difference(out.u, optimum.u), 1e-9);  // the refused iterate was the optimum
  for (const LinearRow& r : filter.last_rows()) EXPECT_GE(r.slack(out.u), -1e-9 * (1.0 + std::abs(r.b)));
  // The fast path stopped before its first step: the least-violating iterate, here one
  // that keeps the row, is taken instead of braking.
  SafetyFilterParams no_steps = failing;
  no_steps.fast.max_iterations = 0;
  SafetyFilter stopped(walls, no_steps, one_iteration);
  const FilterOutput kept = stopped.filter(agents, u_hat);
  EXPECT_EQ(kept.stats.feasible_fallbacks, 1);
  EXPECT_EQ(kept.stats.fallbacks, 0);
  for (const LinearRow& r : stopped.last_rows()) EXPECT_GE(r.slack(kept.u), -1e-9 * (1.0 + std::abs(r.b)));
}

TEST(SafetyFilter, AutoEqualsIpoptOnRandomCrowdsWithWallsAndObstacles) {
  // Both paths on the same inputs: the same optimum within 1e-6 m/s^2, and the
  // fast path takes the components (the certificate accepts them).
  const WallMap walls(std::vector<Polygon>{Polygon({{3, 3}, {5, 3}, {5, 5}, {3, 5}})});
  std::mt19937 rng(12);
  SafetyFilter fast(walls, params(QpSolverKind::Auto)), ipopt(walls, params(QpSolverKind::Ipopt));
  int components = 0, certified = 0, disc_active = 0;
  std::vector<BarrierAgent> agents;
  std::vector<Vec2> u_hat;
  for (int inst = 0; inst < 30; ++inst) {
    SCOPED_TRACE(inst);
    random_crowd(rng, walls, inst % 3 == 0 ? 0 : 5, agents, u_hat);
    const FilterOutput a = fast.filter(agents, u_hat);
    const FilterOutput b = ipopt.filter(agents, u_hat);
    ASSERT_EQ(a.stats.fallbacks, 0);
    ASSERT_EQ(b.stats.fallbacks, 0);
    EXPECT_LE(max_difference(a.u, b.u), 1e-6);
    EXPECT_EQ(a.stats.qp_solves, b.stats.qp_solves);
    EXPECT_EQ(a.stats.fast_solves + a.stats.ipopt_components, a.stats.qp_solves);
    EXPECT_EQ(b.stats.ipopt_components, b.stats.qp_solves);
    EXPECT_EQ(b.stats.fast_solves, 0);
    EXPECT_LE(b.stats.ipopt_calls, 1);  // one batched call per tick
    components += a.stats.qp_solves;
    certified += a.stats.fast_solves;
    for (std::size_t i = 0; i < agents.size(); ++i) {
      if (agents[i].max_accel == 0.0) {
        EXPECT_EQ(a.u[i], Vec2::Zero());
      }
      disc_active += a.u[i] != u_hat[i] && std::abs(a.u[i].norm() - agents[i].max_accel) < 1e-9;
    }
  }
  EXPECT_GT(components, 60);
  EXPECT_EQ(certified, components);
  EXPECT_GT(disc_active, 3);  // optima with the norm bound active are among them
}

TEST(SafetyFilter, AutoEqualsIpoptOnEveryTickOfARecordedRun) {
  // The filter's inputs of every tick of the 8-agent doorway under SPGP (queues at a
  // gap, braking at walls, pseudo-goal perturbations): Ipopt on the same inputs.
  const Scenario s = load_scenario(std::string(FLEET_SCENARIO_DIR) + "/doorway_8.yaml");
  SimulatorOptions o;
  o.seed = 3;
  Simulator sim(s, o);
  const WallMap walls = s.world.wall_map();
  SafetyFilterParams p = params(QpSolverKind::Ipopt);
  p.barrier.gamma = s.controller.barrier_gain;
  p.barrier.dt = s.controller.dt;
  SafetyFilter ipopt(walls, p);
  int solving_ticks = 0;
  double worst = 0.0;
  for (int k = 0; k < 300 && !sim.done(); ++k) {
    sim.step();
    const TickStats& st = sim.record().stats.back();
    if (st.qp_solves == 0) continue;
    ++solving_ticks;
    EXPECT_EQ(st.fast_rejected, 0) << "tick " << k;
    const FilterOutput ref = ipopt.filter(sim.controller().last_barrier_agents(), sim.controller().last_nominal());
    ASSERT_EQ(ref.stats.fallbacks, 0) << "tick " << k;
    for (std::size_t i = 0; i < sim.record().agents.size(); ++i)
      worst = std::max(worst, (ref.u[i] - sim.record().agents[i].control.back()).norm());
  }
  EXPECT_GT(solving_ticks, 50);
  EXPECT_LE(worst, 1e-6);
}

TEST(SafetyFilter, AStaticObstacleCouplesNobody) {
  // a -> O <- b at rest, pushed at O: each mover's row against O binds (gap 0.1 m,
  // authority 1 m/s^2), while a and b, 0.6 m apart with 2 m/s^2 between them, are
  // held apart by their discs alone (their row is implied and dropped): two
  // independent one-agent components.
  const WallMap walls(std::vector<Polygon>{});
  SafetyFilter filter(walls, params());
  std::vector<BarrierAgent> agents{{{Vec2(-0.5, 0), Vec2(0, 0)}, 0.2, 1, 0.5},
                                   {{Vec2(0, 0), Vec2(0, 0)}, 0.2, 0, 0.5},
                                   {{Vec2(0.5, 0), Vec2(0, 0)}, 0.2, 1, 0.5}};
  const std::vector<Vec2> u_hat{Vec2(1, 0), Vec2(0, 0), Vec2(-1, 0)};
  const FilterOutput out = filter.filter(agents, u_hat);
  ASSERT_EQ(out.stats.fallbacks, 0);
  EXPECT_EQ(out.stats.qp_solves, 2);
  EXPECT_EQ(out.stats.largest_component, 1);
  // At rest the row against O reads u_x <= gamma h^3, h = sqrt(2 alpha gap).
  EXPECT_NEAR(out.u[0].x(), std::pow(std::sqrt(2.0 * 1.0 * 0.1), 3), 1e-9);
  EXPECT_NEAR(out.u[0].x(), -out.u[2].x(), 1e-12);  // mirror images
  EXPECT_EQ(out.u[1], Vec2::Zero());
  SafetyFilter ipopt(walls, params(QpSolverKind::Ipopt));
  EXPECT_LE(max_difference(out.u, ipopt.filter(agents, u_hat).u), 1e-6);
}

TEST(SafetyFilter, LargeComponentsGoToIpopt) {
  const WallMap walls(std::vector<Polygon>{Polygon({{3, 3}, {5, 3}, {5, 5}, {3, 5}})});
  std::mt19937 rng(12);
  std::vector<BarrierAgent> agents;
  std::vector<Vec2> u_hat;
  random_crowd(rng, walls, 0, agents, u_hat);
  SafetyFilterParams p = params();
  p.max_fast_agents = 0;
  SafetyFilter filter(walls, p);
  const FilterOutput out = filter.filter(agents, u_hat);
  ASSERT_GT(out.stats.qp_solves, 1);
  EXPECT_EQ(out.stats.ipopt_components, out.stats.qp_solves);
  EXPECT_EQ(out.stats.ipopt_calls, 1);
  EXPECT_EQ(out.stats.fast_solves + out.stats.ipopt_components, out.stats.qp_solves);
}

TEST(CouplingComponents, GroupsAgentsByPairRowsAndSkipsAgentsThatCannotMove) {
  // Pairs 0-3, 3-5, 1-4; agent 2 cannot move and joins nobody; a single row on 6.
  auto row = [](std::int32_t i, std::int32_t j) {
    LinearRow r;
    r.i = i;
    r.j = j;
    return r;
  };
  const std::vector<LinearRow> rows{row(3, 5), row(1, 4), row(0, 3), row(2, 4), row(6, kNoAgent), row(0, 2)};
  const std::vector<char> movable{1, 1, 0, 1, 1, 1, 1, 1};
  CouplingComponents c;
  c.build(8, rows, movable);
  ASSERT_EQ(c.size(), 3u);
  auto agents_of = [&](std::size_t k) {
    std::vector<std::size_t> v;
    for (std::size_t a = c.agent_begin(k); a < c.agent_end(k); ++a) v.push_back(c.agent(a));
    return v;
  };
  auto rows_of = [&](std::size_t k) {
    std::vector<std::size_t> v;
    for (std::size_t a = c.row_begin(k); a < c.row_end(k); ++a) v.push_back(c.row(a));
    return v;
  };
  EXPECT_EQ(agents_of(0), (std::vector<std::size_t>{0, 3, 5}));
  EXPECT_EQ(rows_of(0), (std::vector<std::size_t>{0, 2, 5}));
  EXPECT_EQ(agents_of(1), (std::vector<std::size_t>{1, 4}));
  EXPECT_EQ(rows_of(1), (std::vector<std::size_t>{1, 3}));
  EXPECT_EQ(agents_of(2), (std::vector<std::size_t>{6}));
  EXPECT_EQ(c.component_of(2), SIZE_MAX);
  EXPECT_EQ(c.component_of(7), SIZE_MAX);
  EXPECT_EQ(c.component_of(5), 0u);
}

namespace {

/// A clock that advances 1/1024 s per reading (exact in binary, so a budget of k
/// readings is k readings whatever the count so far): what a deadline cuts is the
/// same on every run.
std::uint64_t g_readings = 0;
constexpr double kReading = 1.0 / 1024;
double counting_clock() { return kReading * static_cast<double>(g_readings++); }

/// The filter's parameters with a budget of six readings of counting_clock: the pair's
/// few iterations fit in it, the jam's do not.
SafetyFilterParams six_readings() {
  SafetyFilterParams p = params();
  p.time_budget_s = 6 * kReading;
  p.clock = counting_clock;
  return p;
}

/// A jam: `ring` agents on a 2 m circle driving at its centre, and, 50 m away, two
/// agents closing head on. Two components, the jam's first (agent indices 0..ring-1).
void jam_and_pair(int ring, std::vector<BarrierAgent>& agents, std::vector<Vec2>& u_hat) {
  agents.clear();
  u_hat.clear();
  for (int k = 0; k < ring; ++k) {
    const double th = 2 * M_PI * k / ring;
    const Vec2 out(std::cos(th), std::sin(th));
    agents.push_back({{2.0 * out, -0.4 * out}, 0.1, 1.0, 0.5, 0.0, k});
    u_hat.push_back(-out);
  }
  agents.push_back({{Vec2(50, 0), Vec2(0.4, 0)}, 0.2, 1.0, 0.5, 0.0, ring});
  agents.push_back({{Vec2(50.8, 0), Vec2(-0.4, 0)}, 0.2, 1.0, 0.5, 0.0, ring + 1});
  u_hat.push_back(Vec2(1, 0));
  u_hat.push_back(Vec2(-1, 0));
}

}  // namespace

TEST(SafetyFilterBudget, TheSmallComponentIsAnsweredAndTheCrowdLeftForALaterTick) {
  const WallMap walls(std::vector<Polygon>{});
  std::vector<BarrierAgent> agents;
  std::vector<Vec2> u_hat;
  jam_and_pair(40, agents, u_hat);
  SafetyFilter unbudgeted(walls, params());
  const FilterOutput ref = unbudgeted.filter(agents, u_hat);
  ASSERT_EQ(ref.stats.qp_solves, 2);
  ASSERT_EQ(ref.stats.fast_solves, 2);
  ASSERT_EQ(ref.stats.qp_deferred, 0);

  SafetyFilter filter(walls, six_readings());
  const FilterOutput out = filter.filter(agents, u_hat);
  EXPECT_EQ(out.stats.qp_deferred, 1);
  EXPECT_EQ(out.stats.agents_deferred, 40);
  EXPECT_EQ(out.stats.fast_solves, 1);
  EXPECT_EQ(out.stats.ipopt_calls, 0);  // a crowd cut by the deadline does not go to Ipopt
  for (std::size_t i = 0; i < agents.size(); ++i) {
    const bool jam = i < 40;
    EXPECT_EQ(out.deferred[i], jam) << i;
    EXPECT_FALSE(out.fallback[i]) << i;  // deferred is not the failed-solve fallback
    if (jam)
      EXPECT_TRUE(out.u[i].isApprox(braking_acceleration(agents[i].state.velocity, 1.0, 0.05))) << i;
    else
      EXPECT_LE((out.u[i] - ref.u[i]).norm(), 1e-6) << i;  // the pair's optimum, as without a budget
  }
}

TEST(SafetyFilterBudget, ADeferredCrowdFinishesOnLaterTicksFromTheMultipliersItReached) {
  // The same inputs tick after tick: each tick's cut solve hands its multipliers on,
  // so the crowd is answered within a few ticks, with the optimum it has without a budget.
  const WallMap walls(std::vector<Polygon>{});
  std::vector<BarrierAgent> agents;
  std::vector<Vec2> u_hat;
  jam_and_pair(40, agents, u_hat);
  SafetyFilter unbudgeted(walls, params());
  const FilterOutput ref = unbudgeted.filter(agents, u_hat);
  SafetyFilter filter(walls, six_readings());
  int ticks = 0;
  FilterOutput out;
  do {
    filter.filter(agents, u_hat, out);
    ++ticks;
  } while (out.stats.qp_deferred > 0 && ticks < 30);
  EXPECT_GT(ticks, 1);
  ASSERT_EQ(out.stats.qp_deferred, 0) << "still deferred after " << ticks << " ticks";
  EXPECT_EQ(out.stats.fast_solves, 2);
  for (std::size_t i = 0; i < agents.size(); ++i) {
    EXPECT_FALSE(out.deferred[i]);
    EXPECT_LE((out.u[i] - ref.u[i]).norm(), 1e-6) << i;
  }
}

TEST(SafetyFilterBudget, WithoutABudgetNoClockIsReadAndTheOrderIsTheComponentsOwn) {
  const WallMap walls(std::vector<Polygon>{});
  std::vector<BarrierAgent> agents;
  std::vector<Vec2> u_hat;
  jam_and_pair(40, agents, u_hat);
  SafetyFilterParams p = params();
  p.clock = counting_clock;  // a clock but no budget: never read
  SafetyFilter filter(walls, p);
  const std::uint64_t before = g_readings;
  const FilterOutput out = filter.filter(agents, u_hat);
  EXPECT_EQ(g_readings, before);
  EXPECT_EQ(out.stats.qp_deferred, 0);
  EXPECT_EQ(out.stats.fast_solves, 2);
}

TEST(SafetyFilterBudget, IpoptStoppedByItsTimeLimitIsDeferredNotBraked) {
  const WallMap walls(std::vector<Polygon>{});
  std::vector<BarrierAgent> agents;
  std::vector<Vec2> u_hat;
  jam_and_pair(40, agents, u_hat);
  IpoptQpSolver ipopt;
  SafetyFilter extractor(walls, params());
  (void)extractor.filter(agents, u_hat);
  QpProblem qp;
  extractor.extract(agents, u_hat, 0, qp);
  const QpResult cut = ipopt.solve(qp, 1e-6);  // no solve of 40 agents fits in a microsecond
  EXPECT_FALSE(cut.success);
  EXPECT_TRUE(cut.out_of_time) << cut.status;
  const QpResult whole = ipopt.solve(qp);  // the limit was this solve's only
  EXPECT_TRUE(whole.success) << whole.status;
  EXPECT_FALSE(whole.out_of_time);
}
