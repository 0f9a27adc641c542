// DDS integration tests with real processes: fleet_daemon and one fleet_agent per
// agent, observed through a recording participant. Each test has its own domain.
#include <signal.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <thread>

#include "dds_test_support.hpp"
#include "fleet/dds/convert.hpp"
#include "fleet/lifelong/lifelong_run.hpp"
#include "fleet/scenario/scenario_writer.hpp"
#include "task_feeder.hpp"
#include "fleet/metrics/run_metrics.hpp"
#include "fleet/sim/simulator.hpp"

using namespace fleet;
using namespace fleet::test;

namespace {

// Runs a scenario in lockstep to the end and returns its metrics.
RunMetrics run_to_end(const std::string& name, int domain, RunRecord* out = nullptr, std::uint64_t seed = 1) {
  const Scenario s = load_scenario(scenario_path(name));
  FleetRunOptions o = options(scenario_path(name), domain, scratch_dir(name + std::to_string(domain)));
  o.seed = seed;
  // These runs check lockstep's outcome, not its failure handling: with the default
  // 0.3 s lockstep timeout a 2-core machine running ctest -j2 can stall an agent long
  // enough for the daemon to hold it as an obstacle and skip its ticks (seen once in
  // CI), which changes the run. Wide margins (daemon 1.5 s, agents' watchdog above
  // it) keep the run deterministic; the timeouts have their own tests below.
  o.watchdog = 2.0;
  o.daemon_args = {"--lockstep-timeout", "1.5"};
  FleetRun run(s, o);
  run.start_all();
  const bool done = run.poll_until([&] { return run.all_arrived(); }, 240.0);
  EXPECT_TRUE(done) << name << ": not every agent arrived; logs in " << o.log_dir;
  RunRecord r = run.record(run.settle());
  EXPECT_EQ(run.missing_ticks(), 0u) << name << ": state ticks missing (lost by the recorder, or skipped by an agent the daemon held as stale; see daemon.log)";
  run.shutdown();
  for (AgentTrack& t : r.agents) t.arrival_time = arrival_time(t, r.dt, s.controller.goal_tolerance);
  if (out) *out = r;
  return compute_metrics(s, r, {});
}

}  // namespace

class TwoAgentScenarioOverDds : public DdsTest, public ::testing::WithParamInterface<std::pair<const char*, int>> {};

TEST_P(TwoAgentScenarioOverDds, ReachesGoalsWithoutCollisionInLockstep) {
  const auto [name, domain] = GetParam();
  const RunMetrics m = run_to_end(name, domain);
  EXPECT_EQ(m.arrived, m.agents);
  EXPECT_EQ(m.collisions, 0);
  EXPECT_GE(m.min_separation, -1e-6);
}

INSTANTIATE_TEST_SUITE_P(Scenarios, TwoAgentScenarioOverDds,
                         ::testing::Values(std::pair{"doorway", 101}, std::pair{"intersection", 102},
                                           std::pair{"hallway", 103}, std::pair{"l_corner", 104}),
                         [](const auto& info) { return std::string(info.param.first); });

TEST_F(DdsTest, LockstepRunEqualsTheInProcessSimulator) {
  RunRecord dds_run;
  run_to_end("intersection", 105, &dds_run, 4);
  const Scenario s = load_scenario(scenario_path("intersection"));
  SimulatorOptions so;
  so.seed = 4;
  Simulator sim(s, so);
  const RunRecord& local = sim.run();
  // Every tick, the last one included: the record ends where the simulator's does
  // (the first tick at which every agent has arrived).
  EXPECT_TRUE(same_trajectories(dds_run, local));
}

namespace {
// An open room: 'victim' stands on the straight line of 'a' and is killed early.
const char* kRoom = R"(name: room
world:
  bounds: {min: [-5, -3], max: [5, 3]}
agent_defaults: {radius: 0.2, max_accel: 1.0, max_speed: 0.5}
agents:
  - {id: a, start: [-3, 0], goal: [3, 0]}
  - {id: victim, start: [0.0, 0.05], goal: [0.0, 2.5]}
  - {id: c, start: [-3, 1.5], goal: [3, 1.5]}
run: {time_limit: 60, seed: 1}
)";
}  // namespace

