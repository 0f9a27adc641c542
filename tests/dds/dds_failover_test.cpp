// A primary and a standby daemon over DDS, real time (docs/operations.md, "A standby
// daemon"): the primary killed (kill -9) or stopped (SIGSTOP for 2 s) mid-run, and the
// standby takes over without a robot braking. Verdicts from the measured states; the
// gaps between commands from what each agent reports hearing. Lockstep too: the run
// through a takeover equals the in-process simulator, secured too. Domains 175-183; alone
// (RUN_SERIAL): wall-clock timing.
#include "dds_test_support.hpp"
#include "fleet/metrics/measured_safety.hpp"
#include "fleet/sim/simulator.hpp"

#include <csignal>
#include <cstdio>

using namespace fleet;
using namespace fleet::test;

namespace {

struct FailoverRun {
  bool arrived = false;
  double makespan = -1.0;
  MeasuredSafety measured;
  std::uint64_t largest_gap = 0;  ///< steps, over every agent
  std::string gap_agent, commander;
  std::uint32_t term = 0, lowest_agent_term = 0;
  std::string logs;
};

enum class Fault { None, Kill, Stop, StandbyStops };

std::string describe(const MeasuredSafety& m) {
  return "min separation " + std::to_string(m.min_separation) + " m (" + m.closest_pair + "), min wall clearance " +
         std::to_string(m.min_wall_clearance) + " m (" + m.closest_wall + ")";
}

/// `file` in real time with a standby; the fault hits the primary `at_s` seconds in.
FailoverRun run_with_standby(const std::string& file, int domain, const std::string& logs, Fault fault, double at_s) {
  const Scenario s = load_scenario(file);
  FleetRunOptions o = options(file, domain, logs, /*lockstep=*/false);
  o.standby = true;
  FleetRun run(s, o);
  run.start_all();
  FailoverRun out;
  out.logs = logs;
  // The fleet's first commands start the clock of the fault.
  run.poll_until([&] { return !run.commander().empty() && run.timing().ticks > 0; }, 60.0);
  // Recording meanwhile (a poll returns at the first sample; this waits out the clock).
  auto record_for = [&](double seconds) { run.poll_until([] { return false; }, seconds); };
  if (fault != Fault::None) {
    record_for(at_s);
    if (fault == Fault::Kill) {
      run.signal_daemon(SIGKILL);
    } else if (fault == Fault::StandbyStops) {
      for (int k = 0; k < 3; ++k) {  // the standby stopped for 0.3 s, three times 2 s apart
        run.signal_standby(SIGSTOP);
        record_for(0.3);
        run.signal_standby(SIGCONT);
        record_for(2.0);
      }
    } else {
      run.signal_daemon(SIGSTOP);
      record_for(2.0);
      run.signal_daemon(SIGCONT);
    }
  }
  out.arrived = run.poll_until([&] { return run.all_arrived(); }, s.run.time_limit + 20.0);
  // A while more: a primary that came back would show itself now.
  record_for(1.0);
  run.settle();
  out.measured = run.measured();
  out.makespan = out.measured.makespan;
  out.commander = run.commander();
  out.term = run.commander_term();
  out.lowest_agent_term = UINT32_MAX;
  for (std::size_t i = 0; i < s.agents.size(); ++i) {
    if (run.largest_command_gap(i) > out.largest_gap) {
      out.largest_gap = run.largest_command_gap(i);
      out.gap_agent = s.agents[i].id;
    }
    out.lowest_agent_term = std::min(out.lowest_agent_term, run.agent_term(i));
  }
  run.shutdown();
  return out;
}

/// The agents' logs (one file each, agent_ID.log), concatenated.
std::string agent_logs(const Scenario& s, const std::string& logs) {
  std::string all;
  for (const AgentSpec& a : s.agents) all += read_text(logs + "/agent_" + a.id + ".log");
  return all;
}

void expect_taken_over_safely(const Scenario& s, const FailoverRun& r) {
  EXPECT_TRUE(r.arrived) << "logs in " << r.logs;
  EXPECT_EQ(r.measured.collisions, 0) << describe(r.measured) << "; logs in " << r.logs;
  EXPECT_EQ(r.commander, "fleet_standby") << "logs in " << r.logs;
  EXPECT_EQ(r.term, 2u);
  EXPECT_EQ(r.lowest_agent_term, 2u) << "an agent never took the new commander's commands";
  const std::string agents = agent_logs(s, r.logs);
  EXPECT_EQ(agents.find("no command for"), std::string::npos) << "an agent braked for want of commands; logs in "
                                                              << r.logs;
  EXPECT_LE(r.largest_gap, 3u) << r.gap_agent << " went " << r.largest_gap << " steps between commands; logs in "
                               << r.logs;
  EXPECT_NE(read_text(r.logs + "/standby.log").find("took over command in term 2"), std::string::npos);
}

/// `name` undisturbed, then with the primary killed (SIGKILL) 40 % into the run.
void expect_kill_mid_run_is_seamless(const std::string& name, int calm_domain, int kill_domain) {
  const std::string file = scenario_path(name);
  const Scenario s = load_scenario(file);
  const FailoverRun calm = run_with_standby(file, calm_domain, scratch_dir("failover_calm_" + name), Fault::None, 0.0);
  ASSERT_TRUE(calm.arrived) << "logs in " << calm.logs;
  EXPECT_EQ(calm.measured.collisions, 0) << describe(calm.measured);
  // A standby replaces a commander it does not hear for 70 ms, whatever the reason: one
  // clean-clone run saw that in an undisturbed run, with no overrun in the primary's log
  // (not yet explained: docs/operations.md, "A standby daemon"). Safe, but said.
  // Its likely cause, a standby that was itself starved taking that for the commander's
  // silence, is fixed and has its own test (AStandbyThatWasStoppedItself...).
  if (calm.commander != "fleet_daemon")
    std::printf("%s undisturbed: the standby took command (%s, term %u); logs in %s\n", name.c_str(),
                calm.commander.c_str(), calm.term, calm.logs.c_str());
  const double at = 0.4 * calm.makespan;
  const FailoverRun killed = run_with_standby(file, kill_domain, scratch_dir("failover_kill_" + name), Fault::Kill, at);
  expect_taken_over_safely(s, killed);
  // Real-time runs of one scenario differ by up to 30 % on their own here (undisturbed,
  // five runs each: doorway_8 28.8-37.6 s, hallway_10 31.7-36.95 s); the 5 % bound is
  // checked in virtual time (ChaosStandby; fleet_chaos run service/scenarios/hallway_10.yaml
  // --standby --kill-primary 13: 32.20 s, as without the kill), this one only catches a
  // takeover that costs the fleet its progress.
  EXPECT_LE(killed.makespan, 1.5 * calm.makespan) << "undisturbed " << calm.makespan << " s";
  std::printf("%s: makespan %.2f s undisturbed, %.2f s with the primary killed at %.1f s; largest command gap "
              "%llu steps (%s)\n",
              name.c_str(), calm.makespan, killed.makespan, at, static_cast<unsigned long long>(killed.largest_gap),
              killed.gap_agent.c_str());
}

}  // namespace

