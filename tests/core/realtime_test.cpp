#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>

#include "fleet/dynamics/double_integrator.hpp"
#include "fleet/realtime/command_validity.hpp"
#include "fleet/realtime/latency_log.hpp"
#include "fleet/realtime/sample_phase_lock.hpp"
#include "fleet/realtime/possible_futures.hpp"
#include "fleet/realtime/simulated_agent.hpp"
#include "fleet/realtime/tick_schedule.hpp"

namespace fleet {
namespace {

constexpr double kDt = 0.05;

TEST(TickSchedule, OnTimeTicksFollowTheNominalClock) {
  TickSchedule s(kDt);
  s.start(10.0);
  for (int k = 0; k < 5; ++k) {
    const double t = s.scheduled();
    EXPECT_NEAR(t, 10.0 + k * kDt, 1e-12);
    EXPECT_FALSE(s.due(t - 0.0001));
    ASSERT_TRUE(s.due(t));
    const TickTiming tt = s.finish(t, t + 0.002);
    EXPECT_EQ(tt.tick, static_cast<std::uint64_t>(k));
    EXPECT_NEAR(tt.late_s, 0.0, 1e-12);
    EXPECT_FALSE(tt.overran);
  }
  EXPECT_EQ(s.ticks(), 5u);
  EXPECT_EQ(s.overruns(), 0u);
  EXPECT_EQ(s.on_time_ratio(), 1.0);
}

TEST(TickSchedule, AnOverrunSkipsWholePeriodsInsteadOfBursting) {
  TickSchedule s(kDt);
  s.start(0.0);
  s.finish(0.0, 0.001);                       // tick 0 on time
  const TickTiming slow = s.finish(0.05, 0.23);  // tick 1 ends 0.18 s later
  EXPECT_TRUE(slow.overran);
  // Periods 2 (0.10-0.15) and 3 (0.15-0.20) passed entirely: dropped; tick 4 is due now.
  EXPECT_EQ(slow.skipped, 2);
  EXPECT_EQ(s.next_tick(), 4u);
  EXPECT_NEAR(s.scheduled(), 0.20, 1e-12);
  EXPECT_TRUE(s.due(0.23));
  const TickTiming late = s.finish(0.23, 0.232);  // late by 0.03 s but done in its period
  EXPECT_NEAR(late.late_s, 0.03, 1e-12);
  EXPECT_FALSE(late.overran);
  EXPECT_EQ(s.ticks(), 3u);
  EXPECT_EQ(s.overruns(), 3u);                   // tick 1 and the two dropped periods
  EXPECT_NEAR(s.on_time_ratio(), 2.0 / 5.0, 1e-12);
}

TEST(TickSchedule, StartsEarlyOnlyWithEveryStateInAndWithinItsWindow) {
  TickSchedule s(kDt, 0.0125);
  s.start(0.0);
  s.finish(0.0, 0.001);  // tick 1 is due at 0.05
  EXPECT_FALSE(s.due(0.037, true)) << "before the window (from 0.0375 on)";
  EXPECT_FALSE(s.due(0.045, false)) << "a state of the period is missing";
  ASSERT_TRUE(s.due(0.045, true));
  const TickTiming early = s.finish(0.045, 0.046);
  EXPECT_NEAR(early.late_s, -0.005, 1e-12);
  EXPECT_FALSE(early.overran);
  // The grid does not move: tick 2 is due at 0.10, not 0.095.
  EXPECT_NEAR(s.scheduled(), 0.10, 1e-12);
  EXPECT_EQ(s.next_tick(), 2u);
  EXPECT_EQ(s.overruns(), 0u);
  TickSchedule never(kDt);  // no window: the grid only
  never.start(0.0);
  EXPECT_FALSE(never.due(-0.001, true));
}

TEST(SamplePhaseLock, StatesSettleJustBeforeTheTick) {
  // Coordinator ticks at k dt; the agent starts at a random phase; transport 0.7 ms;
  // the answer to each state arrives before the next sample, which it then moves.
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> phase(0.0, kDt);
  for (int trial = 0; trial < 40; ++trial) {
    const SamplePhaseLock lock(kDt, 0.002);
    double sample = 1.0 + phase(rng);
    double wait = 0.0;
    int missed_late = 0;
    for (int k = 0; k < 40; ++k) {
      const double arrival = sample + 0.0007;
      const double tick = std::ceil(arrival / kDt) * kDt;  // the first tick after arrival
      wait = tick - arrival;
      sample = lock.next_sample(sample, wait);
      missed_late += k >= 10 && wait > kDt / 2;
    }
    EXPECT_NEAR(wait, 0.002, 1e-4) << "trial " << trial;
    EXPECT_EQ(missed_late, 0) << "trial " << trial;  // settled, it never wraps round
  }
}

TEST(SamplePhaseLock, MovesTheShortWayRoundAtMostAQuarterPeriod) {
  const SamplePhaseLock lock(kDt, 0.002);
  EXPECT_NEAR(lock.next_sample(1.0), 1.0 + kDt, 1e-12);  // no report: plain period
  EXPECT_NEAR(lock.next_sample(1.0, 0.012), 1.0 + kDt + 0.005, 1e-12);
  EXPECT_NEAR(lock.next_sample(1.0, 0.035), 1.0 + kDt - 0.0085, 1e-12);  // 17 ms earlier is shorter
  EXPECT_NEAR(lock.next_sample(1.0, 0.0495), 1.0 + kDt - 0.00125, 1e-12);  // just missed a tick
  EXPECT_NEAR(lock.next_sample(1.0, 0.026), 1.0 + kDt + 0.012, 1e-12);
  EXPECT_NEAR(lock.next_sample(1.0, 0.2), 1.0 + kDt - 0.001, 1e-12);  // a late tick: modulo the period
  EXPECT_NEAR(lock.next_sample(1.0, std::nan("")), 1.0 + kDt, 1e-12);
}

TEST(SamplePhaseLock, AStateAPeriodEarlyForItsOwnTickMovesLaterUntilItIsJustInTime) {
  // Answered by its own tick after waiting a period and 2 ms, a state came a period
  // early: modulo the period that looks on time (no correction, a period of latency
  // for ever); taken as it is, the samples move later, a quarter period at a time,
  // until the wait is the target.
  const SamplePhaseLock lock(kDt, 0.002);
  EXPECT_NEAR(lock.next_sample(1.0, kDt + 0.002), 1.0 + kDt, 1e-12);           // another tick's answer
  EXPECT_NEAR(lock.next_sample(1.0, kDt + 0.002, true), 1.0 + 1.25 * kDt, 1e-12);  // its own: later
  EXPECT_NEAR(lock.next_sample(1.0, 0.012, true), 1.0 + kDt + 0.005, 1e-12);    // small errors as before
  EXPECT_NEAR(lock.next_sample(1.0, -0.004, true), 1.0 + kDt - 0.003, 1e-12);   // in after its tick: earlier
  // On a fixed grid (ticks at multiples of dt, a state arriving 1 ms after its sample)
  // the wait converges to the target from a period early.
  double sample = 0.0 - kDt - 0.003 + 0.0;  // the state of tick 0, a period early
  double wait = 0.0;
  for (int k = 0; k < 40; ++k) {
    const double tick = k * kDt;
    wait = tick - (sample + 0.001);
    sample = lock.next_sample(sample, wait, true);
  }
  EXPECT_NEAR(wait, 0.002, 1e-6);
}

TEST(SampleClock, CatchesUpLateStepsThenStartsAgainAfterASuspension) {
  SampleClock c(kDt, 0.002);
  c.start(10.0);
  EXPECT_EQ(c.take_due(10.0 + 0.5 * kDt), 0);
  EXPECT_EQ(c.take_due(10.0 + kDt), 1);
  EXPECT_NEAR(c.next(), 10.0 + 2 * kDt, 1e-12);
  EXPECT_EQ(c.take_due(10.0 + 4.5 * kDt), 3);  // late by 2.5 periods: steps 2, 3, 4
  EXPECT_NEAR(c.next(), 10.0 + 5 * kDt, 1e-12);
  c.correct(0.012);  // the newest state waited 10 ms too long: the next sample moves later
  EXPECT_NEAR(c.next(), 10.0 + 5 * kDt + 0.005, 1e-12);
  const double woke = 10.0 + 5 * kDt + (kMaxCatchUpSteps + 100) * kDt;
  EXPECT_EQ(c.take_due(woke), kMaxCatchUpSteps);  // suspended: at most the cap, then from now
  EXPECT_NEAR(c.next(), woke + kDt, 1e-12);
}

TEST(CommandValidity, FollowsTheWorstRecentLagWithinItsBounds) {
  CommandValidityParams p;
  p.window = 5;
  CommandValidity v(p);
  EXPECT_EQ(v.steps(), 2);  // nothing reported: ride through one late command
  for (int k = 0; k < 5; ++k) v.report(0);
  EXPECT_EQ(v.steps(), 2);
  EXPECT_NEAR(v.delay(kDt), kDt, 1e-15);
  v.report(2);  // a command two steps old drove a step: L = 1 + 2 + 1
  EXPECT_EQ(v.steps(), 4);
  v.report(kNoCommandLag);
  EXPECT_EQ(v.steps(), 4);  // bounded
  for (int k = 0; k < 5; ++k) v.report(0);
  EXPECT_EQ(v.steps(), 2);  // forgotten after the window
  EXPECT_NEAR(v.delay(kDt), kDt, 1e-15);
}

TEST(WithinLimits, NeverExceedsAccelerationOrSpeedAndKeepsAdmissibleCommands) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> any(-5.0, 5.0), ang(0.0, 2 * M_PI), frac(0.0, 1.0);
  const double alpha = 1.0, v_max = 0.5;
  for (int k = 0; k < 5000; ++k) {
    const double th = ang(rng);
    const Vec2 v = v_max * frac(rng) * Vec2(std::cos(th), std::sin(th));
    const Vec2 u(any(rng), any(rng));
    const Vec2 w = within_limits(v, u, alpha, v_max, kDt);
    ASSERT_LE(w.norm(), alpha * (1 + 1e-12));
    ASSERT_LE((v + w * kDt).norm(), v_max * (1 + 1e-9));
    if (u.norm() <= alpha && (v + u * kDt).norm() <= v_max) {
      ASSERT_EQ(w, u);  // admissible: untouched
    }
  }
  // A forged command of 40 m/s^2 straight ahead at full speed: the speed stays at 0.5.
  const Vec2 w = within_limits(Vec2(0.5, 0.0), Vec2(40.0, 0.0), alpha, v_max, kDt);
  EXPECT_LE((Vec2(0.5, 0.0) + w * kDt).norm(), v_max);
  EXPECT_GT(w.x(), -1e-9);  // not braking either: the nearest admissible command
  // Already too fast (a restarted agent, a bad start): slowed as fast as alpha allows.
  const Vec2 slow = within_limits(Vec2(0.9, 0.0), Vec2(1.0, 0.0), alpha, v_max, kDt);
  EXPECT_NEAR(slow.x(), -alpha, 1e-12);
  EXPECT_TRUE(is_finite(within_limits(Vec2(0.1, 0.0), Vec2(std::nan(""), 0.0), alpha, v_max, kDt)));
}

PlanCommand plan_at(std::uint64_t id, std::uint64_t anchor, const Vec2& u, std::uint64_t last,
                    const AgentState& expected, std::uint64_t state_tick) {
  return {{id, anchor, u, last}, expected, state_tick, 0.0};
}

TEST(SimulatedAgent, APlanDrivesFromItsAnchorThroughItsLastStepThenBrakes) {
  SimulatedAgent a({Vec2::Zero(), Vec2::Zero()}, 1.0, 0.5, kDt);
  a.set_aligned();
  EXPECT_EQ(a.step(), kNoCommandLag);  // nothing held yet: brake (at rest: stay)
  EXPECT_EQ(a.tick(), 1u);
  ASSERT_EQ(a.receive(plan_at(1, 1, Vec2(1.0, 0.0), 2, a.state(), 1)), SimulatedAgent::Receipt::Taken);
  EXPECT_EQ(a.step(), 0u);  // taken at its anchor
  EXPECT_EQ(a.step(), 1u);  // its second step
  EXPECT_NEAR(a.state().velocity.x(), 2 * kDt, 1e-15);
  EXPECT_EQ(a.step(), kNoCommandLag);  // step 3 is past it: brake
  EXPECT_NEAR(a.state().velocity.x(), kDt, 1e-15);
  EXPECT_EQ(a.tick(), 4u);
  EXPECT_EQ(a.plan().id, 1u);
}

TEST(SimulatedAgent, TakesAPlanOnlyAtItsAnchorAndFromTheStateItWasComputedFor) {
  SimulatedAgent a({Vec2::Zero(), Vec2(0.1, 0.0)}, 1.0, 0.5, kDt);
  a.set_aligned();
  a.set_tick(10);
  const AgentState here = a.state();
  // Computed for another state: never taken, it brakes on its (empty) plan instead.
  AgentState elsewhere = here;
  elsewhere.position.x() += 1e-6;
  ASSERT_EQ(a.receive(plan_at(5, 10, Vec2(1.0, 0.0), 12, elsewhere, 10)), SimulatedAgent::Receipt::Taken);
  EXPECT_EQ(a.step(), kNoCommandLag);
  EXPECT_EQ(a.missed(), 1u);
  EXPECT_LT(a.state().velocity.x(), 0.1);
  // Anchored later: held until then, and taken there only from the state it expects.
  AgentState at12 = a.state();
  at12 = integrate(at12, braking_acceleration(at12.velocity, 1.0, kDt), kDt);
  ASSERT_EQ(a.receive(plan_at(6, 12, Vec2(0.0, 1.0), 14, at12, 11)), SimulatedAgent::Receipt::Taken);
  EXPECT_EQ(a.step(), kNoCommandLag);  // step 11: still braking
  EXPECT_EQ(a.step(), 0u);             // step 12: the plan
  EXPECT_EQ(a.plan().id, 6u);
  EXPECT_GT(a.state().velocity.y(), 0.0);
  // A plan whose anchor has passed is late.
  EXPECT_EQ(a.receive(plan_at(7, 12, Vec2(1.0, 0.0), 20, a.state(), 12)), SimulatedAgent::Receipt::Late);
}

TEST(SimulatedAgent, TheNewestPlanAnchoredHereWins) {
  SimulatedAgent a({Vec2::Zero(), Vec2::Zero()}, 1.0, 0.5, kDt);
  a.set_aligned();
  ASSERT_EQ(a.receive(plan_at(3, 0, Vec2(1.0, 0.0), 5, a.state(), 0)), SimulatedAgent::Receipt::Taken);
  ASSERT_EQ(a.receive(plan_at(4, 0, Vec2(-1.0, 0.0), 5, a.state(), 0)), SimulatedAgent::Receipt::Taken);
  ASSERT_EQ(a.receive(plan_at(2, 0, Vec2(0.0, 1.0), 5, a.state(), 0)), SimulatedAgent::Receipt::Taken);
  a.step();
  EXPECT_EQ(a.plan().id, 4u);
  EXPECT_LT(a.state().velocity.x(), 0.0);
}

TEST(SimulatedAgent, AlignsToTheCoordinatorsTicksOnceAndLaterOnlyAtRest) {
  SimulatedAgent a({Vec2::Zero(), Vec2::Zero()}, 1.0, 0.5, kDt);
  a.step();
  a.step();  // published states 0, 1, 2 on its own count
  // The coordinator answered state 0 at its tick 40, after it had waited a period and
  // 3 ms there: it belonged to tick 39. It aligns to the coordinator's ticks; the plan
  // was computed in its old numbering, where step 41 is another step: not taken.
  EXPECT_EQ(a.receive({{40, 41, Vec2(1.0, 0.0), 43}, a.state(), 0, kDt + 0.003}), SimulatedAgent::Receipt::Late);
  EXPECT_EQ(a.tick(), 41u);
  EXPECT_EQ(a.numbering(), 1u);
  // The next, computed from its state of tick 41 in the new numbering, is.
  ASSERT_EQ(a.receive({{41, 41, Vec2(1.0, 0.0), 43}, a.state(), 41, 0.0, 1}), SimulatedAgent::Receipt::Taken);
  EXPECT_EQ(a.step(), 0u);  // the plan, from its anchor
  EXPECT_EQ(a.tick(), 42u);
  // Moving: an offset that persists does not renumber it (that would move it in time).
  for (int k = 0; k < 4; ++k) a.answered(a.tick(), a.tick() + 2);
  EXPECT_EQ(a.tick(), 42u);
  // At rest with nothing left to drive, a small offset is how late its states come: it
  // stays; a large one is another numbering (a restarted coordinator): it takes it.
  for (int k = 0; k < 40; ++k) a.step();
  ASSERT_TRUE(a.at_rest());
  const std::uint64_t t = a.tick();
  for (int k = 0; k < 2 * SimulatedAgent::kRealignAfter; ++k) a.answered(t, t + 5);
  EXPECT_EQ(a.tick(), t);
  EXPECT_EQ(a.numbering(), 1u);
  for (int k = 0; k < SimulatedAgent::kRealignAfter; ++k) a.answered(t, t + 30);
  EXPECT_EQ(a.tick(), t + 30);
  EXPECT_EQ(a.numbering(), 2u) << "its states say they are in another numbering";
  EXPECT_EQ(SimulatedAgent({Vec2::Zero(), Vec2::Zero()}, 1.0, 0.5, kDt).tick_of_state(40, 2.5 * kDt), 38u);
}

TEST(SimulatedAgent, TakesOnlyPlansOfTheNumberingItIsIn) {
  // Renumbered backwards (at rest, a coordinator 30 ticks behind it), its ticks 20-30
  // come round again: a late copy of a plan anchored there in the old numbering, which
  // the coordinator settled as not taken when it heard of those ticks, must not be.
  SimulatedAgent a({Vec2::Zero(), Vec2::Zero()}, 1.0, 0.5, kDt);
  a.set_aligned();
  a.set_tick(50);
  const PlanCommand old{{20, 25, Vec2(1.0, 0.0), 27}, a.state(), 19, 0.0, 0};
  for (int k = 0; k < SimulatedAgent::kRealignAfter; ++k) a.answered(50, 20);
  ASSERT_EQ(a.tick(), 20u);
  ASSERT_EQ(a.numbering(), 1u);
  EXPECT_EQ(a.receive(old), SimulatedAgent::Receipt::Late);
  PlanCommand now = old;
  now.numbering = 1;
  now.state_tick = 20;
  EXPECT_EQ(a.receive(now), SimulatedAgent::Receipt::Taken);
  for (int k = 0; k < 6; ++k) a.step();
  EXPECT_EQ(a.plan().id, 20u) << "the plan of its numbering, at its anchor";
}

TEST(PossibleFutures, AReportInANewerNumberingSettlesThePlansOfTheOlderOne) {
  PossibleFutures f({1.0, 0.5, kDt}, 0.2);
  const AgentState rest{Vec2::Zero(), Vec2::Zero()};
  f.confirm(50, rest, Plan::none(), 0);
  f.add({51, 55, Vec2(1.0, 0.0), 57}, rest, 0);
  EXPECT_EQ(f.pending(), 1u);
  f.confirm(20, rest, Plan::none(), 1);  // renumbered: ticks 20-55 come round again
  EXPECT_EQ(f.pending(), 0u) << "a robot takes only plans of the numbering it is in";
  f.add({52, 25, Vec2(1.0, 0.0), 27}, rest, 1);
  f.confirm(21, rest, Plan::none(), 1);
  EXPECT_EQ(f.pending(), 1u);
}

TEST(SimulatedAgent, DropsInvalidPlans) {
  SimulatedAgent a({Vec2::Zero(), Vec2::Zero()}, 1.0, 0.5, kDt);
  a.set_aligned();
  a.set_tick(10);
  EXPECT_EQ(a.receive(plan_at(1, 10, Vec2(40.0, 0.0), 11, a.state(), 10)), SimulatedAgent::Receipt::Invalid);
  EXPECT_EQ(a.receive(plan_at(1, 10, Vec2(std::nan(""), 0.0), 11, a.state(), 10)), SimulatedAgent::Receipt::Invalid);
  EXPECT_EQ(a.receive(plan_at(1, 10, Vec2(0.5, 0.0), 9, a.state(), 10)), SimulatedAgent::Receipt::Invalid);
  AgentState nan_state = a.state();
  nan_state.velocity.x() = std::nan("");
  EXPECT_EQ(a.receive(plan_at(1, 10, Vec2(0.5, 0.0), 11, nan_state, 10)), SimulatedAgent::Receipt::Invalid);
  EXPECT_EQ(a.receive(plan_at(1, 10, Vec2(0.5, 0.0), 11, a.state(), 10)), SimulatedAgent::Receipt::Taken);
  EXPECT_EQ(a.step(), 0u);
  EXPECT_GT(a.state().velocity.x(), 0.0);
}

TEST(SimulatedAgent, RefusesAPlanThatWouldTakeItIntoAWall) {
  // A wall 0.1 m from a robot of radius 0.2 at rest: a plan driving at it at full
  // authority for 8 steps (0.08 m) and braking (0.08 m more) would reach it; the robot
  // refuses it and keeps its current plan (at rest), whatever the coordinator sent.
  const WallMap walls({Polygon({{0.3, -1.0}, {1.0, -1.0}, {1.0, 1.0}, {0.3, 1.0}})});
  SimulatedAgent a({Vec2::Zero(), Vec2::Zero()}, 1.0, 0.5, kDt);
  a.set_aligned();
  a.set_walls(&walls, 0.2);
  ASSERT_EQ(a.receive(plan_at(1, 0, Vec2(1.0, 0.0), 7, a.state(), 0)), SimulatedAgent::Receipt::Taken);
  a.step();
  EXPECT_EQ(a.refused(), 1u);
  EXPECT_EQ(a.state().position, Vec2::Zero());
  // Away from it is fine.
  ASSERT_EQ(a.receive(plan_at(2, 1, Vec2(-1.0, 0.0), 7, a.state(), 1)), SimulatedAgent::Receipt::Taken);
  a.step();
  EXPECT_EQ(a.plan().id, 2u);
}

TEST(SimulatedAgent, NeverExceedsItsSpeedWhateverItIsCommanded) {
  SimulatedAgent a({Vec2::Zero(), Vec2::Zero()}, 1.0, 0.5, kDt);
  a.set_aligned();
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> any(-1.0, 1.0);
  for (int k = 0; k < 2000; ++k) {
    a.receive(plan_at(k + 1, a.tick(), Vec2(any(rng), any(rng)).normalized(), a.tick() + 3, a.state(), a.tick()));
    a.step();
    ASSERT_LE(a.state().velocity.norm(), 0.5 * (1 + 1e-9));
  }
}

}  // namespace
}  // namespace fleet

TEST(LatencyLog, RoundTripsBothColumnsAndReadsTheOneColumnFormat) {
  const std::string path = ::testing::TempDir() + "/latency_log_test.txt";
  const std::vector<fleet::LatencySample> written{{0.0031, 0.0020}, {0.052, 0.049}};
  ASSERT_TRUE(fleet::write_latency_log(path, written));
  std::vector<fleet::LatencySample> read;
  fleet::read_latency_log(path, read);
  ASSERT_EQ(read.size(), 2u);
  EXPECT_DOUBLE_EQ(read[1].latency, 0.052);
  EXPECT_DOUBLE_EQ(read[1].state_wait, 0.049);

  std::ofstream(path) << "0.004\n0.005\nnot-a-number\n0.006\n";
  read.clear();
  fleet::read_latency_log(path, read);
  ASSERT_EQ(read.size(), 2u) << "a malformed line ends the read";
  EXPECT_DOUBLE_EQ(read[0].latency, 0.004);
  EXPECT_DOUBLE_EQ(read[0].state_wait, 0.0);
  std::remove(path.c_str());
}
