// fleet_chaos: the deterministic fault simulator (fleet/chaos/chaos_run.hpp): the
// daemon's and the agents' real-time code in virtual time, joined by modelled
// channels, under a named fault level.
//   fleet_chaos run SCENARIO [--faults LEVEL] [--seed N] [--out-dir DIR] ...
//       one run; prints what happened; writes DIR/<scenario>_chaos_<level>_s<seed>.{csv,svg}
//       and _world.json (the web view replays it). Exit 0: every robot arrived and none
//       overlapped anything; 3: otherwise.
//   fleet_chaos sweep SCENARIO... [--levels a,b] [--seeds N] [--jobs J] [--markdown] [--json FILE]
//       many seeded runs per level; prints the table (runs, overlaps, worst overlap,
//       arrivals) and the replay command of every run that overlapped. Exit 0 when no
//       run overlapped, 3 otherwise.
// SCENARIO is a file, or a mini-game with N agents as NAME:N (doorway:4, hallway:3, ...).
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "fleet/chaos/chaos_run.hpp"
#include "fleet/scenario/mini_games.hpp"
#include "fleet/scenario/scenario_loader.hpp"
#include "fleet/report/svg_picture.hpp"
#include "fleet/report/trajectory_csv.hpp"
#include "fleet/report/world_json.hpp"
#include "job_pool.hpp"
#include "tool_exit.hpp"