TEST_F(DdsTest, KillingThePrimaryMidRunLetsTheStandbyTakeOverWithoutARobotBraking) {
  expect_kill_mid_run_is_seamless("doorway_8", 175, 176);
}

TEST_F(DdsTest, KillingThePrimaryOfAHallwayMidRunLetsTheStandbyTakeOverWithoutARobotBraking) {
  expect_kill_mid_run_is_seamless("hallway_10", 179, 180);
}

// A standby that was itself stopped (SIGSTOP 0.3 s, three times; domain 183) heard
// nothing meanwhile, and its DDS threads deliver what came only after it resumes: that is
// no silence of the commander's. Before FailoverRole::deaf_for it took command from the
// live primary on every resume ("no diagnostics from 'fleet_daemon' for 0.34 s", 3 of 3
// runs), and the primary took it back 2 s later.
TEST_F(DdsTest, AStandbyThatWasStoppedItselfTakesNoCommandFromALivePrimary) {
  const std::string file = scenario_path("doorway_8");
  const Scenario s = load_scenario(file);
  const FailoverRun r = run_with_standby(file, 183, scratch_dir("failover_standby_stops"), Fault::StandbyStops, 5.0);
  EXPECT_TRUE(r.arrived) << "logs in " << r.logs;
  EXPECT_EQ(r.measured.collisions, 0) << describe(r.measured);
  EXPECT_EQ(r.commander, "fleet_daemon") << "logs in " << r.logs;
  EXPECT_EQ(r.term, 1u);
  const std::string standby = read_text(r.logs + "/standby.log");
  EXPECT_EQ(standby.find("took over"), std::string::npos) << "logs in " << r.logs;
  EXPECT_NE(standby.find("did not run for"), std::string::npos) << "its stops went unnoticed; logs in " << r.logs;
  EXPECT_EQ(agent_logs(s, r.logs).find("no command for"), std::string::npos) << "logs in " << r.logs;
}

