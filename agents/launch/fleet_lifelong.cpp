// fleet_lifelong: a lifelong warehouse over DDS. Generates the warehouse of fleet_sim
// lifelong (the same world and task stream for the same seed), starts the daemon and
// the agents (real time, --swarm K processes), feeds the tasks to the daemon as the
// fleet's clock reaches each one's arrival, runs for --minutes, and reports throughput,
// task latency, stall reports, the verdict from every measured state and the daemon's
// tick budget; with --in-process also the same run in process, for the ratio.
// Exit codes (service/tools/tool_exit.hpp): 0 no collision and every process well;
// 1 the warehouse could not be generated; 2 bad command line; 3 the run failed
// (a collision, a process that died, a daemon that never ticked); 4 unexpected error.
#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "fleet/dds/teardown_guard.hpp"
#include "fleet/lifelong/lifelong_run.hpp"
#include "fleet/metrics/percentile.hpp"
#include "fleet/runtime/allocator_setup.hpp"
#include "fleet/scenario/scenario_writer.hpp"
#include "fleet/control/fleet_controller.hpp"
#include "fleet_run.hpp"
#include "metrics_json.hpp"
#include "task_feeder.hpp"
#include "tool_exit.hpp"

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

constexpr double kDwell = 2.0;           ///< s at each stop (fleet_sim lifelong's)
constexpr int kPlannerTries = 24;        ///< as run_lifelong's planner
constexpr double kStartupLimit = 120.0;  ///< s for the daemon's first tick and the task topics' match

struct Figures {
  std::size_t arrived = 0, accepted = 0, refused = 0, completed = 0, open = 0, stalled = 0;
  double throughput = 0.0;  ///< completed per hour
  double latency_median = -1, latency_p95 = -1, latency_max = -1;
};

Figures figures(const fleet::TaskFeeder& feeder, double seconds) {
  Figures f;
  std::vector<double> latencies;
  for (const auto& [id, t] : feeder.tasks()) {
    if (!t.sent) continue;
    ++f.arrived;
    if (t.answered && !t.accepted) ++f.refused;
    if (!t.accepted) continue;
    ++f.accepted;
    f.stalled += t.stalled_seen;
    if (t.has_status && t.status.state() == fleet::msg::TASK_DONE) {
      ++f.completed;
      latencies.push_back(t.status.finished_at() - t.status.accepted_at());
    } else if (!t.has_status || t.status.state() != fleet::msg::TASK_CANCELLED) {
      ++f.open;
    }
  }
  f.throughput = seconds > 0 ? 3600.0 * static_cast<double>(f.completed) / seconds : 0.0;
  if (!latencies.empty()) {
    f.latency_median = fleet::percentile(latencies, 0.5);
    f.latency_p95 = fleet::percentile(latencies, 0.95);
    f.latency_max = fleet::percentile(latencies, 1.0);
  }
  return f;
}
}  // namespace

