// DDS tests beyond Fast DDS's default of 10 instances per topic (issue 10: a
// 14-agent fleet served 10 agents, silently): real time, so they run alone
// (RUN_SERIAL). Each checks, from an observer's own command reader, that every
// agent received commands, and from the recorder that it moved and arrived.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <set>
#include <sstream>
#include <thread>

#include "dds_test_support.hpp"
#include "fleet/dds/convert.hpp"
#include "fleet/metrics/run_metrics.hpp"
#include "fleet/scenario/scenario_writer.hpp"

#include <nlohmann/json.hpp>

using namespace fleet;
using namespace fleet::test;

namespace {

// `n` agents on a grid (2.5 m by 1.2 m), each driving 1 m in +x: no two paths
// come near, so the run measures the service's reach, not the safety filter.
std::string grid_scenario(const std::string& name, int n) {
  const int cols = 10, rows = (n + cols - 1) / cols;
  std::ostringstream y;
  y << "name: " << name << "\nworld:\n  bounds: {min: [-1, -1], max: [" << cols * 2.5 + 1 << ", " << rows * 1.2
    << "]}\nagent_defaults: {radius: 0.2, max_accel: 1.0, max_speed: 0.5}\nagents:\n";
  for (int i = 0; i < n; ++i) {
    const double x = (i % cols) * 2.5, yy = (i / cols) * 1.2;
    y << "  - {id: g" << i << ", start: [" << x << ", " << yy << "], goal: [" << x + 1.0 << ", " << yy << "]}\n";
  }
  y << "run: {time_limit: 30, seed: 1}\n";
  return y.str();
}

/// Counts the commands each agent id was sent, as any reader on the domain sees them.
class CommandCounter {
 public:
  explicit CommandCounter(fleet::dds::FleetParticipant& p) : reader_(p.command_reader()) {}
  void poll() {
    msg::AgentCommand c;
    while (reader_.take(c)) ++count_[c.agent_id()];
  }
  int of(const std::string& id) const {
    auto it = count_.find(id);
    return it == count_.end() ? 0 : it->second;
  }

 private:
  fleet::dds::Reader<msg::AgentCommand> reader_;
  std::map<std::string, int> count_;
};

/// Every agent got commands, moved its 1 m and arrived; the recording is complete.
void expect_everyone_served(FleetRun& run, const Scenario& s, const CommandCounter& commands,
                            const std::string& logs) {
  for (std::size_t i = 0; i < s.agents.size(); ++i) {
    const std::string& id = s.agents[i].id;
    EXPECT_GT(commands.of(id), 10) << id << " received (almost) no commands; logs in " << logs;
    EXPECT_GT((run.latest(i).position - s.agents[i].start).norm(), 0.9) << id << " did not move";
    EXPECT_TRUE(run.at_goal(i)) << id << " did not arrive";
  }
  const RunRecord r = run.record(run.settle());
  const RunMetrics m = compute_metrics(s, r, {});
  EXPECT_EQ(m.collisions, 0) << "min separation " << m.min_separation << " m";
  EXPECT_EQ(m.missing_samples, 0);
}

}  // namespace