TEST_F(DdsTest, AStoppedPrimaryThatComesBackStepsDownAndCommandsNobody) {
  const std::string file = scenario_path("doorway_8");
  const Scenario s = load_scenario(file);
  const FailoverRun stopped = run_with_standby(file, 177, scratch_dir("failover_stop"), Fault::Stop, 5.0);
  expect_taken_over_safely(s, stopped);
  const std::string primary = read_text(stopped.logs + "/daemon.log");
  EXPECT_NE(primary.find("stepped down to standby"), std::string::npos) << "logs in " << stopped.logs;
  // Its commands after it came back reached no agent: ownership kept them away, and an
  // agent that had received one would have refused it (its term) and said so.
  EXPECT_EQ(agent_logs(s, stopped.logs).find("(a daemon that was replaced)"), std::string::npos)
      << "logs in " << stopped.logs;
}

namespace {
enum class Stopped { Daemon, FirstAgent };
struct StoppedRun {
  bool arrived = false;
  MeasuredSafety measured;
};
/// `name` (a scenario of service/scenarios), `who` SIGSTOPped for 2.5 s once the run is
/// under way (real time: 60 daemon ticks; lockstep: agent 0's tick 40), then run to the end.
StoppedRun run_with_a_stop(const std::string& name, int domain, const std::string& dir, bool lockstep, Stopped who) {
  const std::string file = scenario_path(name);
  const Scenario s = load_scenario(file);
  FleetRun run(s, options(file, domain, dir, lockstep));
  run.start_all();
  StoppedRun out;
  const bool under_way = run.poll_until(
      [&] { return lockstep ? run.latest_tick(0) >= 40 : run.timing().ticks > 60; }, 60.0);
  EXPECT_TRUE(under_way) << "logs in " << dir;
  if (!under_way) return out;
  const auto signal = [&](int sig) { who == Stopped::Daemon ? run.signal_daemon(sig) : run.signal_agent(0, sig); };
  signal(SIGSTOP);
  run.poll_until([] { return false; }, 2.5);
  signal(SIGCONT);
  out.arrived = run.poll_until([&] { return run.all_arrived(); }, lockstep ? 120.0 : s.run.time_limit + 20.0);
  run.settle();
  out.measured = run.measured();
  run.shutdown();
  return out;
}
}  // namespace

// A daemon alone, stopped (SIGSTOP) past its participant lease: every robot drops it, and
// resumed it may keep some of them (their queued states come before its own lease check),
// pairs Fast DDS 2.9 never matches again (participant_lease.hpp; replayed deterministically
// in ChaosStandby.WithoutRejoining...). It leaves the domain and joins it again as a new
// participant: every robot is commanded again, and arrives (domain 184).
TEST_F(DdsTest, ADaemonStoppedPastItsLeaseRejoinsTheDomainAndEveryRobotArrives) {
  const std::string dir = scratch_dir("stopped_alone");
  const StoppedRun r = run_with_a_stop("doorway_8", 184, dir, /*lockstep=*/false, Stopped::Daemon);
  EXPECT_TRUE(r.arrived) << "logs in " << dir;
  EXPECT_EQ(r.measured.collisions, 0) << describe(r.measured) << "; logs in " << dir;
  const std::string daemon = read_text(dir + "/daemon.log");
  EXPECT_NE(daemon.find("joining it again as a new participant"), std::string::npos) << "logs in " << dir;
  EXPECT_NE(daemon.find("rejoined the domain 1 times"), std::string::npos) << "logs in " << dir;
}

// In lockstep too (domain 186): the agents brake once the stopped daemon's World writer
// has lost its liveliness; the daemon, resumed, rejoins, waits for its command writers to
// match the agents again, and the run goes on to the end.
TEST_F(DdsTest, ALockstepDaemonStoppedPastItsLeaseRejoinsAndTheRunEnds) {
  const std::string dir = scratch_dir("stopped_lockstep");
  const Scenario s = load_scenario(scenario_path("hallway"));
  const StoppedRun r = run_with_a_stop("hallway", 186, dir, /*lockstep=*/true, Stopped::Daemon);
  EXPECT_TRUE(r.arrived) << "logs in " << dir;
  EXPECT_EQ(r.measured.collisions, 0) << describe(r.measured) << "; logs in " << dir;
  EXPECT_NE(read_text(dir + "/daemon.log").find("joining it again as a new participant"), std::string::npos)
      << "logs in " << dir;
  for (const AgentSpec& a : s.agents)
    EXPECT_NE(read_text(dir + "/agent_" + a.id + ".log").find("commands are back"), std::string::npos)
        << a.id << "; logs in " << dir;
}

