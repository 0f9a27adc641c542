// fleet_sim: the deterministic in-process simulator (no DDS).
//   fleet_sim run SCENARIO [--controller sbc|spgp|orca|nhttc] [--qp-solver auto|ipopt] [--seed N] [--out-dir DIR]
//       writes DIR/<scenario>_<controller>_s<seed>.{csv,json,svg}, prints metrics
//   fleet_sim batch SCENARIO... [--controllers sbc,spgp,...] [--json FILE] [--seeds 10] [--markdown]
//       many scenarios x controllers x seeds; progress on stderr, summary table
//   fleet_sim lifelong [--agents 50] [--minutes 10] [--rate 0.1] [--controller spgp|orca] [--seed N] [--json FILE]
//       a generated warehouse whose tasks keep arriving (lifelong_run.hpp); throughput, latency, verdict
// Exit codes (tool_exit.hpp), as fleet_launch's: 0 the run succeeded (batch: every
// run was made, whatever its outcome; the table reports failures); 1 a scenario
// refused or an output not written; 2 bad command line; 3 the run failed (an agent
// not at its goal in time, or a collision); 4 unexpected error.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "fleet/lifelong/lifelong_run.hpp"
#include "fleet/runtime/allocator_setup.hpp"
#include "fleet/report/svg_picture.hpp"
#include "fleet/report/trajectory_csv.hpp"
#include "fleet/report/world_json.hpp"
#include "fleet/scenario/scenario_loader.hpp"
#include "fleet/sim/experiment.hpp"
#include "fleet/study/summary.hpp"
#include "metrics_json.hpp"
#include "tool_exit.hpp"

