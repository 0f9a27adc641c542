// The forked worker pool of fleet_experiments and the metrics JSON records.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "fleet/metrics/run_metrics.hpp"
#include "fleet/sim/experiment.hpp"
#include "job_pool.hpp"
#include "metrics_json.hpp"

using namespace fleet;

namespace {

TEST(JobPool, ResultsComeBackInJobOrderWhateverFinishesFirst) {
  std::vector<Job> jobs;
  for (int k = 0; k < 6; ++k)
    jobs.push_back([k] {
      ::usleep(static_cast<useconds_t>((6 - k) * 20000));  // later jobs finish first
      return std::to_string(k * k) + ":" + std::to_string(::getpid());
    });
  std::size_t calls = 0;
  const auto out = run_jobs(jobs, 3, [&](std::size_t done, std::size_t total) {
    EXPECT_EQ(done, ++calls);
    EXPECT_EQ(total, 6u);
  });
  ASSERT_EQ(out.size(), 6u);
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(out[k].substr(0, out[k].find(':')), std::to_string(k * k));
    EXPECT_NE(out[k].substr(out[k].find(':') + 1), std::to_string(::getpid())) << "ran in a child";
  }
}

TEST(JobPool, LargeResultsAreNotTruncated) {
  const auto out = run_jobs({[] { return std::string(1 << 20, 'x'); }}, 1);
  EXPECT_EQ(out.at(0).size(), 1u << 20);
}

TEST(JobPool, AThrowingJobIsReportedByIndexAndMessage) {
  std::vector<Job> jobs{[] { return std::string("ok"); },
                        []() -> std::string { throw std::runtime_error("goal of agent b unreachable"); }};
  try {
    run_jobs(jobs, 2);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("job 1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("unreachable"), std::string::npos) << e.what();
  }
}

TEST(JobPool, AChildThatDiesIsReported) {
  std::vector<Job> jobs{[]() -> std::string { std::abort(); }};
  EXPECT_THROW(run_jobs(jobs, 1), std::runtime_error);
  EXPECT_THROW(run_jobs(jobs, 0), std::invalid_argument);
}

TEST(MetricsJson, RoundTripsEveryField) {
  RunMetrics m;
  m.success = true;
  m.agents = 3;
  m.arrived = 3;
  m.makespan = 21.5;
  m.mean_time_to_goal = 18.25;
  m.path_deviation = 0.625;
  m.perturbations = 4;
  m.filter_cpu_ms_per_tick = 1.5;
  m.aligned_samples = 40;
  m.missing_samples = 2;
  const RunMetrics back = metrics_from_json(metrics_to_json(m));
  EXPECT_EQ(metrics_to_json(back), metrics_to_json(m));
  EXPECT_DOUBLE_EQ(back.mean_time_to_goal, 18.25);
  EXPECT_EQ(back.missing_samples, 2);
  EXPECT_THROW(metrics_from_json(nlohmann::json::object()), nlohmann::json::exception);
}

TEST(MetricsJson, ARealOneAgentRunRoundTrips) {
  // One agent has no pairs and no walls here: min separation and wall clearance are
  // infinite, which JSON can only carry as null.
  Scenario s;
  s.world.bounds = {Vec2(-3, -3), Vec2(3, 3)};
  AgentSpec a;
  a.id = "solo";
  a.start = Vec2(-1, 0);
  a.goal = Vec2(1, 0);
  s.agents = {a};
  s.run.time_limit = 10;
  SimulatorOptions o;
  const RunMetrics m = run_experiment(s, o).metrics;
  ASSERT_TRUE(std::isinf(m.min_separation));
  const RunMetrics back = metrics_from_json(nlohmann::json::parse(metrics_to_json(m).dump()));
  EXPECT_TRUE(std::isinf(back.min_separation));
  EXPECT_TRUE(back.success);
  EXPECT_DOUBLE_EQ(back.makespan, m.makespan);
}

TEST(MetricsJson, MetricsOfAnIncompleteRecordingRoundTrip) {
  // A DDS recording whose second agent has no sample at all: nothing to compare,
  // so separation and clearance stay infinite (null in JSON); no field may be
  // NaN, which JSON could not carry either.
  Scenario s;
  s.world.bounds = {Vec2(-3, -3), Vec2(3, 3)};
  RunRecord r;
  r.dt = 0.1;
  r.ticks = 3;
  AgentTrack a, b;
  a.position = {{0, 0}, {0.1, 0}};
  a.velocity = {{0, 0}, {1, 0}};
  a.radius = b.radius = 0.2;
  r.agents = {a, b};
  const RunMetrics m = compute_metrics(s, r, {{{0, 0}}, {}});
  ASSERT_EQ(m.aligned_samples, 0);
  const nlohmann::json j = nlohmann::json::parse(metrics_to_json(m).dump());
  for (const auto& [name, value] : j.items()) {
    if (value.is_number_float()) {
      EXPECT_TRUE(std::isfinite(value.get<double>())) << name;
    }
  }
  const RunMetrics back = metrics_from_json(j);
  EXPECT_TRUE(std::isinf(back.min_separation));
  EXPECT_FALSE(back.success);
  EXPECT_EQ(metrics_to_json(back), metrics_to_json(m));
}

}  // namespace
