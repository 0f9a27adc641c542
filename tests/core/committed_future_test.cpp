#include <gtest/gtest.h>

#include <random>

#include "fleet/geometry/segment.hpp"
#include "fleet/realtime/committed_future.hpp"
#include "fleet/realtime/plan_verifier.hpp"
#include "fleet/realtime/possible_futures.hpp"
#include "fleet/realtime/simulated_agent.hpp"

namespace fleet {
namespace {

constexpr double kDt = 0.05;
const RobotLimits kLimits{1.0, 0.5, kDt};

TEST(Future, IsExactlyWhatTheRobotDoes) {
  // The coordinator checks futures, the robot drives: they must be the same arithmetic.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> any(-1.0, 1.0);
  std::uniform_int_distribution<int> steps(1, 8);
  for (int trial = 0; trial < 200; ++trial) {
    SimulatedAgent robot({Vec2(any(rng), any(rng)), Vec2(0.3 * any(rng), 0.3 * any(rng))}, 1.0, 0.5, kDt);
    robot.set_aligned();
    robot.set_tick(100);
    const Plan p{1, 100, Vec2(any(rng), any(rng)).normalized(), 100 + static_cast<std::uint64_t>(steps(rng)) - 1};
    const Future f(100, robot.state(), p, kLimits, 0.2);
    ASSERT_EQ(robot.receive({p, robot.state(), 100, 0.0}), SimulatedAgent::Receipt::Taken);
    for (std::uint64_t t = 100; t < f.rest() + 5; ++t) {
      if (t <= f.rest()) {  // bit for bit
        ASSERT_EQ(robot.state().position, f.at(t).position) << "trial " << trial << " tick " << t;
        ASSERT_EQ(robot.state().velocity, f.at(t).velocity);
      } else {  // at rest: what rounding leaves of its speed is gone within a step
        ASSERT_LE((robot.state().position - f.at(t).position).norm(), 1e-12);
      }
      robot.step();
    }
    EXPECT_LE(f.at(f.rest()).velocity.norm(), 1e-9) << "a future ends at rest";
  }
}

/// The exact position of a future between ticks (its zero-order hold).
Vec2 between(const Future& f, std::uint64_t t, double tau) {
  const AgentState& s = f.at(t);
  return s.position + s.velocity * tau + 0.5 * tau * tau * f.acceleration(t);
}

TEST(Future, LeastGapNeverExceedsTheGapAtAnyInstant) {
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> any(-1.0, 1.0);
  for (int trial = 0; trial < 300; ++trial) {
    const Future a(10, {Vec2(any(rng), any(rng)), Vec2(0.4 * any(rng), 0.4 * any(rng))},
                   {1, 10, Vec2(any(rng), any(rng)).normalized(), 14}, kLimits, 0.2);
    const Future b(12, {Vec2(any(rng), any(rng)), Vec2(0.4 * any(rng), 0.4 * any(rng))},
                   {2, 12, Vec2(any(rng), any(rng)).normalized(), 13}, kLimits, 0.2);
    const double least = least_gap(a, b, kDt);
    double sampled = 1e9;
    for (std::uint64_t t = 12; t <= std::max(a.rest(), b.rest()) + 1; ++t)
      for (int k = 0; k <= 100; ++k) {
        const double tau = kDt * k / 100.0;
        sampled = std::min(sampled, (between(a, t, tau) - between(b, t, tau)).norm() - 0.4);
      }
    ASSERT_LE(least, sampled + 1e-12) << "trial " << trial;
    // And tight where it matters (their bounds overlap): less only by what the arcs can
    // leave their chords (and the sampling).
    if (a.bounds().overlaps(b.bounds())) {
      EXPECT_GE(least, sampled - 2.0 * kDt * kDt / 8.0 - 1e-4) << "trial " << trial;
    }
  }
}

TEST(Future, BoundsHoldItsDiscAtEveryInstantBetweenTicksToo) {
  // The verifier and the certificate skip pairs whose bounds are disjoint: the bounds
  // must hold the arcs, not only the tick positions (a pair of chaos seeds, l_corner:6
  // under envelope 47 and bursts 18, overlapped by 0.5 mm when they held only those).
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> any(-1.0, 1.0);
  for (int trial = 0; trial < 300; ++trial) {
    const Future f(0, {Vec2(any(rng), any(rng)), Vec2(0.5 * any(rng), 0.5 * any(rng))},
                   {1, 0, Vec2(any(rng), any(rng)).normalized(), 3 + static_cast<std::uint64_t>(trial % 9)}, kLimits,
                   0.2);
    for (std::uint64_t t = 0; t <= f.rest(); ++t)
      for (int k = 0; k <= 50; ++k) {
        const Vec2 p = between(f, t, kDt * k / 50.0);
        for (const Vec2& d : {Vec2(0.2, 0.0), Vec2(-0.2, 0.0), Vec2(0.0, 0.2), Vec2(0.0, -0.2)})
          ASSERT_TRUE(f.bounds().contains(p + d)) << "trial " << trial << " tick " << t << " k " << k;
      }
  }
}

TEST(Future, TouchingRobotsDrivingApartSidewaysAreClear) {
  // At rest and touching, one drives off at 45 degrees: the chord bound less the
  // sagitta is negative (a pair in a doorway, bursts seed 157, stayed stuck at a gap of
  // 0.0000 m for 250 s: every plan was refused); the exact least distance is the start's.
  const Future a(0, {Vec2(0.0, 0.0), Vec2::Zero()}, {1, 0, Vec2(-1.0, 1.0).normalized(), 4}, kLimits, 0.2);
  const Future b(0, {Vec2(0.4, 0.0), Vec2::Zero()}, Plan::none(), kLimits, 0.2);
  EXPECT_GE(least_gap(a, b, kDt), -1e-15);
  EXPECT_LE(least_gap(a, b, kDt), 1e-15);
  // Driving into it, the same way round, is not clear.
  const Future c(0, {Vec2(0.0, 0.0), Vec2::Zero()}, {1, 0, Vec2(1.0, 1.0).normalized(), 4}, kLimits, 0.2);
  EXPECT_LT(least_gap(c, b, kDt), -1e-4);
}

TEST(Future, DisjointBoundsAreAPositiveGap) {
  // Side by side, driving apart at full acceleration: the chord bound alone is below
  // the true gap by the arcs' sagitta; disjoint bounds say they never meet.
  const Future a(0, {Vec2(0.0, 0.0), Vec2::Zero()}, {1, 0, Vec2(-1.0, 0.0), 4}, kLimits, 0.2);
  const Future b(0, {Vec2(0.41, 0.0), Vec2::Zero()}, {2, 0, Vec2(1.0, 0.0), 4}, kLimits, 0.2);
  ASSERT_FALSE(a.bounds().overlaps(b.bounds()));
  EXPECT_GT(least_gap(a, b, kDt), 0.0);
  EXPECT_NEAR(least_gap(a, b, kDt), a.bounds().distance(b.bounds()), 1e-15);
}

TEST(Future, LeastWallGapNeverExceedsTheClearanceAtAnyInstant) {
  const WallMap walls({Polygon({{0.4, -2.0}, {2.0, -2.0}, {2.0, 2.0}, {0.4, 2.0}})});
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> any(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const Future f(0, {Vec2(-0.3 + 0.2 * any(rng), any(rng)), Vec2(0.5 * std::abs(any(rng)), 0.2 * any(rng))},
                   {1, 0, Vec2(any(rng), any(rng)).normalized(), 6}, kLimits, 0.2);
    const double least = least_wall_gap(f, walls, kDt);
    double sampled = 1e9;
    for (std::uint64_t t = 0; t <= f.rest(); ++t)
      for (int k = 0; k <= 20; ++k) sampled = std::min(sampled, walls.clearance(between(f, t, kDt * k / 20.0), 10.0) - 0.2);
    ASSERT_LE(least, sampled + 1e-12) << "trial " << trial;
  }
}

TEST(PossibleFutures, PredictsWhatTheRobotDoesWhenEveryPlanArrivesAndDropsWhatItCanNoLongerTake) {
  PossibleFutures f(kLimits, 0.2);
  SimulatedAgent robot({Vec2::Zero(), Vec2::Zero()}, 1.0, 0.5, kDt);
  robot.set_aligned();
  robot.set_tick(50);
  f.confirm(50, robot.state(), Plan::none());
  // Two plans, the second computed assuming the first is taken.
  const Plan p1{60, 50, Vec2(1.0, 0.0), 53};
  const AgentState e1 = f.predict(50);
  f.add(p1, e1);
  const AgentState e2 = f.predict(52);
  const Plan p2{61, 52, Vec2(0.0, 1.0), 55};
  f.add(p2, e2);
  EXPECT_EQ(f.futures().size(), 3u);
  robot.receive({p1, e1, 50, 0.0});
  robot.receive({p2, e2, 50, 0.0});
  for (int k = 0; k < 6; ++k) robot.step();
  EXPECT_EQ(robot.state().position, f.predict(56).position);
  // The robot reports at 51 that it did not take p1 (it never came): p2, computed for
  // the state p1 would have led to, can no longer be taken either.
  PossibleFutures g(kLimits, 0.2);
  g.confirm(50, {Vec2::Zero(), Vec2::Zero()}, Plan::none());
  g.add(p1, e1);
  g.add(p2, e2);
  g.confirm(51, {Vec2::Zero(), Vec2::Zero()}, Plan::none());
  EXPECT_EQ(g.pending(), 0u);
  EXPECT_EQ(g.futures().size(), 1u);
  // Reported on p1 at 51: p2 stays possible.
  PossibleFutures h(kLimits, 0.2);
  h.confirm(50, {Vec2::Zero(), Vec2::Zero()}, Plan::none());
  h.add(p1, e1);
  h.add(p2, e2);
  const Future on_p1(50, e1, p1, kLimits, 0.2);
  h.confirm(51, on_p1.at(51), p1);
  EXPECT_EQ(h.pending(), 1u);
  EXPECT_EQ(h.futures().size(), 2u);
}

TEST(PlanVerifier, ChecksAPlanAgainstEveryWayTheOthersMayMove) {
  const WallMap walls;
  PlanVerifier v(walls, kDt);
  // Robot 1 at rest 0.2 m from robot 0 (x = 0.6), with a pending plan that drives it
  // 0.16 m towards robot 0 (8 steps at alpha, then braking).
  PossibleFutures other(kLimits, 0.2);
  other.confirm(10, {Vec2(0.6, 0.0), Vec2::Zero()}, Plan::none());
  other.add({20, 10, Vec2(-1.0, 0.0), 17}, {Vec2(0.6, 0.0), Vec2::Zero()});
  PossibleFutures self(kLimits, 0.2);
  self.confirm(10, {Vec2::Zero(), Vec2::Zero()}, Plan::none());
  v.begin({&self, &other});
  const Future& current = self.futures().front();
  // Driving 0.06 m at it: clear of its rest future, not of its pending one.
  const Future towards(10, {Vec2::Zero(), Vec2::Zero()}, {21, 10, Vec2(1.0, 0.0), 14}, kLimits, 0.2);
  EXPECT_FALSE(v.admissible(0, towards, current));
  const Future away(10, {Vec2::Zero(), Vec2::Zero()}, {21, 10, Vec2(-1.0, 0.0), 14}, kLimits, 0.2);
  EXPECT_TRUE(v.admissible(0, away, current));
  // Once accepted, a later candidate of robot 1 is checked against it too.
  v.accept(0, away);
  const Future chase(10, {Vec2(0.6, 0.0), Vec2::Zero()}, {21, 10, Vec2(-1.0, 0.0), 30}, kLimits, 0.2);
  EXPECT_FALSE(v.admissible(1, chase, other.futures().front()));
}

TEST(PlanVerifier, ARobotAlreadyInsideAnotherMayOnlyGetOut) {
  // A joiner that appeared overlapping a robot at rest: no plan is clear, but one that
  // makes it no worse than staying (moving apart) is allowed; one going deeper is not.
  const WallMap walls;
  PlanVerifier v(walls, kDt);
  PossibleFutures a(kLimits, 0.2), b(kLimits, 0.2);
  a.confirm(0, {Vec2::Zero(), Vec2::Zero()}, Plan::none());
  b.confirm(0, {Vec2(0.3, 0.0), Vec2::Zero()}, Plan::none());
  v.begin({&a, &b});
  const Future out(0, {Vec2::Zero(), Vec2::Zero()}, {1, 0, Vec2(-1.0, 0.0), 3}, kLimits, 0.2);
  const Future in(0, {Vec2::Zero(), Vec2::Zero()}, {1, 0, Vec2(1.0, 0.0), 3}, kLimits, 0.2);
  EXPECT_TRUE(v.admissible(0, out, a.futures().front()));
  EXPECT_FALSE(v.admissible(0, in, a.futures().front()));
}

}  // namespace
}  // namespace fleet
