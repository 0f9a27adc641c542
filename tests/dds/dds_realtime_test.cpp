// The real-time DDS test: wall-clock timing, so it runs alone (RUN_SERIAL) rather
// than competing with other process-heavy tests for the two CPU cores.
#include "dds_test_support.hpp"
#include "fleet/metrics/run_metrics.hpp"
#include "fleet/scenario/mini_games.hpp"
#include "fleet/scenario/scenario_writer.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <vector>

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


namespace {
/// Processes that keep every core busy at the run's own priority, killed on scope exit.
class CpuHogs {
 public:
  explicit CpuHogs(int n) {
    for (int i = 0; i < n; ++i) {
      const pid_t pid = fork();
      if (pid == 0) {
        volatile std::uint64_t x = 0;
        for (;;) x = x + 1;
      }
      if (pid > 0) pids_.push_back(pid);
    }
  }
  ~CpuHogs() {
    for (const pid_t p : pids_) kill(p, SIGKILL);
    for (const pid_t p : pids_) waitpid(p, nullptr, 0);
  }
  std::size_t size() const { return pids_.size(); }

 private:
  std::vector<pid_t> pids_;
};
}  // namespace

namespace {

// The smallest gap between two agents' measured states of one tick, or between an
// agent's measured state and a wall, over every recorded tick (none interpolated).
struct MeasuredClearance {
  double worst = 1e9;  ///< m; below 0: an overlap
  std::string where;
};
MeasuredClearance measured_clearance(const Scenario& s, const FleetRun& run) {
  MeasuredClearance c;
  const WallMap walls = s.world.wall_map();
  auto note = [&](double gap, const std::string& what, std::uint64_t k) {
    if (gap >= c.worst) return;
    c.worst = gap;
    c.where = "smallest gap " + std::to_string(gap) + " m, " + what + " at tick " + std::to_string(k);
  };
  for (std::size_t i = 0; i < s.agents.size(); ++i)
    for (const auto& [k, si] : run.track(i)) {
      note(walls.clearance(si.position, 1.0) - s.agents[i].radius, s.agents[i].id + " and a wall", k);
      for (std::size_t j = i + 1; j < s.agents.size(); ++j)
        if (const auto it = run.track(j).find(k); it != run.track(j).end())
          note((si.position - it->second.position).norm() - s.agents[i].radius - s.agents[j].radius,
               s.agents[i].id + " and " + s.agents[j].id, k);
    }
  return c;
}

}  // namespace

/// Both cores hogged by busy processes while the agent processes and the daemon run
/// `file` in real time: ticks come late and commands miss their steps, and the fleet
/// must stay safe: no collision, no speed above the limit, and every agent either
/// arrives or brakes to rest.
static void expect_safe_under_cpu_starvation(const std::string& file, int domain, const std::string& logs) {
  const Scenario s = load_scenario(file);
  const CpuHogs hogs(2);
  ASSERT_EQ(hogs.size(), 2u);
  FleetRun run(s, options(file, domain, logs, /*lockstep=*/false));
  run.start_all();
  run.poll_until([&] { return run.all_arrived(); }, s.run.time_limit + 20.0);
  RunRecord r = run.record(run.settle());
  std::vector<double> final_speed;
  for (std::size_t i = 0; i < s.agents.size(); ++i) final_speed.push_back(run.latest(i).velocity.norm());
  std::vector<bool> at_goal;
  for (std::size_t i = 0; i < s.agents.size(); ++i) at_goal.push_back(run.at_goal(i));
  const MeasuredClearance measured = measured_clearance(s, run);
  run.shutdown();
  const RunMetrics m = compute_metrics(s, r, {});
  EXPECT_EQ(m.collisions, 0) << "min separation " << m.min_separation << " m, min wall clearance "
                             << m.min_wall_clearance << " m in the record (" << run.interpolated_ticks()
                             << " agent ticks interpolated); measured states only: " << measured.where
                             << "; logs in " << logs;
  // The whole run, past any gap the record ends at, without interpolation.
  EXPECT_GE(measured.worst, -1e-6) << measured.where << "; logs in " << logs;
  EXPECT_GT(r.ticks, 100);
  double top = 0.0;
  for (std::size_t i = 0; i < r.agents.size(); ++i)
    for (const Vec2& v : r.agents[i].velocity) top = std::max(top, v.norm() / s.agents[i].max_speed);
  EXPECT_LE(top, 1.0 + 1e-9) << "fastest recorded speed over its limit (ratio)";
  int arrived = 0;
  for (std::size_t i = 0; i < s.agents.size(); ++i) {
    arrived += at_goal[i];
    EXPECT_TRUE(at_goal[i] || final_speed[i] < 1e-3) << s.agents[i].id << " neither arrived nor at rest: speed "
                                                     << final_speed[i];
  }
  std::printf("%s starved: %d/%zu arrived, smallest measured gap %.4f m (%s)\n", s.name.c_str(), arrived,
              s.agents.size(), measured.worst, measured.where.c_str());
}

TEST_F(DdsTest, RealTimeUnderCpuStarvationHasNoCollisionNorOverspeed) {
  expect_safe_under_cpu_starvation(scenario_path("hallway_10"), 107, scratch_dir("starved"));
}

// The T-junction where a robot once sat 0.11 m inside the stem's corner for 47 s
// while other jobs kept both cores busy (issue 20).
TEST_F(DdsTest, TJunctionUnderCpuStarvationHasNoCollisionNorOverspeed) {
  expect_safe_under_cpu_starvation(scenario_path("tjunction_6"), 118, scratch_dir("starved_tjunction"));
}

// Twenty agents through one doorway: the densest of the mini-games in real time.
TEST_F(DdsTest, TwentyAgentDoorwayUnderCpuStarvationHasNoCollisionNorOverspeed) {
  const std::string dir = scratch_dir("starved_doorway20");
  const std::string file = write_file(dir + "/doorway_20.yaml", scenario_to_yaml(make_mini_game(MiniGame::Doorway, 20)));
  expect_safe_under_cpu_starvation(file, 119, dir);
}