namespace fleet {
namespace {

using nlohmann::json;

Scenario scenario_named(const std::string& spec) {
  const std::size_t colon = spec.rfind(':');
  if (colon != std::string::npos && !std::filesystem::exists(spec)) {
    const MiniGame game = parse_mini_game(spec.substr(0, colon));
    const int n = std::stoi(spec.substr(colon + 1));
    return make_mini_game(game, n);
  }
  return load_scenario(spec);
}

struct RunSettings {
  std::string controller = "spgp";
  std::uint64_t controller_seed = 1;
  std::size_t per_process = 1;
  double time_factor = 3.0;  ///< virtual time limit: this times the scenario's
  bool check_pairs = false;  ///< check every pair of futures the daemon holds, every tick
  bool standby = false;      ///< a standby daemon beside the primary (ChaosOptions::standby)
  std::vector<double> kill_primary;  ///< s at which the primary crashes (and stays down)
};

ChaosOptions options_for(const Scenario& s, const std::string& level, std::uint64_t seed, const RunSettings& rs) {
  ChaosOptions o;
  o.faults = fault_level(level);
  o.seed = seed;
  o.coordinator.controller.controller = parse_controller(rs.controller);
  o.coordinator.controller.seed = rs.controller_seed;
  o.agents_per_process = rs.per_process;
  o.time_limit = rs.time_factor * s.run.time_limit;
  o.check_pairs = rs.check_pairs;
  o.standby = rs.standby;
  if (!rs.kill_primary.empty()) {
    o.faults.crashes.daemon_crash_at = rs.kill_primary;
    o.faults.crashes.daemon_restart = -1.0;
  }
  return o;
}

std::string describe(const ChaosResult& r, std::size_t agents, double dt) {
  std::ostringstream os;
  os.precision(4);
  os << std::fixed;
  os << "  arrived          " << r.metrics.arrived << "/" << agents
     << (r.all_arrived ? " (makespan " + std::to_string(r.makespan).substr(0, 6) + " s)" : " (time limit)") << "\n";
  os << "  collisions       " << r.metrics.collisions << " (robots' own states, every tick)\n";
  os << "  closest pair     " << r.worst_pair.gap << " m, " << r.worst_pair.what << " at tick " << r.worst_pair.tick
     << " (" << r.worst_pair.tick * dt << " s)\n";
  os << "  closest to walls " << r.worst_wall.gap << " m, " << r.worst_wall.what << " at tick " << r.worst_wall.tick
     << "\n";
  os << "  overlapping      " << r.overlap_seconds << " robot-seconds\n";
  os << "  daemon           " << r.ticks << " ticks, " << r.overruns << " overruns, " << r.fallbacks
     << " braking fallbacks, " << r.daemon_stalls << " stalls (longest " << r.longest_daemon_stall << " s), "
     << r.daemon_crashes << " crashes\n";
  os << "  plans            " << r.plans_sent << " sent, " << r.plans_refused << " refused by the certificate, "
     << r.plans_missed << " missed by the robots (late or for another state), " << r.plans_refused_by_robots
     << " refused by their own wall checks\n";
  os << "  invariant        " << r.off_futures << " robot-ticks off every future the daemon held"
     << (r.off_futures ? " (first: " + r.first_off_future + ")" : std::string())
     << (r.assumed_unheard ? "; " + std::to_string(r.assumed_unheard) +
                                 " robot-ticks unheard by a restarted daemon, assumed at their starts (A2)"
                           : std::string())
     << "\n";
  if (r.takeovers > 0 || r.step_downs > 0)
    os << "  failover         " << r.takeovers << " takeovers (first at " << r.first_takeover << " s), " << r.step_downs
       << " step-downs, " << r.fenced_commands << " commands of a replaced daemon refused by robots, "
       << r.ownership_dropped << " dropped by ownership; longest between two commands " << r.longest_command_gap
       << " s\n";
  if (r.pair_violations > 0) os << "  certificate      " << r.pair_violations << " touching pairs of held futures (first: " << r.first_pair_violation << ")\n";
  os << "  agents           " << r.agent_stalls << " stalls (longest " << r.longest_agent_stall << " s), "
     << r.agent_crashes << " crashes; at rest at the end: " << (r.all_at_rest ? "yes" : "no") << "\n";
  os << "  network          " << r.states_lost << "/" << r.states_sent << " states and " << r.commands_lost << "/"
     << r.commands_sent << " commands lost\n";
  return os.str();
}

bool safe(const ChaosResult& r) { return r.metrics.collisions == 0; }

int run_one(const std::string& spec, const std::string& level, std::uint64_t seed, const RunSettings& rs,
            const std::string& out_dir) {
  const Scenario s = scenario_named(spec);
  const ChaosResult r = run_chaos(s, options_for(s, level, seed, rs));
  std::printf("%s under %s, seed %llu (%s, controller seed %llu, %zu agents per process): %.1f s virtual\n",
              s.name.c_str(), level.c_str(), static_cast<unsigned long long>(seed), rs.controller.c_str(),
              static_cast<unsigned long long>(rs.controller_seed), rs.per_process, r.virtual_seconds);
  std::fputs(describe(r, s.agents.size(), s.controller.dt).c_str(), stdout);
  if (!out_dir.empty()) {
    std::filesystem::create_directories(out_dir);
    const std::string base = out_dir + "/" + s.name + "_chaos_" + level + "_s" + std::to_string(seed);
    std::string err;
    if (!write_trajectory_csv_file(r.record, base + ".csv", &err) ||
        !write_svg_file(s, r.record, {}, base + ".svg", &err) || !write_world_json_file(s, base + "_world.json", &err)) {
      std::cerr << err << "\n";
      return tools::kExitInvalidInput;
    }
    std::printf("  wrote %s.{csv,svg} and %s_world.json\n", base.c_str(), base.c_str());
  }
  return safe(r) && r.all_arrived ? tools::kExitOk : tools::kExitRunFailed;
}

/// One sweep cell's runs, summarised (what a worker returns, as JSON).
json sweep_cell(const std::string& spec, const std::string& level, std::uint64_t first, int seeds,
                const RunSettings& rs) {
  const Scenario s = scenario_named(spec);
  json j;
  int overlaps = 0, arrived_all = 0;
  double worst = 1e9, agent_seconds = 0.0, makespans = 0.0, arrived = 0.0;
  std::uint64_t worst_seed = first;
  json failing = json::array();
  for (int k = 0; k < seeds; ++k) {
    const std::uint64_t seed = first + static_cast<std::uint64_t>(k);
    const ChaosResult r = run_chaos(s, options_for(s, level, seed, rs));
    const double gap = std::min(r.worst_pair.gap, r.worst_wall.gap);
    if (gap < worst) {
      worst = gap;
      worst_seed = seed;
    }
    if (!safe(r)) {
      ++overlaps;
      failing.push_back({{"seed", seed}, {"gap", gap}, {"what", r.worst_pair.gap < r.worst_wall.gap ? r.worst_pair.what : r.worst_wall.what}});
    }
    arrived_all += r.all_arrived;
    arrived += static_cast<double>(r.metrics.arrived) / static_cast<double>(s.agents.size());
    if (r.all_arrived) makespans += r.makespan;
    agent_seconds += r.virtual_seconds * static_cast<double>(s.agents.size());
  }
  j["scenario"] = s.name;
  j["spec"] = spec;
  j["level"] = level;
  j["runs"] = seeds;
  j["overlaps"] = overlaps;
  j["worst_gap"] = worst;
  j["worst_seed"] = worst_seed;
  j["all_arrived"] = arrived_all;
  j["arrived_share"] = arrived / seeds;
  j["mean_makespan"] = arrived_all > 0 ? makespans / arrived_all : -1.0;
  j["agent_seconds"] = agent_seconds;
  j["failing"] = failing;
  return j;
}

int sweep(const std::vector<std::string>& specs, const std::vector<std::string>& levels, int seeds,
          std::uint64_t first, const RunSettings& rs, int jobs_n, bool markdown, const std::string& json_out) {
  // A job is a chunk of seeds of one cell: forked workers, results in job order.
  std::vector<Job> jobs;
  struct Key {
    std::size_t cell;
  };
  std::vector<Key> keys;
  const int chunk = std::max(1, seeds / std::max(1, jobs_n));
  std::size_t cell = 0;
  for (const std::string& level : levels)
    for (const std::string& spec : specs) {
      for (int k = 0; k < seeds; k += chunk) {
        const int n = std::min(chunk, seeds - k);
        const std::uint64_t from = first + static_cast<std::uint64_t>(k);
        jobs.push_back([=] { return sweep_cell(spec, level, from, n, rs).dump(); });
        keys.push_back({cell});
      }
      ++cell;
    }
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<std::string> outs = run_jobs(jobs, jobs_n);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // Merge the chunks of each cell.
  std::vector<json> cells(cell);
  for (std::size_t k = 0; k < outs.size(); ++k) {
    const json part = json::parse(outs[k]);
    json& c = cells[keys[k].cell];
    if (c.is_null()) {
      c = part;
      continue;
    }
    const int runs = c["runs"].get<int>() + part["runs"].get<int>();
    const int all = c["all_arrived"].get<int>() + part["all_arrived"].get<int>();
    const double ms = (c["mean_makespan"].get<double>() > 0 ? c["mean_makespan"].get<double>() * c["all_arrived"].get<int>() : 0.0) +
                      (part["mean_makespan"].get<double>() > 0 ? part["mean_makespan"].get<double>() * part["all_arrived"].get<int>() : 0.0);
    c["arrived_share"] = (c["arrived_share"].get<double>() * c["runs"].get<int>() +
                          part["arrived_share"].get<double>() * part["runs"].get<int>()) / runs;
    c["runs"] = runs;
    c["all_arrived"] = all;
    c["mean_makespan"] = all > 0 ? ms / all : -1.0;
    c["overlaps"] = c["overlaps"].get<int>() + part["overlaps"].get<int>();
    c["agent_seconds"] = c["agent_seconds"].get<double>() + part["agent_seconds"].get<double>();
    if (part["worst_gap"].get<double>() < c["worst_gap"].get<double>()) {
      c["worst_gap"] = part["worst_gap"];
      c["worst_seed"] = part["worst_seed"];
    }
    for (const json& f : part["failing"]) c["failing"].push_back(f);
  }
  int total_overlaps = 0, total_runs = 0;
  double total_agent_seconds = 0.0;
  if (markdown) {
    std::printf("| fault level | scenario | runs | runs with an overlap | worst gap (m, seed) | all arrived | agents arrived | mean makespan (s) |\n");
    std::printf("|---|---|---|---|---|---|---|---|\n");
  } else {
    std::printf("%-12s %-16s %6s %9s %22s %12s %9s %10s\n", "level", "scenario", "runs", "overlaps", "worst gap m (seed)",
                "all arrived", "arrived", "makespan");
  }
  for (const json& c : cells) {
    total_overlaps += c["overlaps"].get<int>();
    total_runs += c["runs"].get<int>();
    total_agent_seconds += c["agent_seconds"].get<double>();
    char worst[64];
    std::snprintf(worst, sizeof worst, "%.4f (%llu)", c["worst_gap"].get<double>(),
                  static_cast<unsigned long long>(c["worst_seed"].get<std::uint64_t>()));
    char arrived[32];
    std::snprintf(arrived, sizeof arrived, "%.1f %%", 100.0 * c["arrived_share"].get<double>());
    char makespan[32];
    std::snprintf(makespan, sizeof makespan, "%.1f", c["mean_makespan"].get<double>());
    const std::string name = c["scenario"].get<std::string>(), level = c["level"].get<std::string>();
    if (markdown)
      std::printf("| %s | %s | %d | %d | %s | %d | %s | %s |\n", level.c_str(), name.c_str(), c["runs"].get<int>(),
                  c["overlaps"].get<int>(), worst, c["all_arrived"].get<int>(), arrived,
                  c["all_arrived"].get<int>() > 0 ? makespan : "-");
    else
      std::printf("%-12s %-16s %6d %9d %22s %12d %9s %10s\n", level.c_str(), name.c_str(), c["runs"].get<int>(),
                  c["overlaps"].get<int>(), worst, c["all_arrived"].get<int>(), arrived,
                  c["all_arrived"].get<int>() > 0 ? makespan : "-");
  }
  std::printf("%d runs, %.0f simulated agent-seconds, %d with an overlap; %.1f s wall on %d workers\n", total_runs,
              total_agent_seconds, total_overlaps, wall, jobs_n);
  for (const json& c : cells)
    for (const json& f : c["failing"])
      std::printf("  overlap %.4f m (%s): fleet_chaos run %s --faults %s --seed %llu --per-process %zu --out-dir chaos_out\n",
                  f["gap"].get<double>(), f["what"].get<std::string>().c_str(), c["spec"].get<std::string>().c_str(),
                  c["level"].get<std::string>().c_str(), static_cast<unsigned long long>(f["seed"].get<std::uint64_t>()),
                  rs.per_process);
  if (!json_out.empty()) {
    std::ofstream out(json_out);
    if (!(out << json(cells).dump(2) << "\n")) {
      std::cerr << json_out << ": cannot write\n";
      return tools::kExitInvalidInput;
    }
  }
  return total_overlaps == 0 ? tools::kExitOk : tools::kExitRunFailed;
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

}  // namespace
}  // namespace fleet

int main(int argc, char** argv) {
  using namespace fleet;
  CLI::App app{"Deterministic fault simulator: the real-time fleet under seeded faults, in virtual time"};
  app.require_subcommand(1);
  RunSettings rs;
  auto add_common = [&](CLI::App* c) {
    c->add_option("--controller", rs.controller, "sbc, spgp, orca, nhttc or spgp_yield (SPGP that gives way)")
        ->check(CLI::IsMember({"sbc", "spgp", "orca", "nhttc", "spgp_yield"}));
    c->add_option("--controller-seed", rs.controller_seed, "The controller's own seed (pseudo-goals, planning)");
    c->add_option("--per-process", rs.per_process, "Agents per agent process (> 1: swarm processes)")
        ->check(CLI::PositiveNumber);
    c->add_option("--time-factor", rs.time_factor, "Virtual time limit: this times the scenario's")
        ->check(CLI::PositiveNumber);
    c->add_flag("--check-pairs", rs.check_pairs,
                "Check every pair of futures the daemon holds at every tick (slow; for small worlds)");
    c->add_flag("--standby", rs.standby,
                "A standby daemon beside the primary (fleet_daemon --role standby; docs/operations.md)");
    c->add_option("--kill-primary", rs.kill_primary, "Crash the primary at these virtual s (it stays down)");
  };
  std::string spec, level = "none", out_dir;
  std::uint64_t seed = 1;
  auto* run_cmd = app.add_subcommand("run", "One seeded run; writes CSV, SVG and world JSON with --out-dir");
  run_cmd->add_option("scenario", spec, "Scenario file, or a mini-game NAME:N")->required();
  run_cmd->add_option("--faults", level, "Fault level")->check(CLI::IsMember(fault_level_names()));
  run_cmd->add_option("--seed", seed, "The faults' seed");
  run_cmd->add_option("--out-dir", out_dir, "Write the run's CSV, SVG and world JSON here");
  add_common(run_cmd);
  std::vector<std::string> specs;
  std::string levels_arg;
  int seeds = 100, jobs = 2;
  bool markdown = false;
  std::string json_out;
  std::uint64_t first_seed = 1;
  auto* sweep_cmd = app.add_subcommand("sweep", "Many seeded runs per fault level: the table");
  sweep_cmd->add_option("scenarios", specs, "Scenario files, or mini-games NAME:N")->required();
  sweep_cmd->add_option("--levels", levels_arg, "Comma-separated fault levels (default: all)");
  sweep_cmd->add_option("--seeds", seeds, "Runs per level and scenario")->check(CLI::PositiveNumber);
  sweep_cmd->add_option("--first-seed", first_seed, "First fault seed");
  sweep_cmd->add_option("--jobs", jobs, "Worker processes")->check(CLI::PositiveNumber);
  sweep_cmd->add_flag("--markdown", markdown, "Print the table as Markdown");
  sweep_cmd->add_option("--json", json_out, "Write the table's cells as JSON");
  add_common(sweep_cmd);
  if (const auto rc = tools::parse_command_line(app, argc, argv)) return *rc;
  try {
    if (*run_cmd) return run_one(spec, level, seed, rs, out_dir);
    std::vector<std::string> levels = levels_arg.empty() ? fault_level_names() : split(levels_arg);
    for (const std::string& l : levels) (void)fault_level(l);
    return sweep(specs, levels, seeds, first_seed, rs, jobs, markdown, json_out);
  } catch (const std::exception& e) {
    std::cerr << "fleet_chaos: " << e.what() << "\n";
    return tools::kExitInvalidInput;
  }
}
