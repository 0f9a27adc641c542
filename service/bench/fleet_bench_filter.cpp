// fleet_bench_filter: the cost of one collision-avoidance tick against fleet size,
// on generated scenarios driven by SPGP: spread-out worlds (warehouse, open field:
// random goals) and dense crowds (circle swap, crossing, choke point:
// crowd_scenarios.hpp). On the ticks it compares (--ipopt-every), the safety filter
// runs twice on the same inputs: `auto` (the run's own filter: the certified fast
// path, Ipopt where it cannot certify) and `ipopt` (Ipopt for every component); their
// answers are compared. ORCA and NH-TTC runs of the same scenario follow, so that
// safety and the velocity-obstacle peers are one line apart. Median, p99 and max are
// over the ticks of one run; CPU is the thread's. `tick` is the whole controller tick
// (planning, SPGP, filter, integration), `filter` its collision-avoidance step.
//   fleet_bench_filter [--agents 10,100,1000] [--ticks 60 | 0 = whole run]
//                      [--worlds warehouse,open_field,circle,crossing,choke_point]
//                      [--baselines orca,nhttc] [--no-ipopt] [--ipopt-every K] [--json FILE]
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "fleet/metrics/percentile.hpp"
#include "fleet/runtime/allocator_setup.hpp"
#include "fleet/metrics/run_metrics.hpp"
#include "fleet/metrics/stopwatch.hpp"
#include "fleet/qp/safety_filter.hpp"
#include "fleet/scenario/crowd_scenarios.hpp"
#include "fleet/scenario/scenario_generator.hpp"
#include "fleet/sim/simulator.hpp"

namespace {

using namespace fleet;
using nlohmann::json;

double maximum(const std::vector<double>& v) { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); }

struct Series {
  std::vector<double> wall_ms, cpu_ms;
  void add(double wall_s, double cpu_s) {
    wall_ms.push_back(1e3 * wall_s);
    cpu_ms.push_back(1e3 * cpu_s);
  }
};

struct Line {
  std::string world, solver;
  std::size_t agents = 0;
  Series t;               ///< the collision-avoidance step
  std::vector<double> tick_cpu_ms;  ///< the whole controller tick (empty for the reference)
  double max_du = -1.0;  ///< against the other path; -1: not compared
  long components = 0, fast = 0, refined = 0, ipopt = 0, rejected = 0, ipopt_calls = 0, largest = 0;
  long compared_ticks = 0;
  bool success = false, has_outcome = false;
  double makespan = -1.0, min_separation = 0.0;
};

void print_header() {
  std::printf("%-11s %5s %-6s %5s %8s %8s %8s %8s %8s %8s %8s %9s %8s %6s %6s %6s %5s %5s %s\n", "world", "N",
              "solver", "ticks", "wall_med", "cpu_med", "cpu_p99", "cpu_max", "tick_med", "tick_p99", "ipopt/x",
              "max|du|", "comps", "fast", "ipopt", "refine", "calls", "big", "outcome");
}

void print(const Line& l, double ratio) {
  const double c = static_cast<double>(std::max(1L, l.components));
  char ratio_s[16] = "-", du_s[16] = "-", tick_med[16] = "-", tick_p99[16] = "-", outcome[64] = "";
  if (ratio > 0) std::snprintf(ratio_s, sizeof ratio_s, "%.1fx", ratio);
  if (l.max_du >= 0) std::snprintf(du_s, sizeof du_s, "%.2e", l.max_du);
  if (!l.tick_cpu_ms.empty()) {
    std::snprintf(tick_med, sizeof tick_med, "%.3f", percentile(l.tick_cpu_ms, 0.5));
    std::snprintf(tick_p99, sizeof tick_p99, "%.3f", percentile(l.tick_cpu_ms, 0.99));
  }
  if (l.has_outcome)
    std::snprintf(outcome, sizeof outcome, "%s makespan %.2f s, min sep %.4f m", l.success ? "success" : "FAILED",
                  l.makespan, l.min_separation);
  std::printf("%-11s %5zu %-6s %5zu %8.3f %8.3f %8.3f %8.3f %8s %8s %8s %9s %8ld %5.1f%% %5.1f%% %5.1f%% %5ld %5ld %s\n",
              l.world.c_str(), l.agents, l.solver.c_str(), l.t.cpu_ms.size(), percentile(l.t.wall_ms, 0.5),
              percentile(l.t.cpu_ms, 0.5), percentile(l.t.cpu_ms, 0.99), maximum(l.t.cpu_ms), tick_med, tick_p99,
              ratio_s, du_s, l.components, 100.0 * static_cast<double>(l.fast) / c,
              100.0 * static_cast<double>(l.ipopt) / c, 100.0 * static_cast<double>(l.refined) / c, l.ipopt_calls,
              l.largest, outcome);
  std::fflush(stdout);
}

