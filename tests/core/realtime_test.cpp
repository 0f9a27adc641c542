#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>

#include "fleet/dynamics/double_integrator.hpp"
#include "fleet/realtime/command_validity.hpp"
#include "fleet/realtime/latency_log.hpp"
#include "fleet/realtime/possible_travel.hpp"
#include "fleet/realtime/sample_phase_lock.hpp"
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
  EXPECT_EQ(c.take_due(20.0), kMaxCatchUpSteps);  // suspended: at most the cap, then from now
  EXPECT_NEAR(c.next(), 20.0 + kDt, 1e-12);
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

TEST(SimulatedAgent, ACommandDrivesItsValidStepsThenTheAgentBrakes) {
  SimulatedAgent a({Vec2::Zero(), Vec2::Zero()}, 1.0, 0.5, kDt);
  EXPECT_EQ(a.step(), kNoCommandLag);  // nothing held yet: brake (at rest: stay)
  EXPECT_EQ(a.tick(), 1u);
  ASSERT_EQ(a.receive(Vec2(1.0, 0.0), 1, 2), SimulatedAgent::Receipt::Taken);  // steps 1 and 2
  EXPECT_EQ(a.step(), 0u);
  EXPECT_EQ(a.step(), 1u);  // the next state's command never came: ridden through once
  EXPECT_NEAR(a.state().velocity.x(), 2 * kDt, 1e-15);
  EXPECT_EQ(a.step(), kNoCommandLag);  // step 3 is past its validity: brake
  EXPECT_NEAR(a.state().velocity.x(), kDt, 1e-15);
  EXPECT_EQ(a.tick(), 4u);
}

TEST(SimulatedAgent, RealignsOnlyOnAnOffsetThatPersists) {
  SimulatedAgent a({Vec2::Zero(), Vec2::Zero()}, 1.0, 0.5, kDt);
  a.answered(0, 10);  // the first answer aligns
  EXPECT_EQ(a.tick(), 10u);
  for (int k = 0; k < 5; ++k) a.step();  // ticks 11 .. 15
  a.answered(14, 15);  // one state missed its tick: nothing moves
  a.answered(15, 15);
  a.answered(15, 16);
  a.answered(15, 16);
  EXPECT_EQ(a.tick(), 15u);
  a.answered(15, 16);  // the third in a row
  EXPECT_EQ(a.tick(), 16u);
  a.answered(16, 14);  // a restarted coordinator behind us
  a.answered(16, 14);
  a.answered(16, 14);
  EXPECT_EQ(a.tick(), 14u);
}

TEST(SimulatedAgent, TakesTheCoordinatorsTickNumbersWithItsHeldCommand) {
  SimulatedAgent a({Vec2::Zero(), Vec2::Zero()}, 1.0, 0.5, kDt);
  a.step();
  a.step();  // published states 0, 1, 2 on its own count
  ASSERT_EQ(a.receive(Vec2(1.0, 0.0), 0, 3), SimulatedAgent::Receipt::Taken);
  a.align(0, 40);  // the coordinator answered state 0 at its tick 40
  EXPECT_EQ(a.tick(), 42u);
  EXPECT_EQ(a.step(), 2u);  // the command (now for state 40, through 43) drives step 42
  EXPECT_EQ(a.step(), 3u);
  EXPECT_EQ(a.step(), kNoCommandLag);  // 44 is past it
  a.align(44, 44);  // answered at its own tick: nothing moves
  EXPECT_EQ(a.tick(), 45u);
  a.align(45, 44);  // a state sent just before a tick after one had been missed
  EXPECT_EQ(a.tick(), 44u);
  a.align(50, 3);   // ahead of the state it answered: ignored
  EXPECT_EQ(a.tick(), 44u);
}