// 14 agent processes and a participant that floods the domain with made-up ids:
// 20 announced agents (the fleet has room for 2 of them), 30 unknown ids' states
// at 20 Hz. None of them takes a slot from a scenario agent; the refused ones
// hear why.
TEST_F(DdsTest, FourteenAgentsAreServedWhileMadeUpIdsFloodTheDomain) {
  const std::string dir = scratch_dir("fourteen");
  const std::string file = write_file(dir + "/grid14.yaml", grid_scenario("grid14", 14));
  const Scenario s = load_scenario(file);
  FleetRunOptions o = options(file, 111, dir, /*lockstep=*/false);
  o.capacity = 16;  // 14 scenario agents and room for 2 joiners
  FleetRun run(s, o);
  CommandCounter commands(run.participant());
  run.start_daemon();

  // The rogue has its own participant, sized by default: its writers hold all its ids.
  fleet::dds::FleetParticipant rogue(test_domain(111), "rogue");
  auto rogue_info = rogue.info_writer();
  auto rogue_state = rogue.state_writer();
  ASSERT_TRUE(rogue_info.wait_matched(1, 20.0));
  for (int k = 0; k < 20; ++k) {
    msg::AgentInfo m;
    m.agent_id("joiner" + std::to_string(k));
    m.radius(0.2);
    m.max_accel(1.0);
    m.max_speed(0.5);
    rogue_info.write(m);
  }
  std::atomic<bool> stop{false};
  std::thread flood([&] {
    for (std::uint64_t tick = 0; !stop.load(); ++tick) {
      for (int k = 0; k < 30; ++k) {
        msg::AgentState m;
        m.agent_id("ghost" + std::to_string(k));
        m.position(fleet::dds::to_msg(Vec2(50.0 + k, 50.0)));
        m.velocity(fleet::dds::to_msg(Vec2::Zero()));
        m.tick(tick);
        rogue_state.write(m);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });
  // The refusals are out before the scenario's agents start: they had the chance
  // to take the slots first.
  auto refused = [&](const std::string& id, const std::string& fragment) {
    const auto* st = run.status(id);
    return st && st->mode() == msg::MODE_REJECTED && st->reason().find(fragment) != std::string::npos;
  };
  EXPECT_TRUE(run.poll_until([&] { return refused("ghost29", "unknown agent id"); }, 20.0));
  for (int i = 0; i < static_cast<int>(s.agents.size()); ++i) run.start_agent(static_cast<std::size_t>(i));
  const bool done = run.poll_until([&] {
    commands.poll();
    return run.all_arrived();
  }, 60.0);
  stop = true;
  flood.join();
  EXPECT_TRUE(done) << "logs in " << dir;
  commands.poll();
  expect_everyone_served(run, s, commands, dir);

  int joined = 0, full = 0;
  for (int k = 0; k < 20; ++k) {
    const std::string id = "joiner" + std::to_string(k);
    joined += run.status(id) && run.status(id)->mode() != msg::MODE_REJECTED;
    full += refused(id, "fleet at capacity");
  }
  EXPECT_EQ(joined, 2) << "the capacity left 2 slots for agents outside the scenario";
  EXPECT_EQ(full, 18);
  for (int k = 0; k < 30; ++k) EXPECT_EQ(commands.of("ghost" + std::to_string(k)), 0);
  run.shutdown();
}

// 120 agents in 4 fleet_agent_swarm processes (fleet_launch --swarm 4).
TEST_F(DdsTest, HundredTwentyAgentsInFourSwarmProcesses) {
  const std::string dir = scratch_dir("swarm120");
  const std::string file = write_file(dir + "/grid120.yaml", grid_scenario("grid120", 120));
  const Scenario s = load_scenario(file);
  FleetRunOptions o = options(file, 112, dir, /*lockstep=*/false);
  o.swarm = 4;
  FleetRun run(s, o);
  CommandCounter commands(run.participant());
  run.start_all();
  const bool done = run.poll_until([&] {
    commands.poll();
    return run.all_arrived();
  }, 60.0);
  EXPECT_TRUE(done) << "logs in " << dir;
  commands.poll();
  expect_everyone_served(run, s, commands, dir);
  run.shutdown();
}

// Fast DDS 2.9.1 can deadlock a participant's teardown while remote participants
// leave (upstream issue 6502; fleet/dds/teardown_guard.hpp), and the end of every
// fleet run is that moment: 200 agents in 8 swarm processes, the daemon and the
// launcher's recorder all stop together. Each round, fleet_launch must end by itself
// with its results written and every process it started gone without SIGKILL; a
// teardown that hangs is cut by its guard (counted) with the program's exit code.
TEST_F(DdsTest, TwoHundredAgentsStoppingTogetherNeverHangAnExit) {
  const std::string kCut = "DDS teardown did not finish";
  auto occurrences = [](const std::string& text, const std::string& what) {
    int n = 0;
    for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
    return n;
  };
  const std::string dir = scratch_dir("teardown200");
  const std::string file = write_file(dir + "/grid200.yaml", grid_scenario("grid200", 200));
  int guarded = 0;
  for (int round = 0; round < 3; ++round) {
    const std::string out = dir + "/round" + std::to_string(round), json_file = out + ".json",
                      log = out + "_launch.log";
    std::filesystem::remove_all(out);
    std::filesystem::remove(json_file);
    std::filesystem::remove(log);
    ProcessGroup procs;
    const pid_t launcher =
        procs.spawn({executable_dir() + "/fleet_launch", file, "--realtime", "--swarm", "8", "--domain",
                     std::to_string(test_domain(117)), "--out-dir", out, "--json", json_file},
                    log);
    const int rc = procs.wait(launcher, 150.0);
    ASSERT_NE(rc, -1) << "round " << round << ": fleet_launch still running after 150 s; " << log;
    EXPECT_EQ(rc, 0) << "round " << round << ": " << log;
    std::ifstream in(json_file);
    ASSERT_TRUE(in) << "round " << round << ": no " << json_file << " (results not written); " << log;
    const nlohmann::json j = nlohmann::json::parse(in);
    EXPECT_EQ(j["processes"], 9) << "the daemon and 8 swarms were still running when the launcher stopped them";
    EXPECT_EQ(j["processes_killed"], 0) << "a process needed SIGKILL; " << log;
    EXPECT_EQ(j["processes_failed"], 0) << "a process crashed or failed; " << log;
    EXPECT_EQ(j["metrics"]["arrived"], 200);
    for (const auto& e : std::filesystem::directory_iterator(out))
      if (e.path().extension() == ".log") guarded += occurrences(read_text(e.path().string()), kCut);
    guarded += occurrences(read_text(log), kCut);
  }
  RecordProperty("teardowns_cut_by_their_guard", guarded);
  std::printf("teardowns cut by their guard: %d\n", guarded);
}

// A run stopped by the scenario's time limit says who did not arrive, where each one
// was and in which mode, in fleet_launch's summary and JSON (issue 26).
TEST_F(DdsTest, ARunCutByItsTimeLimitNamesWhoDidNotArrive) {
  const std::string dir = scratch_dir("time_up");
  Scenario s = load_scenario(scenario_path("hallway_10"));
  s.run.time_limit = 3.0;  // the hallway takes about 30 s
  const std::string file = write_file(dir + "/hallway_3s.yaml", scenario_to_yaml(s));
  const std::string json_file = dir + "/run.json", log = dir + "/launch.log";
  ProcessGroup procs;
  const pid_t launcher = procs.spawn({executable_dir() + "/fleet_launch", file, "--realtime", "--domain",
                                      std::to_string(test_domain(120)), "--out-dir", dir + "/out", "--json",
                                      json_file},
                                     log);
  EXPECT_EQ(procs.wait(launcher, 90.0), 3) << "a run whose agents did not arrive failed; " << log;
  std::ifstream in(json_file);
  ASSERT_TRUE(in) << log;
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["timed_out"], true);
  ASSERT_EQ(j["not_arrived"].size(), s.agents.size()) << log;
  for (const auto& a : j["not_arrived"]) {
    EXPECT_TRUE(a["mode"] == "navigating" || a["mode"] == "perturbing" || a["mode"] == "braking") << a.dump();
    EXPECT_GT(a["distance_to_goal"].get<double>(), s.controller.goal_tolerance) << a.dump();
    const std::string id = a["id"];
    const auto spec = std::find_if(s.agents.begin(), s.agents.end(), [&](const AgentSpec& x) { return x.id == id; });
    ASSERT_NE(spec, s.agents.end()) << id;
    EXPECT_NEAR(a["goal"][0].get<double>(), spec->goal.x(), 1e-9);
    EXPECT_NEAR(a["goal"][1].get<double>(), spec->goal.y(), 1e-9);
  }
  const std::string text = read_text(log);
  EXPECT_NE(text.find("not arrived         10 agents when the scenario's time was up"), std::string::npos) << text;
  EXPECT_NE(text.find("w1           navigating at ("), std::string::npos) << text;
}