namespace {

using namespace fleet;
using nlohmann::json;

void print_metrics(const std::string& label, const RunMetrics& m) {
  std::printf("%s\n", label.c_str());
  std::printf("  success             %s (%d/%d arrived, %d collisions)\n", m.success ? "yes" : "no",
              m.arrived, m.agents, m.collisions);
  std::printf("  avg velocity change %.4f m/s per tick\n", m.avg_delta_velocity);
  std::printf("  path deviation      %.3f m (Hausdorff to solo run, mean over agents)\n", m.path_deviation);
  std::printf("  makespan            %.2f s (ratio %.2f)\n", m.makespan, m.makespan_ratio);
  std::printf("  min separation      %.4f m, min wall clearance %.4f m\n", m.min_separation,
              m.min_wall_clearance);
  std::printf("  deadlocks %d, perturbations %d, QP solves %d (%.2f/tick), filter %.2f ms/tick wall "
              "%.2f ms CPU, fallbacks %d, simulated %.1f s\n",
              m.deadlocks, m.perturbations, m.qp_solves, m.qp_solves_per_tick, m.filter_ms_per_tick,
              m.filter_cpu_ms_per_tick, m.fallbacks, m.sim_time);
  if (!m.qp_solver.empty())
    std::printf("  QP solver %s: %d components, %d certified fast path, %d Ipopt (%d calls, %d fast answers "
                "refused), %d unsolved given a feasible fast iterate, %d the least-violating one, largest %d agents\n",
                m.qp_solver.c_str(), m.qp_solves, m.fast_solves, m.ipopt_components, m.ipopt_calls,
                m.fast_rejected, m.feasible_fallbacks, m.least_violation_fallbacks, m.largest_component);
}

int lifelong(std::size_t agents, double minutes, double rate, const std::string& controller,
             const std::string& qp_solver, std::uint64_t seed, const std::string& json_out) {
  const LifelongWorld w = make_lifelong_warehouse(agents, seed);
  LifelongOptions o;
  o.controller.controller = parse_controller(controller);
  o.controller.qp_solver = parse_qp_solver(qp_solver);
  o.controller.seed = seed;
  o.duration_s = 60.0 * minutes;
  o.arrival_rate = rate;
  o.task_seed = seed;
  std::printf("%s: %zu robots, %zu picks, %zu stations, %.0f m x %.0f m; %.3g tasks/s for %.1f min, %s\n",
              w.scenario.name.c_str(), agents, w.picks.size(), w.stations.size(),
              w.scenario.world.bounds.size().x(), w.scenario.world.bounds.size().y(), rate, minutes,
              controller.c_str());
  const LifelongResult r = run_lifelong(w, o);
  std::printf("  tasks               %llu arrived, %llu completed, %llu open at the end, %llu refused, %llu abandoned\n",
              static_cast<unsigned long long>(r.tasks_arrived), static_cast<unsigned long long>(r.tasks_completed),
              static_cast<unsigned long long>(r.tasks_open), static_cast<unsigned long long>(r.tasks_refused),
              static_cast<unsigned long long>(r.tasks_abandoned));
  std::printf("  throughput          %.1f tasks per hour\n", r.throughput_per_hour);
  std::printf("  latency             median %.1f s, p95 %.1f s, max %.1f s (acceptance to done); wait median %.1f s\n",
              r.latency_median, r.latency_p95, r.latency_max, r.wait_median);
  std::printf("  robots idle         %.1f %% of robot-time\n", 100.0 * r.idle_share);
  std::printf("  deadlocks %llu, perturbations %llu (%.1f per hour)\n", static_cast<unsigned long long>(r.deadlocks),
              static_cast<unsigned long long>(r.perturbations),
              3600.0 * static_cast<double>(r.perturbations) / r.simulated_s);
  std::printf("  collisions          %llu between robots, %llu with walls; min separation %.4f m, min wall "
              "clearance %.4f m\n",
              static_cast<unsigned long long>(r.collisions), static_cast<unsigned long long>(r.wall_collisions),
              r.min_separation, r.min_wall_clearance);
  std::printf("  without progress    longest %.1f s (%s); %zu reports over %.0f s; %llu new plans after %.0f s\n",
              r.longest_without_progress_s, r.longest_without_progress.c_str(), r.stalls.size(), o.stall_report_s,
              static_cast<unsigned long long>(r.stall_replans), o.replan_after_s);
  std::printf("  cost per tick       filter CPU median %.3f ms, p99 %.3f, max %.3f; whole tick median %.3f, p99 %.3f; "
              "largest component %d\n",
              r.filter_ms_median, r.filter_ms_p99, r.filter_ms_max, r.tick_ms_median, r.tick_ms_p99,
              r.largest_component);
  std::printf("  wall time           %.1f s for %.1f simulated s (%.2fx real time)\n", r.wall_s, r.simulated_s,
              r.simulated_s / r.wall_s);
  if (!json_out.empty()) {
    std::ofstream out(json_out);
    out << lifelong_to_json(controller, agents, rate, seed, r).dump(2) << "\n";
    if (!out) {
      std::cerr << "cannot write " << json_out << "\n";
      return tools::kExitInvalidInput;
    }
  }
  return r.collisions == 0 && r.wall_collisions == 0 ? 0 : tools::kExitRunFailed;
}

Scenario load_or_exit(const std::string& file) {
  try {
    return load_scenario(file);
  } catch (const ScenarioError& e) {
    std::cerr << e.what() << "\n";
    std::exit(tools::kExitInvalidInput);
  }
}

int run_one(const std::string& file, const std::string& controller, const std::string& qp_solver,
            std::uint64_t seed, const std::string& out_dir) {
  const Scenario s = load_or_exit(file);
  SimulatorOptions o;
  o.controller = parse_controller(controller);
  o.qp_solver = parse_qp_solver(qp_solver);
  o.seed = seed;
  const Experiment e = run_experiment(s, o);
  const std::string label = s.name + " " + controller + " seed " + std::to_string(seed);
  print_metrics(label, e.metrics);
  if (!out_dir.empty()) {
    std::filesystem::create_directories(out_dir);
    const std::string base = out_dir + "/" + s.name + "_" + controller + "_s" + std::to_string(seed);
    std::string err;
    if (!write_trajectory_csv_file(e.record, base + ".csv", &err) ||
        !write_svg_file(s, e.record, e.nominal_paths, base + ".svg", &err) ||
        !write_world_json_file(s, base + "_world.json", &err)) {
      std::cerr << err << "\n";
      return tools::kExitInvalidInput;
    }
    std::ofstream json_file(base + ".json");
    if (!(json_file << metrics_to_json(e.metrics).dump(2) << "\n")) {
      std::cerr << base << ".json: cannot write\n";
      return tools::kExitInvalidInput;
    }
    std::printf("  wrote %s.{csv,json,svg} and %s_world.json\n", base.c_str(), base.c_str());
  }
  return e.metrics.success ? tools::kExitOk : tools::kExitRunFailed;
}

struct Stat {
  std::vector<double> v;
  void add(double x) { v.push_back(x); }
  double mean() const { return summarize(v).mean; }
  std::string pm(int decimals) const { return format_mean_std(summarize(v), decimals); }
};

int batch(const std::vector<std::string>& files, const std::vector<std::string>& controllers,
          const std::string& qp_solver, int seeds, std::uint64_t first_seed, bool markdown, const std::string& json_out) {
  json all = json::array();
  struct Row {
    std::string scenario, controller;
    Stat sr, dv, pd, makespan, collisions, deadlocks, perturbations, solves;
  };
  std::vector<Row> rows;
  const int total = static_cast<int>(files.size() * controllers.size()) * seeds;
  int done = 0;
  for (const std::string& f : files) {
    const Scenario s = load_or_exit(f);
    for (const std::string& c : controllers) {
      Row row{s.name, c, {}, {}, {}, {}, {}, {}, {}, {}};
      for (int k = 0; k < seeds; ++k) {
        SimulatorOptions o;
        o.controller = parse_controller(c);
        o.qp_solver = parse_qp_solver(qp_solver);
        o.seed = first_seed + static_cast<std::uint64_t>(k);
        const Experiment e = run_experiment(s, o);
        const RunMetrics& m = e.metrics;
        row.sr.add(m.success ? 100.0 : 0.0);
        row.dv.add(m.avg_delta_velocity);
        row.pd.add(m.path_deviation);
        if (m.makespan >= 0) row.makespan.add(m.makespan);
        row.collisions.add(m.collisions);
        row.deadlocks.add(m.deadlocks);
        row.perturbations.add(m.perturbations);
        row.solves.add(m.qp_solves_per_tick);
        json j = metrics_to_json(m);
        j["scenario"] = s.name;
        j["controller"] = c;
        j["seed"] = o.seed;
        all.push_back(j);
        std::fprintf(stderr, "[%d/%d] %s %s seed %llu: %s, %.1f s simulated\n", ++done, total,
                     s.name.c_str(), c.c_str(), static_cast<unsigned long long>(o.seed),
                     m.success ? "success" : "FAIL", m.sim_time);
      }
      rows.push_back(row);
    }
  }
  if (markdown) {
    std::printf("| scenario | method | SR (%%) | avg dV | path deviation (m) | makespan (s) | collisions | deadlocks | perturbations |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|\n");
  } else {
    std::printf("%-16s %-6s %-16s %-18s %-16s %-16s %-10s %-10s %-10s\n", "scenario", "method", "SR%",
                "avg_dV", "path_dev_m", "makespan_s", "collisions", "deadlocks", "perturb");
  }
  for (const Row& r : rows) {
    const std::string ms = r.makespan.v.empty() ? "-" : r.makespan.pm(1);
    if (markdown)
      std::printf("| %s | %s | %s | %s | %s | %s | %.1f | %.1f | %.1f |\n", r.scenario.c_str(),
                  r.controller.c_str(), r.sr.pm(0).c_str(), r.dv.pm(4).c_str(), r.pd.pm(3).c_str(),
                  ms.c_str(), r.collisions.mean(), r.deadlocks.mean(), r.perturbations.mean());
    else
      std::printf("%-16s %-6s %-16s %-18s %-16s %-16s %-10.1f %-10.1f %-10.1f\n", r.scenario.c_str(),
                  r.controller.c_str(), r.sr.pm(0).c_str(), r.dv.pm(4).c_str(), r.pd.pm(3).c_str(),
                  ms.c_str(), r.collisions.mean(), r.deadlocks.mean(), r.perturbations.mean());
  }
  if (!json_out.empty()) {
    std::ofstream out(json_out);
    if (!(out << all.dump(2) << "\n")) {
      std::cerr << json_out << ": cannot write\n";
      return tools::kExitInvalidInput;
    }
  }
  return tools::kExitOk;
}

}  // namespace

