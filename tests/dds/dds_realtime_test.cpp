// The real-time DDS test: wall-clock timing, so it runs alone (RUN_SERIAL) rather
// than competing with other process-heavy tests for the two CPU cores.
#include "dds_test_support.hpp"
#include "fleet/metrics/run_metrics.hpp"

using namespace fleet;
using namespace fleet::test;

TEST_F(DdsTest, NAgentVariantInRealTimeMode) {
  const std::string name = "l_corner_5";
  const Scenario s = load_scenario(scenario_path(name));
  FleetRun run(s, options(scenario_path(name), 106, scratch_dir("realtime"), /*lockstep=*/false));
  run.start_all();
  EXPECT_TRUE(run.poll_until([&] { return run.all_arrived(); }, s.run.time_limit + 20.0));
  RunRecord r = run.record(run.settle());
  run.shutdown();
  const RunMetrics m = compute_metrics(s, r, {});
  EXPECT_EQ(m.collisions, 0) << "min separation " << m.min_separation << " m, min wall clearance "
                             << m.min_wall_clearance << " m";
}

