// fleet_scenario: check, plan and generate scenario files (in-process, no DDS).
//   fleet_scenario check FILE... [--no-reachability]  validate; exit 1 naming every problem
//   fleet_scenario plan FILE... [--seeds N] nominal OMPL paths and planning times
//   fleet_scenario generate --kind warehouse --agents 1000 --seed 3 -o out.yaml
//   fleet_scenario generate --kind doorway --agents 16 [--layout dense] -o doorway_16.yaml
// Exit codes (tool_exit.hpp): 0 all fine; 1 a scenario refused (check, plan), a
// goal unreachable (plan) or generate's parameters impossible; 2 bad command line;
// 4 unexpected error (out of memory, ...).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "fleet/planning/nominal_planner.hpp"
#include "fleet/random/derive_seed.hpp"
#include "fleet/scenario/crowd_scenarios.hpp"
#include "fleet/scenario/mini_games.hpp"
#include "fleet/scenario/scenario_generator.hpp"
#include "fleet/scenario/scenario_limits.hpp"
#include "fleet/scenario/scenario_loader.hpp"
#include "fleet/scenario/scenario_validation.hpp"
#include "fleet/scenario/scenario_writer.hpp"
#include "tool_exit.hpp"

namespace {

using namespace fleet;

int check(const std::vector<std::string>& files, bool reachability) {
  int failures = 0;
  for (const std::string& f : files) {
    try {
      const Scenario s = load_scenario(f, {reachability});
      std::cout << f << ": ok (" << s.agents.size() << " agents, " << s.world.walls.size()
                << " walls)\n";
    } catch (const ScenarioError& e) {
      std::cerr << e.what() << "\n";
      ++failures;
    }
  }
  return failures == 0 ? 0 : 1;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

int plan(const std::vector<std::string>& files, int seeds, bool show_paths, bool json) {
  nlohmann::json report = nlohmann::json::array();
  if (!json)
    std::printf("%-28s %6s %6s %12s %12s %10s\n", "scenario", "agents", "seeds",
                "median_ms", "max_ms", "waypoints");
  int failures = 0;
  for (const std::string& f : files) {
    Scenario s;
    try {
      s = load_scenario(f, {/*check_reachability=*/false});
    } catch (const ScenarioError& e) {
      std::cerr << e.what() << "\n";
      ++failures;
      continue;
    }
    const WallMap walls = s.world.wall_map();
    const NominalPlanner planner(walls, s.world.bounds,
                                 {s.controller.planner_margin, s.controller.planner_time_limit});
    std::vector<double> times;
    std::size_t waypoints = 0;
    for (int k = 0; k < seeds; ++k) {
      const std::uint64_t seed = s.run.seed + static_cast<std::uint64_t>(k);
      const auto t0 = std::chrono::steady_clock::now();
      waypoints = 0;
      for (std::size_t i = 0; i < s.agents.size(); ++i) {
        const AgentSpec& a = s.agents[i];
        const PlanResult r = planner.plan(a.start, a.goal, a.radius, derive_seed(seed, i));
        if (!r.ok()) {
          std::cerr << f << ": agent '" << a.id << "': " << r.message << "\n";
          ++failures;
        }
        waypoints += r.waypoints.size();
        if (show_paths && k == 0) {
          std::cout << "  " << a.id << ":";
          for (const Vec2& w : r.waypoints) std::cout << " (" << w.x() << ", " << w.y() << ")";
          std::cout << "\n";
        }
      }
      times.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
    const double med = median(times), worst = *std::max_element(times.begin(), times.end());
    if (json)
      report.push_back({{"scenario", s.name}, {"file", f}, {"agents", s.agents.size()},
                        {"seeds", seeds}, {"median_ms", med}, {"max_ms", worst},
                        {"waypoints", waypoints}});
    else
      std::printf("%-28s %6zu %6d %12.3f %12.3f %10zu\n", s.name.c_str(), s.agents.size(), seeds,
                  med, worst, waypoints);
  }
  if (json) std::cout << report.dump(2) << "\n";
  return failures == 0 ? 0 : 1;
}

int generate(const std::string& kind, std::size_t agents, std::uint64_t seed, double area,
             const std::string& layout, const std::string& out) {
  try {
    std::string yaml;
    const bool mini_game = kind == "doorway" || kind == "intersection" || kind == "hallway" || kind == "l_corner";
    if (!layout.empty() && !mini_game)
      throw std::invalid_argument("--layout applies to the mini-games (doorway, intersection, hallway, l_corner), not to " + kind);
    if (kind == "open_field" || kind == "warehouse") {
      GeneratorParams p;
      p.kind = kind == "warehouse" ? GeneratedKind::Warehouse : GeneratedKind::OpenField;
      p.agents = agents;
      p.seed = seed;
      p.area_per_agent = area;
      yaml = scenario_to_yaml(generate_scenario(p));
    } else if (kind == "circle" || kind == "crossing" || kind == "choke_point") {
      yaml = scenario_to_yaml(make_crowd(parse_crowd_kind(kind), agents));
    } else {
      // A mini-game's world grows with its queue: refuse what check would refuse.
      const Scenario s = make_mini_game(parse_mini_game(kind), static_cast<int>(agents),
                                        layout.empty() ? QueueLayout::TwoLanes : parse_queue_layout(layout));
      const auto problems = find_limit_problems(s);
      if (!problems.empty()) throw std::invalid_argument(kind + " with " + std::to_string(agents) +
                                                         " agents: " + problems.front().to_string());
      yaml = scenario_to_yaml(s);
    }
    if (out.empty() || out == "-") {
      std::cout << yaml;
    } else {
      std::ofstream f(out);
      if (!(f << yaml)) {
        std::cerr << out << ": cannot write\n";
        return 1;
      }
    }
  } catch (const std::invalid_argument& e) {
    std::cerr << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) try {
  CLI::App app{"Check, plan and generate fleet scenarios (in-process, no DDS)"};
  app.require_subcommand(1);

  std::vector<std::string> files;
  auto* check_cmd = app.add_subcommand("check", "Validate scenario files; exit 1 on any problem");
  check_cmd->add_option("files", files, "Scenario YAML files")->required();
  bool no_reachability = false;
  check_cmd->add_flag("--no-reachability", no_reachability,
                      "Skip planning every agent's path (about 10 ms CPU per agent in a warehouse)");

  int seeds = 10;
  bool show_paths = false, json = false;
  auto* plan_cmd = app.add_subcommand("plan", "Plan nominal paths; print planning times");
  plan_cmd->add_option("files", files, "Scenario YAML files")->required();
  plan_cmd->add_option("--seeds", seeds, "Seeds to time (run.seed, run.seed+1, ...)")
      ->check(CLI::Range(1, 1000));
  plan_cmd->add_flag("--paths", show_paths, "Print each agent's waypoints (first seed)");
  plan_cmd->add_flag("--json", json, "Machine-readable output");

  std::string kind = "open_field", out;
  std::size_t agents = 100;
  std::uint64_t seed = 1;
  double area = 6.0;
  auto* gen_cmd = app.add_subcommand("generate", "Write a large seeded scenario");
  gen_cmd->add_option("--kind", kind,
                      "open_field, warehouse (seeded), a mini-game: doorway, intersection, "
                      "hallway, l_corner, or a dense crowd: circle, crossing, choke_point")
      ->check(CLI::IsMember({"open_field", "warehouse", "doorway", "intersection", "hallway", "l_corner", "circle",
                             "crossing", "choke_point"}));
  gen_cmd->add_option("--agents", agents, "Number of agents (at most the scenario limit)")
      ->check(CLI::Range(std::size_t{1}, fleet::limits::kMaxAgents));
  gen_cmd->add_option("--seed", seed, "Random seed");
  gen_cmd->add_option("--area-per-agent", area, "Free floor area per agent, m^2")
      ->check(CLI::PositiveNumber);
  std::string layout;
  gen_cmd->add_option("--layout", layout, "Mini-games: how the queues stand, two_lanes (default) or dense")
      ->check(CLI::IsMember({"two_lanes", "dense"}));
  gen_cmd->add_option("-o,--out", out, "Output file (default: stdout)");

  std::string ids_file;
  auto* ids_cmd = app.add_subcommand("ids", "Print the agent ids of a scenario, one per line, in order "
                                            "(deploy/security/make-fleet-pki.sh --scenario)");
  ids_cmd->add_option("file", ids_file, "Scenario YAML file")->required();

  app.footer("Exit codes: 0 ok; 1 a scenario refused, a goal unreachable, or generate cannot meet its "
             "parameters; 2 bad command line; 4 unexpected error.");
  if (const auto rc = fleet::tools::parse_command_line(app, argc, argv)) return *rc;
  if (*check_cmd) return check(files, !no_reachability);
  if (*plan_cmd) return plan(files, seeds, show_paths, json);
  if (*ids_cmd) {
    for (const fleet::AgentSpec& agent : fleet::load_scenario(ids_file).agents) std::cout << agent.id << "\n";
    return 0;
  }
  return generate(kind, agents, seed, area, layout, out);
} catch (...) {
  return fleet::tools::exit_code_of_current_exception("fleet_scenario");
}