TEST_F(DdsTest, KilledAgentStaysAsAnObstacleAndOthersFinish) {
  const std::string dir = scratch_dir("kill");
  const std::string file = write_file(dir + "/room.yaml", kRoom);
  const Scenario s = load_scenario(file);
  FleetRun run(s, options(file, 107, dir));
  run.start_all();
  ASSERT_TRUE(run.poll_until([&] { return run.latest_tick(1) >= 4; }, 60.0));
  run.kill_agent(1, SIGKILL);
  const Vec2 last = run.latest(1).position;
  ASSERT_TRUE(run.poll_until([&] { return run.at_goal(0) && run.at_goal(2); }, 120.0)) << "logs in " << dir;
  const auto* st = run.status("victim");
  ASSERT_NE(st, nullptr);
  EXPECT_EQ(st->mode(), msg::MODE_STALE);
  EXPECT_NE(st->reason().find("static obstacle"), std::string::npos) << st->reason();
  const std::vector<Vec2> path = run.positions(0);
  run.shutdown();
  double closest = 1e9;
  for (const Vec2& p : path) closest = std::min(closest, (p - last).norm());
  EXPECT_GE(closest, 0.4 - 1e-6) << "agent a went through the dead agent's last position";
  EXPECT_LT(closest, 0.8) << "the test is only meaningful when a passes close to it";
}

TEST_F(DdsTest, StoppedDaemonAgentsBrakeToRestWithinTheWatchdog) {
  const Scenario s = load_scenario(scenario_path("hallway"));
  FleetRun run(s, options(scenario_path("hallway"), 108, scratch_dir("stop")));
  run.start_all();
  ASSERT_TRUE(run.poll_until([&] { return run.latest(0).velocity.norm() > 0.4; }, 60.0));
  const auto t0 = std::chrono::steady_clock::now();
  run.stop_daemon();
  // Watchdog 0.5 s, then braking from 0.5 m/s at 1 m/s^2 takes 0.5 s more.
  const bool at_rest = run.poll_until([&] {
    return run.latest(0).velocity.norm() < 1e-9 && run.latest(1).velocity.norm() < 1e-9;
  }, 5.0);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(at_rest);
  EXPECT_LT(took, 2.5);
  run.shutdown();
}

// A lockstep daemon that is alive but answers late (here: stopped for 0.8 s, past
// the agents' 0.5 s watchdog but within its 2 s liveliness lease) is waited for,
// not braked against: the run stays the in-process simulator's, bit for bit.
TEST_F(DdsTest, LockstepAgentsWaitForASlowDaemonInsteadOfBraking) {
  const Scenario s = load_scenario(scenario_path("hallway"));
  const std::string dir = scratch_dir("slow");
  FleetRunOptions o = options(scenario_path("hallway"), 113, dir);
  o.daemon_args = {"--lockstep-timeout", "1.5"};  // the daemon's own patience is not under test
  FleetRun run(s, o);
  run.start_all();
  ASSERT_TRUE(run.poll_until([&] { return run.latest_tick(0) >= 40; }, 60.0));
  run.signal_daemon(SIGSTOP);
  run.poll_until([] { return false; }, 0.8);
  run.signal_daemon(SIGCONT);
  ASSERT_TRUE(run.poll_until([&] { return run.all_arrived(); }, 120.0)) << "logs in " << dir;
  const RunRecord r = run.record(run.settle());
  run.shutdown();
  Simulator sim(s, SimulatorOptions{});
  const RunRecord& local = sim.run();
  EXPECT_TRUE(same_trajectories(r, local));
  for (const char* id : {"a", "b"}) {
    const std::string text = read_text(dir + "/agent_" + id + ".log");
    EXPECT_EQ(text.find("braking"), std::string::npos) << id << ": " << text;
    // It saw the stall, unless its own state write was held up through it (logged).
    const bool saw = text.find("the daemon is alive, waiting") != std::string::npos;
    const bool held_up = text.find("blocked for") != std::string::npos;
    EXPECT_TRUE(saw || held_up) << id << ": " << text;
  }
}

