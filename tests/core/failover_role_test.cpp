// The rule every daemon of a fleet follows to decide which one commands
// (fleet/coordination/failover_role.hpp), and the robots' side of it: no plan of a
// replaced daemon's term is taken (SimulatedAgent::receive).
#include <gtest/gtest.h>

#include "fleet/coordination/failover_role.hpp"
#include "fleet/realtime/simulated_agent.hpp"

namespace fleet {
namespace {

constexpr double kPeriod = 0.05;

/// A daemon's decision at `t`, the robots' states (each just before its tick) heard.
FailoverEvent at(FailoverRole& r, double t) {
  r.robots_heard(t - 0.01);
  return r.update(t);
}

/// Both daemons hear each other every period from `from` to `to` (s), as long as each runs.
void exchange(FailoverRole& a, FailoverRole& b, double from, double to, bool a_runs = true, bool b_runs = true) {
  for (double t = from; t <= to + 1e-9; t += kPeriod) {
    const auto tick = static_cast<std::uint64_t>(t / kPeriod + 0.5);
    a.robots_heard(t - 0.01);  // the robots' states, each just before its tick
    b.robots_heard(t - 0.01);
    if (a_runs) at(a, t);
    if (b_runs) at(b, t);
    if (a_runs) b.heard("a", a.commanding(), a.term(), tick, t);
    if (b_runs) a.heard("b", b.commanding(), b.term(), tick, t);
  }
}

TEST(FailoverRole, APrimaryCommandsInTermOneAndItsStandbyIsWeaker) {
  FailoverRole a("a", true), b("b", false);
  exchange(a, b, 0.0, 5.0);
  EXPECT_TRUE(a.commanding());
  EXPECT_FALSE(b.commanding());
  EXPECT_EQ(a.term(), 1u);
  EXPECT_EQ(b.term(), 1u);
  EXPECT_GT(a.strength(), b.strength());
  EXPECT_EQ(b.commander(5.0), "a");
}

TEST(FailoverRole, AStandbyThatCannotHearTheCommanderDoesNotTakeOverWhileTheRobotsAreCommanded) {
  FailoverRole b("b", false);
  at(b, 0.0);
  // Past its grace, nobody heard: but the robots' states, each just before its tick,
  // say they received a command in the step before.
  for (int k = 80; k < 90; ++k) {
    b.robots_commanded(0.05 * k - 0.003);
    EXPECT_EQ(at(b, 0.05 * k), FailoverEvent::None) << "tick " << k;
  }
  // It never heard a steady commander: it waits until no robot has reported a command
  // for 10 periods (a robot's state can miss one by chance under loss).
  EXPECT_EQ(at(b, 0.05 * 91), FailoverEvent::None);
  EXPECT_EQ(at(b, 0.05 * 99), FailoverEvent::TookOver);
}

TEST(FailoverRole, AStandbyAloneWaitsOutItsStartupGraceThenCommands) {
  FailoverRole b("b", false);
  EXPECT_EQ(at(b, 0.0), FailoverEvent::None);
  EXPECT_EQ(at(b, 2.9), FailoverEvent::None) << "it takes over before discovery could find the primary";
  EXPECT_EQ(at(b, 3.1), FailoverEvent::TookOver);
  EXPECT_EQ(b.term(), 1u);
}

TEST(FailoverRole, TheStandbyTakesOverWhenThePrimaryFallsSilentInAHigherTermAndStronger) {
  FailoverRole a("a", true), b("b", false);
  exchange(a, b, 0.0, 5.0);
  const std::uint32_t primary_strength = a.strength();
  // (Its startup grace, 3 s, is long over.)
  // a is killed after 5.0: b hears nothing more.
  EXPECT_EQ(at(b, 5.0 + 0.06), FailoverEvent::None) << "within takeover_after";
  EXPECT_EQ(at(b, 5.0 + 0.20), FailoverEvent::TookOver);
  EXPECT_TRUE(b.commanding());
  EXPECT_EQ(b.term(), 2u);
  EXPECT_GT(b.strength(), primary_strength);
  EXPECT_NE(b.why().find("no diagnostics from 'a'"), std::string::npos) << b.why();
}

TEST(FailoverRole, AStoppedPrimaryThatComesBackStepsDownBeforeItCommandsAgain) {
  FailoverRole a("a", true), b("b", false);
  exchange(a, b, 0.0, 5.0);
  exchange(a, b, 5.05, 7.0, /*a_runs=*/false);  // a SIGSTOPped for 2 s; b takes over
  ASSERT_TRUE(b.commanding());
  ASSERT_EQ(b.term(), 2u);
  // a resumes: it reads what came meanwhile (the newest of b's diagnostics), then ticks.
  a.heard("b", true, b.term(), 0, 7.05);
  EXPECT_EQ(at(a, 7.05), FailoverEvent::SteppedDown) << "it commanded from 2 s old state";
  EXPECT_FALSE(a.commanding());
  EXPECT_NE(a.why().find("'b' commands in term 2"), std::string::npos) << a.why();
  at(b, 7.05);
  exchange(a, b, 7.1, 10.0);
  EXPECT_TRUE(b.commanding());
  EXPECT_FALSE(a.commanding());
  EXPECT_EQ(a.term(), b.term());
  EXPECT_LT(a.strength(), b.strength());
}

TEST(FailoverRole, ARestartedPrimaryMeetingTheNewCommanderStandsBy) {
  FailoverRole b("b", false);
  b.heard("a", true, 1, 0, 0.0);
  at(b, 0.0);
  at(b, 4.0);  // a gone since 0.0, grace over
  ASSERT_TRUE(b.commanding());
  ASSERT_EQ(b.term(), 2u);
  FailoverRole a2("a", true);  // a restarted: term 1, weaker than b's term 2 already
  EXPECT_LT(a2.strength(), b.strength());
  a2.update(10.0);
  a2.heard("b", true, 2, 0, 10.01);
  EXPECT_EQ(a2.update(10.05), FailoverEvent::SteppedDown);
  EXPECT_EQ(a2.term(), 2u);
  EXPECT_LT(a2.strength(), b.strength());
}

TEST(FailoverRole, RobotsOfAHigherTermMakeACommanderStepDownAndNobodyHeardMakesItResumeInANewTerm) {
  FailoverRole a("a", true);
  at(a, 0.0);
  a.robots_at(3);  // a successor commanded them, and is gone
  EXPECT_EQ(at(a, 0.05), FailoverEvent::SteppedDown);
  EXPECT_EQ(at(a, 0.20), FailoverEvent::None) << "just started: it listens out its startup grace first";
  EXPECT_EQ(at(a, 3.05), FailoverEvent::TookOver);
  EXPECT_EQ(a.term(), 4u) << "a term the robots take";
}

TEST(FailoverRole, TwoCommandersOfOneTermLeaveItToTheNameThatSortsFirst) {
  FailoverRole a("a", false), b("b", false);
  // Both lost the commander at once and took over in the same term.
  a.heard("c", true, 4, 0, 0.0);
  b.heard("c", true, 4, 0, 0.0);
  at(a, 0.0);
  at(b, 0.0);
  ASSERT_EQ(at(a, 3.5), FailoverEvent::TookOver);
  ASSERT_EQ(at(b, 3.5), FailoverEvent::TookOver);
  ASSERT_EQ(a.term(), b.term());
  a.heard("b", true, b.term(), 0, 3.55);
  b.heard("a", true, a.term(), 0, 3.55);
  EXPECT_EQ(at(a, 3.6), FailoverEvent::None);
  EXPECT_EQ(at(b, 3.6), FailoverEvent::SteppedDown);
}

TEST(FailoverRole, ACommanderThatWasStoppedButNotReplacedCarriesOn) {
  FailoverRole a("a", true), b("b", false);
  exchange(a, b, 0.0, 5.0);
  // A tick of 0.3 s: b took over meanwhile only if it heard nothing, and it heard
  // nothing from a; here b itself was slow too and did not.
  a.heard("b", false, 1, 0, 5.3);
  EXPECT_EQ(at(a, 5.3), FailoverEvent::None) << "nobody replaced it";
  EXPECT_TRUE(a.commanding());
}

TEST(FailoverRole, ACommanderSendsNothingFromATickThatOverranUntilItsPeerSpeaksAgain) {
  FailoverRole a("a", true), b("b", false);
  exchange(a, b, 0.0, 5.0);  // tick 100 ran at 5.0
  ASSERT_TRUE(a.commanding());
  EXPECT_TRUE(a.may_send(101, 5.05, kPeriod, 5.06)) << "an ordinary tick";
  EXPECT_FALSE(a.may_send(102, 5.10, kPeriod, 5.149)) << "its period is over (less the margin)";
  EXPECT_FALSE(a.may_send(103, 5.15, kPeriod, 5.16)) << "b has not spoken since tick 102: it may have taken over";
  b.heard("a", true, 1, 103, 5.16);
  a.heard("b", false, 1, 103, 5.17);  // b still stands by
  EXPECT_TRUE(a.may_send(104, 5.20, kPeriod, 5.21));
  EXPECT_EQ(a.fenced_ticks(), 2u);
  FailoverRole alone("c", true);
  alone.update(0.0);
  EXPECT_TRUE(alone.may_send(7, 0.35, kPeriod, 2.0)) << "nobody could have taken over";
  EXPECT_FALSE(b.may_send(104, 5.20, kPeriod, 5.21)) << "a standby sends nothing";
}

TEST(FailoverRole, ALockstepCommanderWaitsForItsStandbysTickButNotForADeadOne) {
  FailoverRole a("a", true);
  EXPECT_TRUE(a.standbys_reached(7, 0.0, 1.5)) << "alone: nobody to wait for";
  EXPECT_FALSE(a.heard_any());
  a.heard("b", /*commanding=*/false, 1, 6, 10.0);
  EXPECT_TRUE(a.heard_any());
  EXPECT_TRUE(a.standbys_reached(6, 10.1, 1.5));
  EXPECT_FALSE(a.standbys_reached(7, 10.1, 1.5)) << "b has not run tick 7 yet";
  a.heard("b", false, 1, 7, 10.2);
  EXPECT_TRUE(a.standbys_reached(7, 10.2, 1.5));
  EXPECT_FALSE(a.standbys_reached(8, 11.6, 1.5));
  EXPECT_TRUE(a.standbys_reached(8, 11.8, 1.5)) << "b silent for longer than the window: gone, not waited for";
  a.heard("c", /*commanding=*/true, 2, 3, 11.8);
  EXPECT_TRUE(a.standbys_reached(8, 11.8, 1.5)) << "a commander is no standby to wait for";
}

PlanCommand plan_at(std::uint64_t id, std::uint64_t anchor, const AgentState& s, std::uint32_t term) {
  PlanCommand c;
  c.plan = {id, anchor, Vec2(0.5, 0.0), anchor + 3};
  c.expected = s;
  c.state_tick = anchor;
  c.term = term;
  return c;
}

TEST(FailoverRole, ARobotTakesNoPlanOfAReplacedDaemonsTermAndDropsThoseItHeld) {
  SimulatedAgent robot({Vec2(0.0, 0.0), Vec2::Zero()}, 1.0, 0.5, kPeriod);
  robot.set_aligned();
  const AgentState rest{Vec2(0.0, 0.0), Vec2::Zero()};
  // The old commander's plan for step 2, buffered; then the new term's for step 3.
  ASSERT_EQ(robot.receive(plan_at(1, 2, rest, 1)), SimulatedAgent::Receipt::Taken);
  ASSERT_EQ(robot.receive(plan_at(1, 3, rest, 2)), SimulatedAgent::Receipt::Taken);
  EXPECT_EQ(robot.term(), 2u);
  EXPECT_EQ(robot.receive(plan_at(2, 2, rest, 1)), SimulatedAgent::Receipt::Fenced);
  EXPECT_EQ(robot.fenced(), 1u);
  robot.step();
  robot.step();
  robot.step();  // step 2: the term-1 plan was dropped, so the robot is still at rest
  EXPECT_EQ(robot.plan().id, 0u) << "it drove the replaced daemon's plan";
  EXPECT_TRUE(robot.at_rest());
  robot.step();  // step 3: the term-2 plan
  EXPECT_EQ(robot.plan().anchor, 3u);
  EXPECT_FALSE(robot.at_rest());
}

TEST(FailoverRole, AStandbyStoppedItselfCountsNoSilenceOfTheCommandersWhileItWasDeaf) {
  FailoverRole a("a", true), b("b", false);
  exchange(a, b, 0.0, 10.0);
  // b is stopped from 10.01 to 10.35: it hears nothing, and on resume the commander's
  // diagnostics of meanwhile are not yet delivered.
  b.deaf_for(0.34, 10.35);
  EXPECT_EQ(at(b, 10.35), FailoverEvent::None) << "it took its own stop for the commander's silence";
  EXPECT_EQ(at(b, 10.38), FailoverEvent::None) << "it did not listen after its stop";
  b.heard("a", true, 1, 207, 10.381);  // delivered: the commander lives
  EXPECT_EQ(at(b, 10.40), FailoverEvent::None);
  // The commander dies at 10.40 while b listens: b takes over as without a stop.
  EXPECT_EQ(at(b, 10.45), FailoverEvent::None);
  EXPECT_EQ(at(b, 10.50), FailoverEvent::TookOver);
  FailoverRole c("c", true), d("d", false);
  exchange(c, d, 0.0, 10.0);
  d.deaf_for(0.34, 10.35);  // the commander died during the stop: d takes over soon after it
  EXPECT_EQ(at(d, 10.40), FailoverEvent::None);
  EXPECT_EQ(at(d, 10.42), FailoverEvent::TookOver) << "0.07 s of silence, the stop not counted";
}

TEST(FailoverRole, AStandbyThatHearsNoRobotDoesNotTakeOver) {
  // A primary resumed from a stop as long as the participant lease has lost its peer and
  // the robots until rediscovery: no state says whether someone commands them, and it
  // could only command them from stale states. (A suite run: it took over 0.5 s after
  // stepping down, held the robots it did not hear as static obstacles, and two came
  // 0.15 m into each other under the commander it could not hear.)
  FailoverRole a("a", true), b("b", false);
  exchange(a, b, 0.0, 5.0);
  b.robots_heard(4.99);
  for (double t = 5.05; t < 8.0; t += kPeriod)
    EXPECT_EQ(b.update(t), FailoverEvent::None) << t << " s: it took over robots it does not hear";
  EXPECT_EQ(at(b, 8.0), FailoverEvent::TookOver) << "it hears the robots again, uncommanded";
}

}  // namespace
}  // namespace fleet