// The same from the other side: an agent process stopped 2.5 s in real time is dropped by
// the daemon, and rejoins as a new participant; the daemon takes the new process for the
// agent once the old one is stale, and every robot arrives (domain 185).
TEST_F(DdsTest, AnAgentStoppedPastItsLeaseRejoinsTheDomainAndArrives) {
  const std::string dir = scratch_dir("stopped_agent");
  const Scenario s = load_scenario(scenario_path("doorway_8"));
  const StoppedRun r = run_with_a_stop("doorway_8", 185, dir, /*lockstep=*/false, Stopped::FirstAgent);
  EXPECT_TRUE(r.arrived) << "logs in " << dir;
  EXPECT_EQ(r.measured.collisions, 0) << describe(r.measured) << "; logs in " << dir;
  const std::string agent = read_text(dir + "/agent_" + s.agents[0].id + ".log");
  EXPECT_NE(agent.find("joining it again as a new participant"), std::string::npos) << "logs in " << dir;
  const std::string daemon = read_text(dir + "/daemon.log");
  EXPECT_NE(daemon.find("agent '" + s.agents[0].id + "' is back at"), std::string::npos) << "logs in " << dir;
}

// And a lockstep agent stopped 2.5 s (domain 187): held stale meanwhile, it rejoins, its
// first state on the new participant is taken (the old one is stale), and it arrives.
TEST_F(DdsTest, ALockstepAgentStoppedPastItsLeaseRejoinsAndArrives) {
  const std::string dir = scratch_dir("stopped_lockstep_agent");
  const Scenario s = load_scenario(scenario_path("hallway"));
  const StoppedRun r = run_with_a_stop("hallway", 187, dir, /*lockstep=*/true, Stopped::FirstAgent);
  EXPECT_TRUE(r.arrived) << "logs in " << dir;
  EXPECT_EQ(r.measured.collisions, 0) << describe(r.measured) << "; logs in " << dir;
  EXPECT_NE(read_text(dir + "/agent_" + s.agents[0].id + ".log").find("joining it again as a new participant"),
            std::string::npos) << "logs in " << dir;
  EXPECT_NE(read_text(dir + "/daemon.log").find("agent '" + s.agents[0].id + "' is back at"), std::string::npos)
      << "logs in " << dir;
}

// "Accepted means kept", with a standby: it decides the goal requests it hears, and
// takes from the primary's statuses any goal it has not (fleet_ctl can come and go before
// the standby's discovery finds it: seen in a suite run). Here the standby starts only
// after the goal was accepted and fleet_ctl has left, so the statuses are its only way
// to learn it; it journals it in its own file. The primary is killed, and the standby,
// without any restart, drives the agent to the goal the primary had accepted.
TEST_F(DdsTest, TheStandbyDrivesAnAgentToTheGoalThePrimaryAccepted) {
  const std::string dir = scratch_dir("failover_goal");
  const std::string file = scenario_path("doorway");
  const Scenario s = load_scenario(file);
  FleetRunOptions o = options(file, 178, dir, /*lockstep=*/false);
  o.standby = true;
  o.daemon_args = {"--journal", dir + "/primary.sqlite"};
  o.standby_args = {"--journal", dir + "/standby.sqlite"};
  FleetRun run(s, o);
  run.start_daemon();
  for (std::size_t i = 0; i < s.agents.size(); ++i) run.start_agent(i);
  ASSERT_TRUE(send_accepted_goal(run, 178, dir));
  run.start_standby();
  const std::string standby_log = dir + "/standby.log";
  ASSERT_TRUE(run.poll_until([&] { return read_text(standby_log).find("accepted: goal (-3, 2)") != std::string::npos; },
                             30.0))
      << "the standby never took the primary's goal; logs in " << dir;
  // Past its startup grace, so that it may take over.
  run.poll_until([] { return false; }, 3.0);
  run.signal_daemon(SIGKILL);
  const Vec2 accepted(-3, 2);
  EXPECT_TRUE(run.poll_until(
      [&] { return arrived_at(run, s, 0, accepted) && arrived_at(run, s, 1, s.agents[1].goal); }, 90.0))
      << "a at (" << run.latest(0).position.x() << ", " << run.latest(0).position.y() << "); logs in " << dir;
  run.settle();
  const MeasuredSafety m = run.measured();
  const std::string commander = run.commander();
  run.shutdown();
  EXPECT_EQ(m.collisions, 0) << describe(m);
  EXPECT_EQ(commander, "fleet_standby");
  const std::string standby = read_text(dir + "/standby.log");
  EXPECT_NE(standby.find("the commander's goal (its status of tick "), std::string::npos) << "logs in " << dir;
  EXPECT_EQ(standby.find("restored from the goal journal"), std::string::npos) << "it was never restarted";
}

