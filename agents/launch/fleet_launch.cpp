// fleet_launch: the whole fleet over DDS for one scenario: starts fleet_daemon and
// one fleet_agent process per agent, waits until every agent has arrived (or the
// scenario's time limit), stops them, prints the metrics and writes CSV/JSON/SVG.
#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "fleet/runtime/allocator_setup.hpp"
#include "fleet/metrics/run_metrics.hpp"
#include "fleet/report/svg_picture.hpp"
#include "fleet/report/trajectory_csv.hpp"
#include "fleet/scenario/scenario_loader.hpp"
#include "fleet/sim/experiment.hpp"
#include "fleet_run.hpp"

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }
}  // namespace

int main(int argc, char** argv) {
  fleet::configure_allocator();
  CLI::App app{"Run a scenario as a fleet of processes over Fast DDS and report its metrics"};
  fleet::FleetRunOptions o;
  std::string out_dir = "out";
  bool realtime = false;
  app.add_option("scenario", o.scenario_file, "Scenario YAML")->required();
  app.add_option("--controller", o.controller, "sbc, spgp, orca or nhttc")
      ->check(CLI::IsMember({"sbc", "spgp", "orca", "nhttc"}));
  app.add_option("--qp-solver", o.qp_solver, "The daemon's safety-filter QP: auto or ipopt")
      ->check(CLI::IsMember({"auto", "ipopt"}));
  app.add_option("--seed", o.seed, "Random seed");
  app.add_option("--domain", o.domain, "DDS domain id (0-232)")->check(CLI::Range(0, 232));
  app.add_flag("--realtime", realtime, "Real-time mode instead of lockstep");
  app.add_option("--out-dir", out_dir, "Directory for logs, CSV, JSON and SVG");
  CLI11_PARSE(app, argc, argv);
  o.lockstep = !realtime;

  fleet::Scenario s;
  try {
    s = fleet::load_scenario(o.scenario_file);
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 1;
  }
  std::filesystem::create_directories(out_dir);
  o.log_dir = out_dir;
  const auto t0 = std::chrono::steady_clock::now();
  fleet::RunRecord rec;
  bool arrived = false;
  {
    fleet::FleetRun run(s, o);
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    run.start_all();
    std::printf("fleet_launch: daemon and %zu agent processes on domain %d (%s)\n", s.agents.size(), o.domain,
                o.lockstep ? "lockstep" : "real-time");
    const double wall_limit = o.lockstep ? 600.0 : s.run.time_limit + 10.0;
    arrived = run.poll_until([&] {
      if (g_stop.load() || run.all_arrived()) return true;
      for (std::size_t i = 0; i < s.agents.size(); ++i)
        if (run.latest_tick(i) * s.controller.dt >= s.run.time_limit) return true;
      return false;
    }, wall_limit) && run.all_arrived();
    rec = run.record();
    if (const std::size_t lost = run.missing_ticks())
      std::fprintf(stderr, "fleet_launch: %zu agent ticks have no recorded state (lost, or skipped while the daemon held an agent as stale); metrics cover the first %d ticks\n",
                   lost, rec.ticks);
    run.shutdown();
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  rec.timed_out = !arrived;
  for (fleet::AgentTrack& t : rec.agents) t.arrival_time = fleet::arrival_time(t, rec.dt, s.controller.goal_tolerance);
  fleet::SimulatorOptions so;
  so.controller = fleet::parse_controller(o.controller);
  so.qp_solver = fleet::parse_qp_solver(o.qp_solver);
  so.seed = o.seed;
  const auto solo = fleet::solo_trajectories(s, so);
  const fleet::RunMetrics m = fleet::compute_metrics(s, rec, solo);
  std::printf("%s over DDS (%s, %s, seed %llu): %.1f s wall\n", s.name.c_str(), o.controller.c_str(),
              o.lockstep ? "lockstep" : "real-time", static_cast<unsigned long long>(o.seed), wall);
  std::printf("  success             %s (%d/%d arrived, %d collisions)\n", m.success ? "yes" : "no", m.arrived,
              m.agents, m.collisions);
  std::printf("  avg velocity change %.4f m/s per tick\n", m.avg_delta_velocity);
  std::printf("  path deviation      %.3f m\n", m.path_deviation);
  std::printf("  makespan            %.2f s (ratio %.2f)\n", m.makespan, m.makespan_ratio);
  std::printf("  min separation      %.4f m\n", m.min_separation);
  const std::string base = out_dir + "/" + s.name + "_dds_" + o.controller + "_s" + std::to_string(o.seed);
  std::string err;
  fleet::write_trajectory_csv_file(rec, base + ".csv", &err);
  fleet::write_svg_file(s, rec, {}, base + ".svg", &err);
  std::printf("  wrote %s.{csv,svg}; process logs in %s/\n", base.c_str(), out_dir.c_str());
  return m.success ? 0 : 3;
}