// An agent that stops answering for longer than the lockstep timeout is held as an
// obstacle; when it answers again, with its state of a tick long past, it is commanded
// at the next tick and jumps to it. (It used to be waited for again, held stale
// again at each tick, and never commanded: seen under load in the restart test.)
TEST_F(DdsTest, AnAgentHeldStaleInLockstepRejoinsAndArrives) {
  const Scenario s = load_scenario(scenario_path("hallway"));
  const std::string dir = scratch_dir("rejoin");
  FleetRun run(s, options(scenario_path("hallway"), 114, dir));
  run.start_all();
  ASSERT_TRUE(run.poll_until([&] { return run.latest_tick(0) >= 40; }, 60.0));
  run.signal_agent(0, SIGSTOP);
  run.poll_until([] { return false; }, 1.0);  // past the daemon's 0.3 s lockstep timeout
  run.signal_agent(0, SIGCONT);
  EXPECT_TRUE(run.poll_until([&] { return run.all_arrived(); }, 60.0)) << "logs in " << dir;
  run.shutdown();
  const std::string text = read_text(dir + "/daemon.log");
  EXPECT_NE(text.find("is back at"), std::string::npos) << "the agent was never held stale: the test proves nothing";
}

/// Whether process `pid` maps any of Fast DDS's shared-memory files (segments, port queues).
bool maps_shared_memory(pid_t pid) {
  return read_text("/proc/" + std::to_string(pid) + "/maps").find("/dev/shm/fastrtps") != std::string::npos;
}

// The cause of the test above's failures, removed: a process stopped while one of its
// threads held the lock of its shared-memory port queue blocked the daemon's write into it
// (Fast DDS 2.9 takes that lock without a timeout), so the daemon's loop, and every other
// agent's commands, stopped with it (about one run in six, with local_host.xml offering
// shared memory). Fleet programs use no shared memory, whatever their profile offers, and a
// profile with nothing else is refused by name.
TEST_F(DdsTest, FleetProgramsUseNoSharedMemoryEvenWhenTheProfileOffersIt) {
  const std::string dir = scratch_dir("no_shm");
  const std::string transports = R"(<transport_descriptor><transport_id>shm</transport_id><type>SHM</type></transport_descriptor>)";
  const std::string udp = R"(<transport_descriptor><transport_id>lo</transport_id><type>UDPv4</type>
        <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList></transport_descriptor>)";
  auto profile = [](const std::string& descriptors, const std::string& ids) {
    return R"(<?xml version="1.0" encoding="UTF-8" ?><dds><profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
      <transport_descriptors>)" + descriptors + R"(</transport_descriptors>
      <participant profile_name="p" is_default_profile="true"><rtps><userTransports>)" + ids +
           R"(</userTransports><useBuiltinTransports>false</useBuiltinTransports></rtps></participant></profiles></dds>)";
  };
  const std::string both = write_file(dir + "/shm_and_udp.xml",
                                      profile(transports + udp, "<transport_id>shm</transport_id><transport_id>lo</transport_id>"));
  const std::string only = write_file(dir + "/shm_only.xml", profile(transports, "<transport_id>shm</transport_id>"));

  // Children inherit the profile; this process's recorder reads it at its first participant.
  ASSERT_EQ(setenv("FASTRTPS_DEFAULT_PROFILES_FILE", both.c_str(), 1), 0);
  const Scenario s = load_scenario(scenario_path("hallway"));
  {
    FleetRun run(s, options(scenario_path("hallway"), 130, dir));
    run.start_all();
    ASSERT_TRUE(run.poll_until([&] { return run.latest_tick(0) >= 20 && run.latest_tick(1) >= 20; }, 60.0))
        << "logs in " << dir;
    EXPECT_FALSE(maps_shared_memory(run.daemon_pid())) << "the daemon maps a shared-memory file";
    EXPECT_FALSE(maps_shared_memory(run.agent_pid(0))) << "agent a maps a shared-memory file";
    EXPECT_FALSE(maps_shared_memory(getpid())) << "the recorder maps a shared-memory file";
    EXPECT_TRUE(run.poll_until([&] { return run.all_arrived(); }, 60.0)) << "logs in " << dir;
    run.shutdown();
  }
  EXPECT_NE(read_text(dir + "/daemon.log").find("shared-memory transport is not used"), std::string::npos);

  ASSERT_EQ(setenv("FASTRTPS_DEFAULT_PROFILES_FILE", only.c_str(), 1), 0);
  // Bounded: were the profile accepted, the daemon would wait for its agents for ever.
  const std::string log = dir + "/shm_only.log";
  const int rc = std::system(("timeout 30 " + std::string(FLEET_BIN_DIR) + "/fleet_daemon " + scenario_path("hallway") +
                              " --domain " + std::to_string(test_domain(130)) + " >" + log + " 2>&1")
                                 .c_str());
  ASSERT_EQ(setenv("FASTRTPS_DEFAULT_PROFILES_FILE", kTestProfile.c_str(), 1), 0);
  ASSERT_TRUE(WIFEXITED(rc));
  EXPECT_NE(WEXITSTATUS(rc), 0);
  EXPECT_NE(WEXITSTATUS(rc), 124) << "the daemon ran on a profile of shared memory only";
  EXPECT_NE(read_text(log).find("no transport but shared memory"), std::string::npos) << read_text(log);
}