// Lockstep with a standby (domain 181): the primary is killed while both agents of the
// intersection perturb towards their pseudo-goals, and the standby carries on the same
// run, bit for bit the in-process simulator's: it ran every tick on the same states
// (the primary sends a tick once its standby has run it), so its modes, pseudo-goals,
// timers and tick numbering are the primary's, and it takes over by resending the
// commands of the tick the robots wait at.
namespace {
/// The intersection (seed 4) in lockstep with a standby (secured with `pki`, if given):
/// the primary killed while both agents perturb; the record equals the simulator's.
void expect_lockstep_takeover_is_seamless(int domain, const std::string& dir, const std::string& pki = "") {
  const std::string file = scenario_path("intersection");
  const Scenario s = load_scenario(file);
  FleetRunOptions o = options(file, domain, dir, /*lockstep=*/true);
  o.security_dir = pki;
  o.seed = 4;
  o.standby = true;
  o.watchdog = 2.0;  // as the lockstep equality test of dds_integration_test.cpp
  // At most 60 ticks per second: the deadlock (tick 250 or so) comes after the standby's
  // 3 s startup grace, so that it may take over while the agents perturb.
  o.daemon_args = {"--lockstep-timeout", "1.5", "--lockstep-pace", "60"};
  FleetRun run(s, o);
  run.start_all();
  auto perturbing = [&](const char* id) {
    const msg::AgentStatus* st = run.status(id);
    return st && st->mode() == msg::MODE_PERTURBING;
  };
  ASSERT_TRUE(run.poll_until([&] { return perturbing("a") && perturbing("b"); }, 60.0))
      << "the agents never perturbed; logs in " << dir;
  const std::uint64_t killed_at = run.latest_tick(0);
  run.stop_daemon(SIGKILL);
  ASSERT_TRUE(run.poll_until([&] { return run.all_arrived(); }, 120.0)) << "logs in " << dir;
  RunRecord dds_run = run.record(run.settle());
  EXPECT_EQ(run.missing_ticks(), 0u) << "logs in " << dir;
  const std::string commander = run.commander();
  run.shutdown();
  SimulatorOptions so;
  so.seed = 4;
  Simulator sim(s, so);
  EXPECT_TRUE(same_trajectories(dds_run, sim.run())) << "primary killed at tick " << killed_at << "; logs in " << dir;
  EXPECT_GT(killed_at, 100u);
  EXPECT_EQ(commander, "fleet_standby");
  const std::string standby = read_text(dir + "/standby.log");
  EXPECT_NE(standby.find("failover: took over command in term 2"), std::string::npos) << "logs in " << dir;
  for (const char* agent : {"agent_a.log", "agent_b.log"})
    EXPECT_EQ(read_text(dir + "/" + agent).find("braking"), std::string::npos) << agent << "; logs in " << dir;
}
}  // namespace

TEST_F(DdsTest, ALockstepRunThroughATakeoverEqualsTheInProcessSimulator) {
  expect_lockstep_takeover_is_seamless(181, scratch_dir("failover_lockstep"));
}

// The same with DDS Security (domain 182): the standby has its own identity
// (daemon-standby, make-fleet-pki.sh --daemons standby), reads the commander's
// diagnostics, statuses and commands as its permissions allow, and commands every agent
// in its partition with writers of its own, stronger once it takes over.
TEST_F(DdsTest, ASecuredStandbyWithItsOwnIdentityTakesOverSeamlessly) {
  const std::string dir = scratch_dir("failover_secured");
  const std::string pki = dir + "/pki";
  const std::string cmd = std::string(FLEET_MAKE_PKI) + " " + pki + " --agents 'a b' --daemons standby >" + dir +
                          "/pki.log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  expect_lockstep_takeover_is_seamless(182, dir, pki);
  EXPECT_NE(read_text(dir + "/standby.log").find("DDS Security: 0 remote participants failed authentication"),
            std::string::npos) << "logs in " << dir;
}