int main(int argc, char** argv) try {
  fleet::configure_allocator();
  CLI::App app{"A lifelong warehouse over DDS: tasks fed to the daemon in real time, throughput and verdict"};
  std::size_t agents = 200;
  double minutes = 10.0, rate = 1.0;
  std::uint64_t seed = 1;
  std::string controller = "spgp", out_dir = "out/lifelong", json_out;
  bool in_process = false;
  fleet::FleetRunOptions o;
  o.lockstep = false;
  o.swarm = 4;
  app.add_option("--agents", agents, "Robots")->check(CLI::Range(1, 5000))->capture_default_str();
  app.add_option("--minutes", minutes, "Minutes of real time")->check(CLI::Range(0.05, 1440.0))->capture_default_str();
  app.add_option("--rate", rate, "Tasks per second (Poisson)")->check(CLI::Range(0.0, 1000.0))->capture_default_str();
  app.add_option("--seed", seed, "The warehouse's, the tasks' and the controller's seed")->capture_default_str();
  app.add_option("--controller", controller, "spgp, sbc, orca, nhttc or spgp_yield")
      ->check(CLI::IsMember({"sbc", "spgp", "orca", "nhttc", "spgp_yield"}))->capture_default_str();
  app.add_option("--swarm", o.swarm, "The agents in K fleet_agent_swarm processes")->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--domain", o.domain, "DDS domain id (0-232)")->check(CLI::Range(0, 232))->capture_default_str();
  app.add_option("--capacity", o.capacity, "Fleet size every process sizes its DDS limits for")
      ->check(CLI::Range(1, fleet::dds::kMaxCapacity))->capture_default_str();
  app.add_option("--out-dir", out_dir, "Directory for the scenario, logs and JSON")->capture_default_str();
  app.add_option("--json", json_out, "Write the figures to FILE");
  app.add_flag("--in-process", in_process, "Also the same warehouse, tasks and duration in process (fleet_sim lifelong)");
  if (const auto rc = fleet::tools::parse_command_line(app, argc, argv)) return *rc;

  fleet::LifelongWorld world;
  try {
    world = fleet::make_lifelong_warehouse(agents, seed);
  } catch (const std::invalid_argument& e) {
    std::cerr << "fleet_lifelong: " << e.what() << "\n";
    return fleet::tools::kExitInvalidInput;
  }
  const double seconds = 60.0 * minutes;
  world.scenario.run.time_limit = seconds + 60.0;
  std::filesystem::create_directories(out_dir);
  o.scenario_file = out_dir + "/" + world.scenario.name + ".yaml";
  {
    std::ofstream f(o.scenario_file);
    f << fleet::scenario_to_yaml(world.scenario);
    if (!f) {
      std::cerr << "fleet_lifelong: cannot write " << o.scenario_file << "\n";
      return fleet::tools::kExitInvalidInput;
    }
  }
  o.controller = controller;
  o.seed = seed;
  o.log_dir = out_dir;
  o.measure_latency = true;
  o.daemon_args = {"--planner-tries", std::to_string(kPlannerTries)};
  for (const auto& e : std::filesystem::directory_iterator(out_dir))  // a previous run's
    if (e.path().filename().string().rfind("latency_", 0) == 0) std::filesystem::remove(e.path());
  auto tasks = fleet::lifelong_tasks(world, rate, seconds, seed, kDwell);
  const std::size_t planned = tasks.size();

  const auto t0 = std::chrono::steady_clock::now();
  auto run = std::make_unique<fleet::FleetRun>(world.scenario, o);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  run->start_all();
  fleet::TaskFeeder feeder(run->participant(), std::move(tasks));
  std::printf("fleet_lifelong: %s, %zu robots in %d swarm processes on domain %d (real time), %zu tasks over %.1f "
              "min (%.3g per s)\n",
              world.scenario.name.c_str(), agents, o.swarm, o.domain, planned, minutes, rate);
  std::fflush(stdout);
  const double dt = world.scenario.controller.dt;
  const bool ready = run->poll_until([&] { return g_stop.load() || (run->daemon_tick() > 0 && feeder.matched()); },
                                     kStartupLimit);
  std::size_t died = 0;
  double first = 0.0, clock = 0.0;
  if (ready && !g_stop.load()) {
    first = static_cast<double>(run->daemon_tick()) * dt;
    auto last_check = std::chrono::steady_clock::now();
    run->poll_until([&] {
      clock = static_cast<double>(run->daemon_tick()) * dt - first;
      feeder.step(clock);
      if (std::chrono::steady_clock::now() - last_check > std::chrono::seconds(1)) {
        last_check = std::chrono::steady_clock::now();
        for (const fleet::ChildExit& e : run->check_processes()) {
          ++died;
          std::fprintf(stderr, "fleet_lifelong: %s (pid %d) ended during the run (status %d)\n", e.program.c_str(),
                       static_cast<int>(e.pid), e.status);
        }
      }
      return g_stop.load() || clock >= seconds || died > 0;
    }, seconds + 120.0);
  } else {
    std::fprintf(stderr, "fleet_lifelong: the daemon %s within %.0f s\n",
                 run->daemon_tick() == 0 ? "did not tick" : "did not match the task topics", kStartupLimit);
  }
  const fleet::MeasuredSafety measured = run->measured();
  const Figures f = figures(feeder, clock);
  run->shutdown();
  const fleet::RunTiming timing = run->timing();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::printf("%s over DDS (%s, real time, seed %llu): %.1f s of the fleet's clock, %.1f s wall\n",
              world.scenario.name.c_str(), controller.c_str(), static_cast<unsigned long long>(seed), clock, wall);
  std::printf("  tasks               %zu sent, %zu accepted, %zu refused, %zu completed, %zu open at the end\n", f.arrived,
              f.accepted, f.refused, f.completed, f.open);
  std::printf("  throughput          %.1f tasks per hour\n", f.throughput);
  std::printf("  latency             median %.1f s, p95 %.1f s, max %.1f s (acceptance to done)\n", f.latency_median,
              f.latency_p95, f.latency_max);
  std::printf("  stall reports       %zu tasks whose robot went 60 s without progress\n", f.stalled);
  std::printf("  collisions          %d (robot-robot and robot-wall, from %llu measured states); min separation %.4f m, "
              "min wall clearance %.4f m\n",
              measured.collisions, static_cast<unsigned long long>(measured.states), measured.min_separation,
              measured.min_wall_clearance);
  std::printf("  daemon ticks        %llu, %llu overran, on-time ratio %.4f (compute median %.2f ms, up to %.1f ms); "
              "%llu braking fallbacks\n",
              static_cast<unsigned long long>(timing.ticks), static_cast<unsigned long long>(timing.overruns),
              timing.on_time_ratio, timing.median_compute_ms, timing.max_compute_ms,
              static_cast<unsigned long long>(timing.fallbacks));
  std::printf("  state-to-command    median %.2f ms, p99 %.2f ms over %zu commands\n", timing.latency_median_ms,
              timing.latency_p99_ms, timing.latency_samples);
  nlohmann::json j;
  j["world"] = world.scenario.name;
  j["agents"] = agents;
  j["rate"] = rate;
  j["seed"] = seed;
  j["controller"] = controller;
  j["swarm"] = o.swarm;
  j["seconds"] = clock;
  j["wall_s"] = wall;
  j["tasks"] = {{"sent", f.arrived}, {"accepted", f.accepted}, {"refused", f.refused}, {"completed", f.completed},
                {"open", f.open}, {"stall_reports", f.stalled}};
  j["throughput_per_hour"] = f.throughput;
  j["latency"] = {{"median", f.latency_median}, {"p95", f.latency_p95}, {"max", f.latency_max}};
  j["collisions"] = measured.collisions;
  j["measured_states"] = measured.states;
  j["min_separation"] = measured.min_separation;
  j["min_wall_clearance"] = measured.min_wall_clearance;
  j["ticks"] = timing.ticks;
  j["overruns"] = timing.overruns;
  j["on_time_ratio"] = timing.on_time_ratio;
  j["median_compute_ms"] = timing.median_compute_ms;
  j["max_compute_ms"] = timing.max_compute_ms;
  j["fallbacks"] = timing.fallbacks;
  j["processes_died"] = died;
  if (in_process) {
    fleet::LifelongOptions lo;
    lo.controller.controller = fleet::parse_controller(controller);
    lo.controller.seed = seed;
    lo.duration_s = seconds;
    lo.arrival_rate = rate;
    lo.task_seed = seed;
    lo.dwell_s = kDwell;
    const fleet::LifelongResult r = fleet::run_lifelong(world, lo);
    std::printf("  in process          %.1f tasks per hour (%llu completed), latency median %.1f s, p95 %.1f s; "
                "%llu collisions; DDS / in process throughput %.3f\n",
                r.throughput_per_hour, static_cast<unsigned long long>(r.tasks_completed), r.latency_median,
                r.latency_p95, static_cast<unsigned long long>(r.collisions + r.wall_collisions),
                r.throughput_per_hour > 0 ? f.throughput / r.throughput_per_hour : 0.0);
    j["in_process"] = fleet::lifelong_to_json(controller, agents, rate, seed, r);
  }
  std::fflush(stdout);
  if (!json_out.empty()) {
    std::ofstream out(json_out);
    out << j.dump(2) << "\n";
    if (!out) std::fprintf(stderr, "fleet_lifelong: cannot write %s\n", json_out.c_str());
  }
  const bool ok = ready && died == 0 && measured.collisions == 0;
  const int rc = ok ? fleet::tools::kExitOk : fleet::tools::kExitRunFailed;
  {
    const fleet::dds::TeardownGuard guard("fleet_lifelong", 3 * fleet::dds::kTeardownSeconds, rc);
    run.reset();
  }
  return rc;
} catch (...) {
  return fleet::tools::exit_code_of_current_exception("fleet_lifelong");
}