TEST_F(DdsTest, RestartedDaemonRecoversAgentsAndGoals) {
  const Scenario s = load_scenario(scenario_path("intersection"));
  const std::string dir = scratch_dir("restart");
  FleetRun run(s, options(scenario_path("intersection"), 109, dir));
  run.start_all();
  ASSERT_TRUE(run.poll_until([&] { return run.latest_tick(0) >= 60; }, 60.0));
  run.stop_daemon();
  ASSERT_TRUE(run.poll_until([&] { return run.latest(0).velocity.norm() < 1e-9; }, 5.0));
  run.start_daemon();
  EXPECT_TRUE(run.poll_until([&] { return run.all_arrived(); }, 240.0)) << "logs in " << dir;
  RunRecord r = run.record(run.settle());
  run.shutdown();
  EXPECT_EQ(compute_metrics(s, r, {}).collisions, 0);
}

// Issue 22: "accepted" means kept. The goal is in the journal before fleet_ctl hears
// "accepted"; the daemon is killed, and the one started after it (real time, which
// used to hold every robot for good: its numbering began before their states came)
// drives the agent there.
TEST_F(DdsTest, AnAcceptedGoalSurvivesAKilledDaemon) {
  const std::string dir = scratch_dir("journal");
  const std::string file = scenario_path("doorway");
  const Scenario s = load_scenario(file);
  FleetRunOptions o = options(file, 131, dir, /*lockstep=*/false);
  o.daemon_args = {"--journal", dir + "/goals.sqlite"};
  FleetRun run(s, o);
  run.start_all();
  ASSERT_TRUE(send_accepted_goal(run, 131, dir));
  run.stop_daemon(SIGKILL);
  run.start_daemon();
  const Vec2 accepted(-3, 2);
  EXPECT_TRUE(run.poll_until(
      [&] { return arrived_at(run, s, 0, accepted) && arrived_at(run, s, 1, s.agents[1].goal); }, 90.0))
      << "a at (" << run.latest(0).position.x() << ", " << run.latest(0).position.y() << "); logs in " << dir;
  RunRecord r = run.record(run.settle());
  run.shutdown();
  EXPECT_EQ(compute_metrics(s, r, {}).collisions, 0);
  const std::string log = read_text(dir + "/daemon.log");
  EXPECT_NE(log.find("goal journal " + dir + "/goals.sqlite: 1 accepted goals to restore"), std::string::npos) << log;
  EXPECT_NE(log.find("agent 'a': goal request "), std::string::npos) << log;
  EXPECT_NE(log.find(" restored from the goal journal: goal (-3, 2)"), std::string::npos) << log;
}