int main(int argc, char** argv) try {
  fleet::configure_allocator();
  CLI::App app{"Deterministic in-process fleet simulator (SBC, SPGP, ORCA, NH-TTC)"};
  app.require_subcommand(1);

  std::string file, controller = "spgp", out_dir, qp_solver = "auto";
  const auto qp_solver_option = [&](CLI::App* cmd) {
    cmd->add_option("--qp-solver", qp_solver,
                    "SBC/SPGP safety-filter QP: auto (certified fast path, Ipopt where needed) or ipopt (every component)")
        ->check(CLI::IsMember({"auto", "ipopt"}));
  };
  std::uint64_t seed = 1;
  auto* run_cmd = app.add_subcommand("run", "Run one scenario; write CSV, JSON metrics and SVG");
  run_cmd->add_option("scenario", file, "Scenario YAML")->required();
  run_cmd->add_option("--controller", controller, "sbc, spgp, orca, nhttc or spgp_yield (SPGP that gives way)")->check(CLI::IsMember({"sbc", "spgp", "orca", "nhttc", "spgp_yield"}));
  run_cmd->add_option("--seed", seed, "Random seed");
  run_cmd->add_option("--out-dir", out_dir, "Directory for the CSV, JSON and SVG files");
  qp_solver_option(run_cmd);

  std::vector<std::string> files, controllers{"sbc", "spgp"};
  int seeds = 10;
  std::uint64_t first_seed = 1;
  bool markdown = false;
  std::string json_out;
  auto* batch_cmd = app.add_subcommand("batch", "Many scenarios x controllers x seeds; summary table");
  batch_cmd->add_option("scenarios", files, "Scenario YAML files")->required();
  batch_cmd->add_option("--controllers", controllers, "Controllers")->delimiter(',')
      ->check(CLI::IsMember({"sbc", "spgp", "orca", "nhttc", "spgp_yield"}));
  batch_cmd->add_option("--seeds", seeds, "Seeds per scenario and controller")->check(CLI::Range(1, 10000));
  batch_cmd->add_option("--first-seed", first_seed, "First seed");
  batch_cmd->add_flag("--markdown", markdown, "Print the summary as a Markdown table");
  batch_cmd->add_option("--json", json_out, "Write every run's metrics to this file");
  qp_solver_option(batch_cmd);

  std::size_t lifelong_agents = 50;
  double minutes = 10.0, rate = 0.1;
  auto* lifelong_cmd = app.add_subcommand("lifelong", "A warehouse whose tasks keep arriving: throughput and verdict");
  lifelong_cmd->add_option("--agents", lifelong_agents, "Robots")->check(CLI::Range(1, 5000));
  lifelong_cmd->add_option("--minutes", minutes, "Simulated minutes")->check(CLI::Range(0.05, 1440.0));
  lifelong_cmd->add_option("--rate", rate, "Tasks per simulated second (Poisson)")->check(CLI::Range(0.0, 1000.0));
  lifelong_cmd->add_option("--controller", controller, "spgp, sbc, orca, nhttc or spgp_yield")
      ->check(CLI::IsMember({"sbc", "spgp", "orca", "nhttc", "spgp_yield"}));
  lifelong_cmd->add_option("--seed", seed, "The warehouse's, the tasks' and the controller's seed");
  lifelong_cmd->add_option("--json", json_out, "Write the figures to this file");
  qp_solver_option(lifelong_cmd);

  app.footer("Exit codes: 0 ok; 1 a scenario refused or an output not written; 2 bad command line; "
             "3 the run failed (not every agent at its goal, or a collision; run and lifelong); 4 unexpected error.");
  if (const auto rc = fleet::tools::parse_command_line(app, argc, argv)) return *rc;
  if (*run_cmd) return run_one(file, controller, qp_solver, seed, out_dir);
  if (*lifelong_cmd) return lifelong(lifelong_agents, minutes, rate, controller, qp_solver, seed, json_out);
  return batch(files, controllers, qp_solver, seeds, first_seed, markdown, json_out);
} catch (...) {
  return fleet::tools::exit_code_of_current_exception("fleet_sim");
}