TEST(SimulatedAgent, DropsInvalidAndOlderCommands) {
  SimulatedAgent a({Vec2::Zero(), Vec2::Zero()}, 1.0, 0.5, kDt);
  a.set_tick(10);
  EXPECT_EQ(a.receive(Vec2(40.0, 0.0), 10, 11), SimulatedAgent::Receipt::Invalid);  // beyond alpha
  EXPECT_EQ(a.receive(Vec2(std::nan(""), 0.0), 10, 11), SimulatedAgent::Receipt::Invalid);
  EXPECT_EQ(a.receive(Vec2(0.5, 0.0), 11, 12), SimulatedAgent::Receipt::Invalid);  // answers a future state
  EXPECT_EQ(a.receive(Vec2(0.5, 0.0), 10, 9), SimulatedAgent::Receipt::Invalid);
  EXPECT_EQ(a.receive(Vec2(0.5, 0.0), 10, 11), SimulatedAgent::Receipt::Taken);
  EXPECT_EQ(a.receive(Vec2(-0.5, 0.0), 9, 11), SimulatedAgent::Receipt::Older);
  EXPECT_EQ(a.step(), 0u);
  EXPECT_GT(a.state().velocity.x(), 0.0);
}

TEST(SimulatedAgent, NeverExceedsItsSpeedWhateverItIsCommanded) {
  SimulatedAgent a({Vec2::Zero(), Vec2::Zero()}, 1.0, 0.5, kDt);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> any(-1.0, 1.0);
  for (int k = 0; k < 2000; ++k) {
    a.receive(Vec2(any(rng), any(rng)).normalized(), a.tick(), a.tick() + 3);  // full-strength, random
    a.step();
    ASSERT_LE(a.state().velocity.norm(), 0.5 * (1 + 1e-9));
  }
}


TEST(PossibleTravel, BoundsEveryMotionWithinLimitsThenBrakingAndStopsGrowingAtRest) {
  const TravelLimits l{1.0, 0.5, kDt};
  const double drive = 3 * kDt;  // the validity of the commands it holds
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  double tightest = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    AgentState s{{0.0, 0.0}, {0.5 * unit(rng), 0.5 * unit(rng)}};
    s.velocity = s.velocity.norm() > 0.5 ? Vec2(s.velocity.normalized() * 0.5) : s.velocity;
    const double speed0 = s.velocity.norm();
    // Half the trials drive flat out along their velocity (the worst case), the rest at random.
    const Vec2 push = speed0 > 0 ? Vec2(s.velocity.normalized()) : Vec2(1.0, 0.0);
    const double stop = must_have_stopped_after(speed0, drive, l);
    for (int k = 1; k * kDt <= stop + 2.0; ++k) {
      const bool driving = (k - 1) * kDt < drive - 1e-12;
      const Vec2 wanted = trial % 2 ? Vec2(l.max_accel * Vec2(unit(rng), unit(rng)).normalized()) : Vec2(l.max_accel * push);
      const Vec2 u = driving ? within_limits(s.velocity, wanted, l.max_accel, l.max_speed, kDt)
                             : braking_acceleration(s.velocity, l.max_accel, kDt);
      s = integrate(s, u, kDt);
      const double bound = possible_travel(speed0, k * kDt, drive, l);
      ASSERT_LE(s.position.norm(), bound + 1e-9) << "trial " << trial << " step " << k;
      if (k * kDt >= stop) {
        EXPECT_NEAR(s.velocity.norm(), 0.0, 1e-9) << "at rest once it must be";
      }
      if (trial % 2 == 0) tightest = std::max(tightest, s.position.norm() / std::max(bound, 1e-12));
    }
    EXPECT_DOUBLE_EQ(possible_travel(speed0, stop + 5.0, drive, l), possible_travel(speed0, stop, drive, l));
  }
  EXPECT_GT(tightest, 0.95) << "the bound is that of the fastest motion, not a loose one";
  EXPECT_DOUBLE_EQ(possible_travel(0.0, 0.0, drive, l), 0.0);
  EXPECT_NEAR(possible_travel(0.5, 10.0, 0.0, l), 0.125 + 0.125 * kDt * kDt, 1e-12)
      << "v^2 / (2 alpha), and the last step's zero-order hold, with nothing to drive";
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