// Issue 23: an accepted task is journaled with where it stands. The daemon is killed
// while the robot drives to the task's second stop; the one started after it takes the
// task back at that stop, with that robot, and the robot finishes it.
TEST_F(DdsTest, AnAcceptedTaskSurvivesAKilledDaemon) {
  const std::string dir = scratch_dir("task_journal");
  const std::string file = scenario_path("doorway");
  const Scenario s = load_scenario(file);
  FleetRunOptions o = options(file, 135, dir, /*lockstep=*/false);
  o.daemon_args = {"--journal", dir + "/goals.sqlite"};
  FleetRun run(s, o);
  run.start_all();
  ASSERT_TRUE(run.poll_until([&] { return run.latest_tick(0) >= 10 && run.latest_tick(1) >= 10; }, 60.0)) << dir;
  const std::string ctl = "fleet_ctl --domain " + std::to_string(test_domain(135)) + " ";
  const Exit add = run_program(ctl + "task add --id round --stop -3,2,0.5 --stop -3,-2,0.5", dir + "/ctl_add.log");
  ASSERT_EQ(add.code, 0) << add.output;
  EXPECT_NE(add.output.find(" accepted: task 'round' queued"), std::string::npos) << add.output;
  // Someone drives to the second stop: its status names it as the goal.
  std::string doer;
  ASSERT_TRUE(run.poll_until([&] {
    for (const AgentSpec& a : s.agents)
      if (const msg::AgentStatus* st = run.status(a.id); st && st->goal().x() == -3 && st->goal().y() == -2) doer = a.id;
    return !doer.empty();
  }, 60.0)) << "no robot went on to the second stop; logs in " << dir;
  run.stop_daemon(SIGKILL);
  run.start_daemon();
  const std::size_t i = doer == s.agents[0].id ? 0 : 1;
  EXPECT_TRUE(run.poll_until([&] { return (run.latest(i).position - Vec2(-3, -2)).norm() < 0.1; }, 60.0))
      << doer << " at (" << run.latest(i).position.x() << ", " << run.latest(i).position.y() << "); logs in " << dir;
  Exit list{};
  EXPECT_TRUE(run.poll_until([&] {
    list = run_program(ctl + "task list --json", dir + "/ctl_list.log");
    return list.output.find("\"state\":\"done\"") != std::string::npos;
  }, 30.0)) << list.output;
  EXPECT_NE(list.output.find("\"agent\":\"" + doer + "\""), std::string::npos) << list.output;
  RunRecord r = run.record(run.settle());
  run.shutdown();
  EXPECT_EQ(compute_metrics(s, r, {}).collisions, 0);
  const std::string log = read_text(dir + "/daemon.log");
  EXPECT_NE(log.find("task journal " + dir + "/goals.sqlite: 1 tasks recorded, 1 of them not ended and queued again"),
            std::string::npos)
      << log;
}