json to_json(const Line& l) {
  json j = {{"world", l.world},
            {"agents", l.agents},
            {"solver", l.solver},
            {"ticks", l.t.cpu_ms.size()},
            {"cpu_median_ms", percentile(l.t.cpu_ms, 0.5)},
            {"cpu_p99_ms", percentile(l.t.cpu_ms, 0.99)},
            {"cpu_max_ms", maximum(l.t.cpu_ms)},
            {"wall_median_ms", percentile(l.t.wall_ms, 0.5)},
            {"wall_p99_ms", percentile(l.t.wall_ms, 0.99)},
            {"wall_max_ms", maximum(l.t.wall_ms)},
            {"max_abs_du", l.max_du},
            {"compared_ticks", l.compared_ticks},
            {"components", l.components},
            {"fast_components", l.fast},
            {"fast_refined", l.refined},
            {"ipopt_components", l.ipopt},
            {"fast_rejected", l.rejected},
            {"ipopt_calls", l.ipopt_calls},
            {"largest_component", l.largest}};
  if (!l.tick_cpu_ms.empty()) {
    j["tick_cpu_median_ms"] = percentile(l.tick_cpu_ms, 0.5);
    j["tick_cpu_p99_ms"] = percentile(l.tick_cpu_ms, 0.99);
    j["tick_cpu_max_ms"] = maximum(l.tick_cpu_ms);
  }
  if (l.has_outcome) {
    j["success"] = l.success;
    j["makespan_s"] = l.makespan;
    j["min_separation_m"] = l.min_separation;
  }
  return j;
}

void count(Line& l, const TickStats& st) {
  l.components += st.qp_solves;
  l.fast += st.fast_solves;
  l.refined += st.fast_refined;
  l.ipopt += st.ipopt_components;
  l.rejected += st.fast_rejected;
  l.ipopt_calls += st.ipopt_calls;
  l.largest = std::max<long>(l.largest, st.largest_component);
}

/// Outcome from the run's measured states (run_metrics), once it has ended.
void record_outcome(Line& l, const Simulator& sim, const Scenario& s) {
  if (!sim.done()) return;
  const RunMetrics m = compute_metrics(s, sim.record(), {});  // no path deviation: no solo runs
  l.has_outcome = true;
  l.success = m.success;
  l.makespan = m.makespan;
  l.min_separation = m.min_separation;
}

/// ticks <= 0: until every agent has arrived or the time limit.
bool more(int k, int ticks, const Simulator& sim) { return !sim.done() && (ticks <= 0 || k < ticks); }

/// SPGP with `auto` drives the run; the Ipopt filter sees every tick's same inputs.
std::vector<Line> bench_filter(const Scenario& s, const std::string& world, int ticks, std::uint64_t seed,
                               bool with_ipopt, int ipopt_every) {
  SimulatorOptions o;
  o.controller = ControllerKind::Spgp;
  o.qp_solver = QpSolverKind::Auto;
  o.seed = seed;
  Simulator sim(s, o);
  const WallMap walls = s.world.enclosed_wall_map();  // the controller's filter's
  SafetyFilterParams fp;
  fp.barrier.gamma = s.controller.barrier_gain;
  fp.barrier.dt = s.controller.dt;
  fp.solver = QpSolverKind::Ipopt;
  SafetyFilter reference(walls, fp);
  FilterOutput ref;
  Line fast{world, "auto", s.agents.size(), {}, {}, 0.0}, ipopt{world, "ipopt", s.agents.size(), {}, {}, 0.0};
  for (int k = 0; more(k, ticks, sim); ++k) {
    const Stopwatch tick;
    sim.step();
    fast.tick_cpu_ms.push_back(1e3 * tick.cpu_s());
    const TickStats& st = sim.record().stats.back();
    fast.t.add(st.filter_wall_s, st.filter_cpu_s);
    if (std::getenv("FLEET_BENCH_TRACE")) std::fprintf(stderr, "tick %d cpu %.1f us comps %d rows %d\n", k, 1e6 * st.filter_cpu_s, st.qp_solves, st.rows);
    count(fast, st);
    if (!with_ipopt || k % ipopt_every != 0) continue;
    const Stopwatch watch;
    reference.filter(sim.controller().last_barrier_agents(), sim.controller().last_nominal(), ref);
    ipopt.t.add(watch.wall_s(), watch.cpu_s());
    count(ipopt, ref.stats);
    if (ref.stats.fallbacks > 0) continue;  // no reference answer to compare with
    ++fast.compared_ticks;
    for (std::size_t i = 0; i < s.agents.size(); ++i)
      fast.max_du = std::max(fast.max_du, (ref.u[i] - sim.record().agents[i].control.back()).norm());
  }
  ipopt.max_du = fast.max_du;
  ipopt.compared_ticks = fast.compared_ticks;
  record_outcome(fast, sim, s);
  if (!with_ipopt) return {fast};
  return {fast, ipopt};
}

