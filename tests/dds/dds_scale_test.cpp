// DDS tests beyond Fast DDS's default of 10 instances per topic (issue 10: a
// 14-agent fleet served 10 agents, silently): real time, so they run alone
// (RUN_SERIAL). Each checks, from an observer's own command reader, that every
// agent received commands, and from the recorder that it moved and arrived.
#include <atomic>
#include <chrono>
#include <set>
#include <sstream>
#include <thread>

#include "dds_test_support.hpp"
#include "fleet/dds/convert.hpp"
#include "fleet/metrics/run_metrics.hpp"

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