// Issue 23, over DDS: a lifelong warehouse (fleet_lifelong's, small) in lockstep, its
// task stream fed to the daemon by the fleet's clock. Every task is accepted, the ones
// that arrive in the first half are done by the end, and no measured state overlaps.
TEST_F(DdsTest, ALifelongWarehouseOverDdsDoesItsTasksWithoutACollision) {
  const std::string dir = scratch_dir("lifelong");
  const LifelongWorld w = make_lifelong_warehouse(6, 2);
  const std::string file = dir + "/warehouse.yaml";
  {
    std::ofstream(file) << scenario_to_yaml(w.scenario);
  }
  const double minutes = 1.5, seconds = 60.0 * minutes;
  auto stream = lifelong_tasks(w, 0.1, seconds / 2, 2, 1.0);
  ASSERT_GE(stream.size(), 2u);
  FleetRunOptions o = options(file, 136, dir);
  o.daemon_args = {"--planner-tries", "24"};
  FleetRun run(w.scenario, o);
  run.start_all();
  TaskFeeder feeder(run.participant(), stream);
  ASSERT_TRUE(run.poll_until([&] { return run.daemon_tick() > 0 && feeder.matched(); }, 60.0)) << "logs in " << dir;
  const double dt = w.scenario.controller.dt;
  ASSERT_TRUE(run.poll_until([&] {
    const double clock = static_cast<double>(run.daemon_tick()) * dt;
    feeder.step(clock);
    return clock >= seconds;
  }, 300.0)) << "logs in " << dir;
  EXPECT_EQ(feeder.sent(), stream.size());
  EXPECT_EQ(feeder.accepted(), stream.size());
  EXPECT_EQ(feeder.done(), stream.size()) << "every task arrived in the first half; logs in " << dir;
  for (const auto& [id, t] : feeder.tasks()) {
    EXPECT_TRUE(t.accepted) << id << ": " << t.reply;
    EXPECT_GT(t.status.finished_at(), t.status.accepted_at()) << id;
    EXPECT_FALSE(t.stalled_seen) << id;
  }
  const MeasuredSafety m = run.measured();
  run.shutdown();
  EXPECT_EQ(m.collisions, 0) << m.closest_pair << " " << m.closest_wall;
  EXPECT_GT(m.states, 6u * 1000u);
}

/// An 8 x 6 m world with a doorway in x = 0, for the scenarios the tests write (their
/// agents follow it).
const std::string kSmallDoorway = R"(world:
  bounds: {min: [-4, -3], max: [4, 3]}
  walls:
    - {name: wall_lower, from: [0, -3], to: [0, -0.3], thickness: 0.2}
    - {name: wall_upper, from: [0, 0.3], to: [0, 3], thickness: 0.2}
)";

// A --map-only daemon ticks before anyone joins; restarted, it found its joiner about a
// hundred ticks ahead of its new numbering, at rest, and held it for good. Now it
// answers it so that it realigns (docs/math.md, "Restarted before any report"), and the
// journal gives the joiner back the goal it had been sent.
TEST_F(DdsTest, ARestartedMapOnlyDaemonPicksItsJoinerUpAndDrivesItToItsJournaledGoal) {
  const std::string dir = scratch_dir("journal_joiner");
  const std::string file = write_file(dir + "/solo.yaml", "name: solo\n" + kSmallDoorway + R"(agents:
  - {id: j, start: [-3, 0], goal: [-3, 0]}
run: {time_limit: 60, seed: 1}
)");
  const Scenario s = load_scenario(file);
  FleetRunOptions o = options(file, 134, dir, /*lockstep=*/false);
  o.daemon_args = {"--map-only", "--journal", dir + "/goals.sqlite"};
  FleetRun run(s, o);
  run.start_all();
  ASSERT_TRUE(run.poll_until([&] { return run.status("j") && run.samples(0) > 5; }, 60.0)) << "logs in " << dir;
  const Exit goal = run_program("fleet_ctl goal j 2 1 --domain " + std::to_string(test_domain(134)), dir + "/ctl.log");
  ASSERT_EQ(goal.code, 0) << goal.output;
  ASSERT_TRUE(run.poll_until([&] { return run.latest(0).position.x() > -2.5; }, 30.0)) << "logs in " << dir;
  run.stop_daemon(SIGKILL);
  ASSERT_TRUE(run.poll_until([&] { return run.latest(0).velocity.norm() < 1e-9; }, 10.0)) << "j never braked";
  run.start_daemon();
  EXPECT_TRUE(run.poll_until([&] {
    const msg::AgentStatus* st = run.status("j");
    return st && st->mode() == msg::MODE_ARRIVED && (run.latest(0).position - Vec2(2, 1)).norm() < 0.05;
  }, 90.0)) << "j at (" << run.latest(0).position.x() << ", " << run.latest(0).position.y() << "); logs in " << dir;
  run.shutdown();
  const std::string log = read_text(dir + "/daemon.log");
  EXPECT_NE(log.find("agent 'j': goal request "), std::string::npos) << log;
  EXPECT_NE(log.find(" restored from the goal journal: goal (2, 1)"), std::string::npos) << log;
}

