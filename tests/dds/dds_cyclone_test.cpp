// A third-party agent on Cyclone DDS (agents/cyclone/fleet_cyclone_agent, C API) in a
// fleet beside fleet_agents on Fast DDS, the Fast DDS daemon and the Fast DDS recorder:
// lockstep (equal to the in-process simulator, bit for bit) and real time. Domains 124
// and 125. Every process keeps to this host: Fast DDS through deploy/fastdds/local_host.xml
// (dds_test_support.hpp), Cyclone through deploy/cyclonedds/local_host.xml (loopback
// only, no multicast, the one peer 127.0.0.1), both unless the user set their own.
#include <cstdlib>

#include "dds_test_support.hpp"
#include "fleet/metrics/run_metrics.hpp"
#include "fleet/realtime/latency_log.hpp"
#include "fleet/sim/simulator.hpp"

using namespace fleet;
using namespace fleet::test;

namespace {

/// Inherited by every Cyclone process these tests start.
const std::string kCycloneConfig = [] {
  setenv("CYCLONEDDS_URI", "file://" FLEET_CYCLONE_CONFIG, 0);
  return std::string(std::getenv("CYCLONEDDS_URI"));
}();


class CycloneAgentTest : public DdsTest {};

/// Doorway with agent `a` on Cyclone DDS and `b` on fleet_agent (Fast DDS).
FleetRunOptions mixed_options(const std::string& file, int domain, const std::string& logs, bool lockstep) {
  FleetRunOptions o = options(file, domain, logs, lockstep);
  o.agent_programs = {{"a", "fleet_cyclone_agent"}};
  return o;
}

/// What the Cyclone agent's log says about its wire: its configuration and that its
/// command reader matched the Fast DDS daemon's writer.
void expect_cyclone_agent_spoke(const std::string& log_dir) {
  const std::string log = read_text(log_dir + "/agent_a.log");
  EXPECT_NE(log.find("Cyclone DDS configuration: " + kCycloneConfig), std::string::npos) << log;
  EXPECT_NE(log.find("command reader matched 1 writer(s)"), std::string::npos) << log;
}

}  // namespace

TEST_F(CycloneAgentTest, LockstepMixedFleetEqualsTheInProcessSimulator) {
  const std::string name = "doorway";
  const Scenario s = load_scenario(scenario_path(name));
  const std::string logs = scratch_dir("cyclone_lockstep");
  FleetRunOptions o = mixed_options(scenario_path(name), 124, logs, /*lockstep=*/true);
  // Wide timeouts, as the lockstep equality test of dds_integration_test.cpp: a loaded
  // machine must not make the daemon hold an agent as stale, which changes the run.
  o.watchdog = 2.0;
  o.daemon_args = {"--lockstep-timeout", "1.5"};
  RunRecord dds_run;
  {
    FleetRun run(s, o);
    run.start_all();
    EXPECT_TRUE(run.poll_until([&] { return run.all_arrived(); }, 240.0)) << "not every agent arrived; logs in " << logs;
    dds_run = run.record(run.settle());
    EXPECT_EQ(run.missing_ticks(), 0u) << "state ticks missing; logs in " << logs;
    run.shutdown();
  }
  expect_cyclone_agent_spoke(logs);
  for (AgentTrack& t : dds_run.agents) t.arrival_time = arrival_time(t, dds_run.dt, s.controller.goal_tolerance);
  const RunMetrics m = compute_metrics(s, dds_run, {});
  EXPECT_EQ(m.arrived, m.agents);
  EXPECT_EQ(m.collisions, 0);

  SimulatorOptions so;
  so.seed = o.seed;
  Simulator sim(s, so);
  const RunRecord& local = sim.run();
  EXPECT_TRUE(same_trajectories(dds_run, local));
}

TEST_F(CycloneAgentTest, RealTimeMixedFleetArrivesWithoutCollision) {
  const std::string name = "doorway";
  const Scenario s = load_scenario(scenario_path(name));
  const std::string logs = scratch_dir("cyclone_realtime");
  FleetRunOptions o = mixed_options(scenario_path(name), 125, logs, /*lockstep=*/false);
  o.measure_latency = true;
  FleetRun run(s, o);
  run.start_all();
  EXPECT_TRUE(run.poll_until([&] { return run.all_arrived(); }, s.run.time_limit + 20.0))
      << "not every agent arrived; logs in " << logs;
  RunRecord r = run.record(run.settle());
  run.shutdown();
  expect_cyclone_agent_spoke(logs);
  for (AgentTrack& t : r.agents) t.arrival_time = arrival_time(t, r.dt, s.controller.goal_tolerance);
  const RunMetrics m = compute_metrics(s, r, {});
  EXPECT_EQ(m.arrived, m.agents);
  EXPECT_EQ(m.collisions, 0) << "min separation " << m.min_separation << " m, min wall clearance "
                             << m.min_wall_clearance << " m";
  // The Cyclone agent was commanded throughout: it recorded the latency of its answers.
  std::vector<LatencySample> latencies;
  read_latency_log(logs + "/latency_agent_a.txt", latencies);
  EXPECT_GT(latencies.size(), 100u);
}