Line bench_baseline(const Scenario& s, const std::string& world, ControllerKind kind, int ticks,
                    std::uint64_t seed) {
  SimulatorOptions o;
  o.controller = kind;
  o.seed = seed;
  Simulator sim(s, o);
  Line l{world, to_string(kind), s.agents.size(), {}, {}, -1.0};
  for (int k = 0; more(k, ticks, sim); ++k) {
    const Stopwatch tick;
    sim.step();
    l.tick_cpu_ms.push_back(1e3 * tick.cpu_s());
    const TickStats& st = sim.record().stats.back();
    l.t.add(st.filter_wall_s, st.filter_cpu_s);
  }
  record_outcome(l, sim, s);
  return l;
}

Scenario make_world(const std::string& world, std::size_t n, std::uint64_t seed) {
  if (world != "warehouse" && world != "open_field") return make_crowd(parse_crowd_kind(world), n);
  GeneratorParams gp;
  gp.kind = world == "warehouse" ? GeneratedKind::Warehouse : GeneratedKind::OpenField;
  gp.agents = n;
  gp.seed = seed;
  return generate_scenario(gp);
}

}  // namespace

int main(int argc, char** argv) {
  fleet::configure_allocator();
  CLI::App app{"Collision-avoidance cost per tick against fleet size: auto and Ipopt safety filter, ORCA, NH-TTC"};
  std::vector<std::size_t> sizes{10, 100, 1000};
  std::vector<std::string> worlds{"warehouse", "open_field"}, baselines{"orca", "nhttc"};
  int ticks = 60, ipopt_every = 1;
  std::uint64_t seed = 1;
  bool no_ipopt = false;
  std::string json_out;
  app.add_option("--agents", sizes, "Fleet sizes")->delimiter(',');
  app.add_option("--ticks", ticks, "Ticks per run from the start, all agents at rest (0: the whole run, until all "
                                   "arrived or the time limit)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--seed", seed, "Scenario and controller seed");
  app.add_option("--worlds", worlds, "warehouse, open_field (seeded); circle, crossing, choke_point (dense crowds)")
      ->delimiter(',')
      ->check(CLI::IsMember({"warehouse", "open_field", "circle", "crossing", "choke_point"}));
  app.add_option("--baselines", baselines, "orca, nhttc (none: empty)")->delimiter(',')
      ->check(CLI::IsMember({"orca", "nhttc", "none"}));
  app.add_flag("--no-ipopt", no_ipopt, "Skip the Ipopt reference (no ratio, no max |du|)");
  app.add_option("--ipopt-every", ipopt_every, "Run the Ipopt reference on every K-th tick only (its cost on "
                                               "a crowd of 1000 is about a second per tick)")
      ->check(CLI::PositiveNumber);
  app.add_option("--json", json_out, "Also write one object per world, N and solver to FILE");
  CLI11_PARSE(app, argc, argv);

  print_header();
  json all = json::array();
  for (const std::string& w : worlds) {
    for (const std::size_t n : sizes) {
      const Scenario s = make_world(w, n, seed);
      std::vector<Line> lines = bench_filter(s, w, ticks, seed, !no_ipopt, ipopt_every);
      const double auto_cpu = percentile(lines[0].t.cpu_ms, 0.5);
      const double ipopt_cpu = lines.size() > 1 ? percentile(lines[1].t.cpu_ms, 0.5) : 0.0;
      for (const std::string& b : baselines)
        if (b != "none") lines.push_back(bench_baseline(s, w, parse_controller(b), ticks, seed));
      for (Line& l : lines) {
        const double med = percentile(l.t.cpu_ms, 0.5);
        // ratio: Ipopt's median CPU over this line's (1x for Ipopt itself)
        print(l, ipopt_cpu > 0 && med > 0 ? ipopt_cpu / med : 0.0);
        json j = to_json(l);
        if (ipopt_cpu > 0 && auto_cpu > 0 && l.solver == "auto") j["ipopt_over_auto_cpu_median"] = ipopt_cpu / auto_cpu;
        all.push_back(j);
      }
    }
  }
  if (!json_out.empty()) {
    std::ofstream out(json_out);
    out << all.dump(2) << "\n";
    if (!out) {
      std::fprintf(stderr, "fleet_bench_filter: cannot write %s\n", json_out.c_str());
      return 1;
    }
  }
  return 0;
}