// A journal the daemon cannot use stops it before DDS starts, naming the file (exit 1:
// the systemd unit does not restart it).
TEST_F(DdsTest, AJournalTheDaemonCannotUseStopsItWithTheFileNamed) {
  const std::string dir = scratch_dir("bad_journal");
  const std::string daemon = "fleet_daemon " + scenario_path("doorway") + " --domain " +
                             std::to_string(test_domain(131)) + " --max-time 1 --journal ";
  const std::string text = write_file(dir + "/notes.txt", "not a database, some notes\n");
  Exit e = run_program(daemon + text, dir + "/text.log");
  EXPECT_EQ(e.code, 1) << e.output;
  EXPECT_NE(e.output.find("goal journal " + text + ": file is not a database"), std::string::npos) << e.output;
  EXPECT_EQ(e.output.find(" up: domain "), std::string::npos) << "DDS started: " << e.output;

  const std::string hallway = dir + "/hallway.sqlite";
  ASSERT_EQ(run_program("fleet_daemon " + scenario_path("hallway") + " --domain " + std::to_string(test_domain(131)) +
                            " --max-time 0.5 --startup-timeout 0.2 --journal " + hallway,
                        dir + "/hallway.log")
                .code,
            0)
      << read_text(dir + "/hallway.log");
  e = run_program(daemon + hallway, dir + "/world.log");
  EXPECT_EQ(e.code, 1) << e.output;
  EXPECT_NE(e.output.find("holds the goals of world 'hallway', not of 'doorway'"), std::string::npos) << e.output;

  e = run_program(daemon + dir + "/missing/goals.sqlite", dir + "/missing.log");
  EXPECT_EQ(e.code, 1) << e.output;
  EXPECT_NE(e.output.find("goal journal " + dir + "/missing/goals.sqlite: cannot be opened"), std::string::npos)
      << e.output;
}

TEST_F(DdsTest, BadInputIsRejectedWithAReasonAndOthersAreServed) {
  const std::string dir = scratch_dir("bad");
  const std::string file = write_file(dir + "/solo.yaml", "name: solo\n" + kSmallDoorway + R"(agents:
  - {id: good, start: [-2, 0], goal: [2, 0]}
  - {id: late, start: [3, 2.5], goal: [3, -2.5]}
run: {time_limit: 60, seed: 1}
)");
  const Scenario s = load_scenario(file);
  FleetRun run(s, options(file, 110, dir, /*lockstep=*/false));
  run.start_daemon();
  run.start_agent(0);  // 'late' never starts: its id is the rogue's to try
  ASSERT_TRUE(run.poll_until([&] { return run.samples(0) > 5; }, 30.0));

  // A rogue participant on the same domain.
  fleet::dds::FleetParticipant& rogue = run.participant();
  auto info = rogue.info_writer();
  auto state = rogue.state_writer();
  auto goal = rogue.goal_writer();
  auto announce = [&](const std::string& id) {
    msg::AgentInfo m;
    m.agent_id(id);
    m.radius(0.2);
    m.max_accel(1.0);
    m.max_speed(0.5);
    info.write(m);
  };
  auto send_state = [&](const std::string& id, Vec2 p, std::uint64_t tick, Vec2 v = Vec2::Zero()) {
    msg::AgentState m;
    m.agent_id(id);
    m.position(fleet::dds::to_msg(p));
    m.velocity(fleet::dds::to_msg(v));
    m.tick(tick);
    state.write(m);
  };
  auto send_goal = [&](const std::string& id, Vec2 g, std::uint32_t req) {
    msg::GoalRequest m;
    m.agent_id(id);
    m.request_id(req);
    m.goal(fleet::dds::to_msg(g));
    goal.write(m);
  };
  ASSERT_TRUE(state.wait_matched(2, 10.0));  // the daemon and our own recorder
  announce("ghost");
  auto reason = [&](const std::string& id, const std::string& fragment) {
    return run.poll_until([&] {
      const auto* st = run.status(id);
      return st && st->reason().find(fragment) != std::string::npos;
    }, 10.0);
  };
  // Real-time state readers are newest-wins (best effort): a single sample may be lost
  // (just after matching) or superseded before it is taken, so each is sent again
  // until the daemon's status shows what it made of it.
  auto until = [&](const std::string& id, const std::function<bool(const std::string&)>& shown,
                   const std::function<void()>& send) {
    for (int k = 0; k < 50; ++k) {
      send();
      if (run.poll_until([&] {
            const auto* st = run.status(id);
            return st && shown(st->reason());
          }, 0.2))
        return true;
    }
    return false;
  };
  auto says = [](const std::string& fragment) {
    return [fragment](const std::string& r) { return r.find(fragment) != std::string::npos; };
  };
  auto accepted = [](const std::string& r) { return r.find("rejected") == std::string::npos; };
  // A first state that fails a check does not fix a joiner's start (issue 25: it used to,
  // and every genuine state after it failed the reach check); the next good one does.
  EXPECT_TRUE(until("ghost", says("first state rejected: position (1e+300, 1e+300) is outside"),
                    [&] { send_state("ghost", Vec2(1e300, 1e300), 1); }));
  EXPECT_TRUE(until("ghost", says("joined at (-2, 2)"), [&] { send_state("ghost", Vec2(-2, 2), 1); }));
  EXPECT_TRUE(until("nobody", says("unknown agent id"), [&] { send_state("nobody", Vec2(1, 1), 1); }));
  // An expected agent's first state must be where its tick allows (here: 8 m from its
  // start at tick 1).
  EXPECT_TRUE(until("late", says("from the scenario's start"), [&] { send_state("late", Vec2(-3, -2.5), 1); }));
  EXPECT_TRUE(until("ghost", says("non-finite"), [&] { send_state("ghost", Vec2(std::nan(""), 0), 2); }));
  EXPECT_TRUE(until("ghost", says("jumped"), [&] { send_state("ghost", Vec2(3.5, 2), 4); }));
  EXPECT_TRUE(until("ghost", says("outside the world"), [&] { send_state("ghost", Vec2(1e300, 0), 4); }));
  EXPECT_TRUE(until("ghost", says("above the agent's limit"),
                    [&] { send_state("ghost", Vec2(-2, 2.05), 4, Vec2(1e300, 0)); }));
  EXPECT_TRUE(until("ghost", says("is implausible"),
                    [&] { send_state("ghost", Vec2(-2, 2.05), std::numeric_limits<std::uint64_t>::max()); }));
  // A good state clears the rejection reason; then an older tick is refused.
  EXPECT_TRUE(until("ghost", accepted, [&] { send_state("ghost", Vec2(-2, 2.05), 5); }));
  EXPECT_TRUE(until("ghost", says("tick goes backwards"), [&] { send_state("ghost", Vec2(-2, 2.05), 2); }));
  // An id longer than the generated key code's 255 bytes used to abort the daemon (and
  // the writer) inside Fast DDS's key handling; now it is refused like any bad id, and
  // the checks below show that the daemon is still there.
  const std::string long_id(300, 'x');
  announce(long_id);
  send_state(long_id, Vec2(1, 1), 1);
  send_goal("ghost", Vec2(0, 2), 7);  // inside wall_upper
  EXPECT_TRUE(reason("ghost", "goal request 7 rejected"));
  send_goal("ghost", Vec2(100, 0), 8);  // out of bounds
  EXPECT_TRUE(reason("ghost", "goal request 8 rejected"));
  send_goal("nobody", Vec2(1, 1), 9);
  EXPECT_TRUE(reason("nobody", "goal request 9 rejected: unknown agent id"));
  announce("good");  // a second process claiming an id in use
  EXPECT_TRUE(reason("good", "duplicate agent id"));

  // Meanwhile the real agent is still served and gets home.
  EXPECT_TRUE(run.poll_until([&] { return run.at_goal(0); }, 60.0)) << "logs in " << dir;
  run.shutdown();
}
