// fleet_experiments: the paper's experiments, regenerating docs/results.md.
//   Table I      SBC, ORCA, NH-TTC and SPGP on the four 2-agent mini-games
//   delta sweep  SPGP makespan against the perturbation radius
//   scalability  the largest N at which SPGP keeps 100% success (ScaleSearch)
//   scalability_dense  the same search with the queues in the dense layout
// Every run is a deterministic fleet_sim experiment; runs go to forked workers.
// Tables replace the generated regions of --doc; plots are written to --figures.
// Exit codes (tool_exit.hpp): 0 done; 1 a scenario refused, --doc / --figures
// unreadable or unwritable, or a run ended in an error; 2 bad command line;
// 4 unexpected error (out of memory, ...). Runs that fail their task are results.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "fleet/runtime/allocator_setup.hpp"
#include "fleet/lifelong/lifelong_run.hpp"
#include "fleet/report/line_plot.hpp"
#include "fleet/report/markdown_sections.hpp"
#include "fleet/scenario/mini_games.hpp"
#include "fleet/scenario/scenario_loader.hpp"
#include "fleet/sim/experiment.hpp"
#include "fleet/study/scale_search.hpp"
#include "fleet/study/summary.hpp"
#include "job_pool.hpp"
#include "metrics_json.hpp"
#include "tool_exit.hpp"

namespace {

using namespace fleet;
using nlohmann::json;

struct Settings {
  std::string scenarios_dir = "service/scenarios";
  std::vector<std::string> games{"doorway", "intersection", "hallway", "l_corner"};
  std::vector<std::string> controllers{"sbc", "orca", "nhttc", "spgp", "spgp_yield"};
  std::string scale_controller = "spgp";  ///< the method of the scalability search
  std::vector<double> deltas{0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0, 2.25, 2.5};
  std::vector<int> grid{2, 4, 8, 12, 16, 20, 24, 32, 48, 64};
  int max_agents = 20;
  int seeds = 10;
  int jobs = 2;
  QpSolverKind qp_solver = QpSolverKind::Auto;  ///< SBC and SPGP's safety-filter QP
  // The lifelong warehouses: fleet sizes, loads (tasks per robot per s), simulated minutes.
  std::vector<std::size_t> lifelong_sizes{25, 50, 100, 200};
  std::vector<double> lifelong_loads{0.0025, 0.005, 0.01, 0.02};
  double lifelong_minutes = 10.0;
};

/// The paper's Table I (../shared/REFERENCE.md): SR %, avg dV, path deviation.
struct PaperRow {
  double sr, dv, pd;
};
const std::map<std::pair<std::string, std::string>, PaperRow>& paper_table() {
  static const std::map<std::pair<std::string, std::string>, PaperRow> t{
      {{"doorway", "sbc"}, {0, 0.10, 0.16}},        {{"doorway", "orca"}, {50, 0.100, 0.000}},
      {{"doorway", "nhttc"}, {0, 0.2, 0.160}},      {{"doorway", "spgp"}, {100, 0.03, 0.187}},
      {{"intersection", "sbc"}, {0, 0.19, 0.08}},   {{"intersection", "orca"}, {50, 0.250, 0.89}},
      {{"intersection", "nhttc"}, {50, 0.02, 0.47}}, {{"intersection", "spgp"}, {100, 0.034, 0.4}},
      {{"hallway", "sbc"}, {0, 0.005, 0.47}},       {{"hallway", "orca"}, {100, 0.110, 1.990}},
      {{"hallway", "nhttc"}, {100, 0.02, 0.35}},    {{"hallway", "spgp"}, {100, 0.05, 0.32}},
      {{"l_corner", "sbc"}, {25, 0.11, 0.65}},      {{"l_corner", "orca"}, {50, 0.28, 0.99}},
      {{"l_corner", "nhttc"}, {100, 0.02, 0.32}},   {{"l_corner", "spgp"}, {100, 0.026, 0.69}}};
  return t;
}
const std::map<std::string, int> kPaperMaxAgents{
    {"doorway", 8}, {"intersection", 10}, {"hallway", 10}, {"l_corner", 5}};

struct Run {
  Scenario scenario;
  std::string controller;
  std::uint64_t seed = 1;
  bool path_deviation = true;
  json tags;  ///< what identifies the run in the raw records ("scenario", "seed", ...)
};

/// One run per seed 1..seeds of `s`, each tagged with `tags` plus its seed.
void add_seeds(std::vector<Run>& runs, const Scenario& s, const std::string& controller, bool path_deviation,
               const json& tags, int seeds) {
  for (int k = 1; k <= seeds; ++k) {
    json t = tags;
    t["seed"] = k;
    runs.push_back({s, controller, static_cast<std::uint64_t>(k), path_deviation, t});
  }
}

/// Runs every spec in worker processes; metrics in spec order. Each run's metrics,
/// merged with its tags, are appended to `raw`.
std::vector<RunMetrics> run_all(const std::vector<Run>& runs, const Settings& st, const std::string& what,
                                json& raw) {
  std::vector<Job> jobs;
  const QpSolverKind qp_solver = st.qp_solver;
  for (const Run& r : runs)
    jobs.push_back([r, qp_solver] {
      SimulatorOptions o;
      o.controller = parse_controller(r.controller);
      o.qp_solver = qp_solver;
      o.seed = r.seed;
      ExperimentOptions x;
      x.measure_path_deviation = r.path_deviation;
      return metrics_to_json(run_experiment(r.scenario, o, x).metrics).dump();
    });
  const auto out = run_jobs(jobs, st.jobs, [&](std::size_t done, std::size_t total) {
    std::fprintf(stderr, "\r%s: %zu/%zu runs", what.c_str(), done, total);
    if (done == total) std::fprintf(stderr, "\n");
  });
  std::vector<RunMetrics> metrics;
  for (std::size_t k = 0; k < out.size(); ++k) {
    json j = json::parse(out[k]);
    metrics.push_back(metrics_from_json(j));
    j.update(runs[k].tags);
    raw.push_back(j);
  }
  return metrics;
}

/// Per-group aggregates of a set of runs.
struct Group {
  std::vector<double> sr, dv, pd, makespan, time_to_goal, collisions, perturbations, deadlocks;
  void add(const RunMetrics& m) {
    sr.push_back(m.success ? 100.0 : 0.0);
    dv.push_back(m.avg_delta_velocity);
    pd.push_back(m.path_deviation);
    if (m.makespan >= 0) makespan.push_back(m.makespan);
    if (m.mean_time_to_goal >= 0) time_to_goal.push_back(m.mean_time_to_goal);
    collisions.push_back(m.collisions);
    perturbations.push_back(m.perturbations);
    deadlocks.push_back(m.deadlocks);
  }
  bool all_succeeded() const { return summarize(sr).mean == 100.0; }
};

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

Scenario load_game(const Settings& st, const std::string& game) {
  return load_scenario(st.scenarios_dir + "/" + game + ".yaml");
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  if (!(f << text) || !f.flush()) throw std::runtime_error(path + ": cannot write");
}

std::string read_file(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot read");
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string settings_line(const Settings& st) {
  return std::to_string(st.seeds) + " seeds (1-" + std::to_string(st.seeds) +
         ") per row, mean ± std; SBC/SPGP safety-filter QP solver: " + to_string(st.qp_solver) + ".";
}

std::string table_one(const Settings& st, json& raw) {
  std::vector<Run> runs;
  for (const std::string& g : st.games) {
    const Scenario s = load_game(st, g);
    for (const std::string& c : st.controllers)
      add_seeds(runs, s, c, true, {{"scenario", g}, {"controller", c}}, st.seeds);
  }
  const std::vector<RunMetrics> m = run_all(runs, st, "Table I", raw["table1"]);
  std::map<std::pair<std::string, std::string>, Group> groups;
  for (std::size_t k = 0; k < runs.size(); ++k)
    groups[{runs[k].tags["scenario"], runs[k].controller}].add(m[k]);
  std::ostringstream o;
  o << settings_line(st) << " \"paper\" columns: the paper's Table I.\n\n"
    << "| scenario | method | SR (%) | paper SR | avg dV (m/s per tick) | paper dV | path deviation (m) "
       "| paper PD | makespan (s) | collisions | deadlocks | perturbations |\n"
    << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const std::string& g : st.games)
    for (const std::string& c : st.controllers) {
      const Group& gr = groups.at({g, c});
      const auto p = paper_table().find({g, c});
      const bool has_paper = p != paper_table().end();
      o << "| " << g << " | " << c << " | " << format_mean_std(summarize(gr.sr), 0) << " | "
        << (has_paper ? fmt("%g", p->second.sr) : "-") << " | " << format_mean_std(summarize(gr.dv), 4)
        << " | " << (has_paper ? fmt("%g", p->second.dv) : "-") << " | "
        << format_mean_std(summarize(gr.pd), 3) << " | " << (has_paper ? fmt("%g", p->second.pd) : "-")
        << " | " << format_mean_std(summarize(gr.makespan), 1) << " | "
        << fmt("%.1f", summarize(gr.collisions).mean) << " | " << fmt("%.1f", summarize(gr.deadlocks).mean)
        << " | " << fmt("%.1f", summarize(gr.perturbations).mean) << " |\n";
    }
  return o.str();
}

std::string delta_sweep(const Settings& st, const std::string& figures, json& raw) {
  std::vector<Run> runs;
  for (const std::string& g : st.games) {
    Scenario s = load_game(st, g);
    for (double d : st.deltas) {
      s.controller.perturbation_radius = d;
      add_seeds(runs, s, "spgp", false, {{"scenario", g}, {"delta", d}}, st.seeds);
    }
  }
  const std::vector<RunMetrics> m = run_all(runs, st, "delta sweep", raw["delta_sweep"]);
  std::map<std::pair<std::string, double>, Group> groups;
  for (std::size_t k = 0; k < runs.size(); ++k)
    groups[{runs[k].tags["scenario"], runs[k].tags["delta"]}].add(m[k]);
  std::ostringstream o;
  o << "SPGP, " << settings_line(st) << " Makespan in seconds over the successful runs; "
    << "SR shown when below 100%.\n\n| delta (m) |";
  for (const std::string& g : st.games) o << ' ' << g << " |";
  o << "\n|---|";
  for (std::size_t i = 0; i < st.games.size(); ++i) o << "---|";
  o << '\n';
  LinePlot plot{"SPGP makespan against perturbation radius (" + std::to_string(st.seeds) + " seeds)",
                "perturbation radius delta (m)", "makespan (s), mean ± std", {}};
  for (const std::string& g : st.games) plot.series.push_back({g, {}, {}, {}});
  for (double d : st.deltas) {
    o << "| " << fmt("%.2f", d) << " |";
    for (std::size_t i = 0; i < st.games.size(); ++i) {
      const Group& gr = groups.at({st.games[i], d});
      const Summary ms = summarize(gr.makespan);
      o << ' ' << format_mean_std(ms, 1);
      if (!gr.all_succeeded()) o << " (SR " << fmt("%.0f", summarize(gr.sr).mean) << "%)";
      o << " |";
      if (ms.count > 0) {
        plot.series[i].x.push_back(d);
        plot.series[i].y.push_back(ms.mean);
        plot.series[i].error.push_back(ms.stddev);
      }
    }
    o << '\n';
  }
  write_file(figures + "/delta_sweep.svg", render_line_plot(plot));
  return o.str();
}

struct ScaleResult {
  int n = 0;
  Group group;
};

std::string scalability(const Settings& st, QueueLayout layout, const std::string& figures, json& raw) {
  const bool dense = layout == QueueLayout::Dense;
  const std::string part = dense ? "scalability_dense" : "scalability";
  std::vector<int> grid;
  for (int n : st.grid)
    if (n <= st.max_agents) grid.push_back(n);
  if (grid.empty() || grid.back() != st.max_agents) grid.push_back(st.max_agents);
  std::map<std::string, ScaleSearch> search;
  std::map<std::string, std::vector<ScaleResult>> results;
  for (const std::string& g : st.games) search.emplace(g, ScaleSearch(grid));
  for (int round = 1;; ++round) {
    std::vector<Run> runs;
    std::vector<std::pair<std::string, int>> asked;
    for (const std::string& g : st.games)
      if (auto n = search.at(g).next()) {
        asked.emplace_back(g, *n);
        add_seeds(runs, make_mini_game(parse_mini_game(g), *n, layout), st.scale_controller, false,
                  {{"scenario", g}, {"agents", *n}, {"layout", queue_layout_name(layout)}}, st.seeds);
      }
    if (asked.empty()) break;
    std::string what = part + " round " + std::to_string(round) + " (";
    for (const auto& [g, n] : asked) what += g + " " + std::to_string(n) + ", ";
    what.resize(what.size() - 2);
    const std::vector<RunMetrics> m = run_all(runs, st, what + ")", raw[part]);
    std::map<std::string, Group> round_groups;
    for (std::size_t k = 0; k < runs.size(); ++k) round_groups[runs[k].tags["scenario"]].add(m[k]);
    for (const auto& [g, n] : asked) {
      search.at(g).record(n, round_groups.at(g).all_succeeded());
      results[g].push_back({n, round_groups.at(g)});
    }
  }
  std::ostringstream o;
  o << (st.scale_controller == "spgp" ? "SPGP" : st.scale_controller)
    << " on generated games (`fleet_scenario generate --kind GAME --agents N" << (dense ? " --layout dense" : "")
    << "`), " << settings_line(st)
    << " Grid searched: ";
  for (std::size_t i = 0; i < grid.size(); ++i) o << (i ? ", " : "") << grid[i];
  o << ", then bisection after the first failure.\n\n"
    << "| game | paper's largest N | largest N with 100% success | first failing N |\n|---|---|---|---|\n";
  for (const std::string& g : st.games) {
    const ScaleSearch& s = search.at(g);
    const auto best = s.largest_passing();
    const auto fail = s.first_failure();
    o << "| " << g << " | " << kPaperMaxAgents.at(g) << " | " << (best ? std::to_string(*best) : "none")
      << (fail ? "" : " (the whole grid)") << " | "
      << (fail ? std::to_string(*fail) : "none up to " + std::to_string(grid.back())) << " |\n";
  }
  o << "\n| game | N | SR (%) | makespan (s) | mean time to goal (s) | perturbations | collisions |\n"
    << "|---|---|---|---|---|---|---|\n";
  LinePlot plot{"SPGP makespan against number of agents (" + std::string(dense ? "dense layout, " : "") +
                    std::to_string(st.seeds) + " seeds)",
                "agents N", "makespan (s), mean ± std", {}};
  for (const std::string& g : st.games) {
    std::vector<ScaleResult> rs = results[g];
    std::sort(rs.begin(), rs.end(), [](const ScaleResult& a, const ScaleResult& b) { return a.n < b.n; });
    PlotSeries series{g, {}, {}, {}};
    for (const ScaleResult& r : rs) {
      const Summary ms = summarize(r.group.makespan);
      o << "| " << g << " | " << r.n << " | " << format_mean_std(summarize(r.group.sr), 0) << " | "
        << format_mean_std(ms, 1) << " | " << format_mean_std(summarize(r.group.time_to_goal), 1) << " | "
        << fmt("%.1f", summarize(r.group.perturbations).mean) << " | "
        << fmt("%.1f", summarize(r.group.collisions).mean) << " |\n";
      if (ms.count > 0) {
        series.x.push_back(r.n);
        series.y.push_back(ms.mean);
        series.error.push_back(ms.stddev);
      }
    }
    plot.series.push_back(series);
  }
  write_file(figures + "/" + part + ".svg", render_line_plot(plot));
  return o.str();
}

/// Issue 23: lifelong warehouses (run_lifelong), fleet size x load x method, one seed
/// each (a run of minutes averages over hundreds of tasks). Load is tasks per robot per
/// simulated second, so that each column asks every fleet for the same work per robot.
std::string lifelong(const Settings& st, const std::string& figures, json& raw) {
  const std::vector<std::size_t>& sizes = st.lifelong_sizes;
  const std::vector<double>& loads = st.lifelong_loads;
  const std::vector<std::string> methods{"spgp", "orca"};
  const double minutes = st.lifelong_minutes;
  struct Cell {
    std::size_t n;
    double load;
    std::string method;
  };
  std::vector<Cell> cells;
  std::vector<Job> jobs;
  const QpSolverKind qp_solver = st.qp_solver;
  for (const std::string& m : methods)
    for (const std::size_t n : sizes)
      for (const double load : loads) {
        cells.push_back({n, load, m});
        jobs.push_back([n, load, m, qp_solver, minutes] {
          LifelongOptions o;
          o.controller.controller = parse_controller(m);
          o.controller.qp_solver = qp_solver;
          o.duration_s = 60.0 * minutes;
          o.arrival_rate = load * static_cast<double>(n);
          return lifelong_to_json(m, n, o.arrival_rate, 1, run_lifelong(make_lifelong_warehouse(n, 1), o)).dump();
        });
      }
  const auto out = run_jobs(jobs, st.jobs, [&](std::size_t done, std::size_t total) {
    std::fprintf(stderr, "\rlifelong: %zu/%zu runs", done, total);
    if (done == total) std::fprintf(stderr, "\n");
  });
  std::vector<json> runs;
  for (const std::string& o : out) runs.push_back(json::parse(o));
  for (const json& j : runs) raw["lifelong"].push_back(j);
  std::ostringstream o;
  o << "Generated warehouses (`fleet_sim lifelong`, seed 1), " << fmt("%g", minutes)
    << " simulated minutes each; tasks arrive as a Poisson stream at `load` tasks per robot per second (a pick, "
       "then a station, 2 s dwell at each). Throughput: tasks completed per hour; latency from arrival to the end "
       "of the last dwell, over the completed tasks; open: queued or under way at the end (a growing backlog is "
       "a fleet past saturation); stalled: the longest any robot with somewhere to go did not come 0.1 m nearer. "
       "SBC/SPGP safety-filter QP solver: "
    << to_string(st.qp_solver) << ".\n\n"
    << "| robots | load (/robot/s) | method | tasks/h | open | latency median / p95 / max (s) | idle (%) | "
       "perturbations/h | collisions | stalled (s) | filter CPU p99 (ms) |\n"
    << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  LinePlot throughput{"Lifelong warehouse: throughput against fleet size", "robots", "tasks completed per hour", {}};
  LinePlot latency{"Lifelong warehouse: SPGP task latency against load", "load (tasks per robot per hour)",
                   "median latency (s)", {}};
  std::map<std::string, PlotSeries> t_series, l_series;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const json& j = runs[k];
    const Cell& c = cells[k];
    o << "| " << c.n << " | " << fmt("%g", c.load) << " | " << c.method << " | "
      << fmt("%.0f", j["throughput_per_hour"].get<double>()) << " | " << j["tasks_open"].get<std::uint64_t>() << " | "
      << fmt("%.0f", j["latency_median_s"].get<double>()) << " / " << fmt("%.0f", j["latency_p95_s"].get<double>())
      << " / " << fmt("%.0f", j["latency_max_s"].get<double>()) << " | "
      << fmt("%.0f", 100.0 * j["idle_share"].get<double>()) << " | "
      << fmt("%.0f", 3600.0 * j["perturbations"].get<double>() / j["simulated_s"].get<double>()) << " | "
      << j["collisions"].get<std::uint64_t>() + j["wall_collisions"].get<std::uint64_t>() << " | "
      << fmt("%.0f", j["longest_without_progress_s"].get<double>()) << " | "
      << fmt("%.3f", j["filter_ms_p99"].get<double>()) << " |\n";
    const std::string t_name = c.method + ", load " + fmt("%g", c.load);
    PlotSeries& t = t_series.try_emplace(t_name, PlotSeries{t_name, {}, {}, {}}).first->second;
    t.x.push_back(static_cast<double>(c.n));
    t.y.push_back(j["throughput_per_hour"].get<double>());
    if (c.method == "spgp" && j["latency_median_s"].get<double>() >= 0.0) {
      const std::string l_name = std::to_string(c.n) + " robots";
      PlotSeries& l = l_series.try_emplace(l_name, PlotSeries{l_name, {}, {}, {}}).first->second;
      l.x.push_back(3600.0 * c.load);
      l.y.push_back(j["latency_median_s"].get<double>());
    }
  }
  for (const std::string& m : methods)
    for (const double load : loads) throughput.series.push_back(t_series.at(m + ", load " + fmt("%g", load)));
  for (const std::size_t n : sizes)
    if (l_series.count(std::to_string(n) + " robots")) latency.series.push_back(l_series.at(std::to_string(n) + " robots"));
  write_file(figures + "/lifelong_throughput.svg", render_line_plot(throughput));
  write_file(figures + "/lifelong_latency.svg", render_line_plot(latency));
  o << "\n![throughput](figures/lifelong_throughput.svg)\n![latency](figures/lifelong_latency.svg)\n";
  return o.str();
}

}  // namespace

int main(int argc, char** argv) try {
  fleet::configure_allocator();
  CLI::App app{"The paper's experiments: Table I, the delta sweep and the scalability search; lifelong warehouses"};
  Settings st;
  std::string doc = "docs/results.md", figures = "docs/figures", json_out;
  std::vector<std::string> parts{"table1", "delta_sweep", "scalability", "scalability_dense", "lifelong"};
  app.add_option("--doc", doc, "Markdown document whose generated regions are replaced");
  app.add_option("--figures", figures, "Directory for the SVG plots");
  app.add_option("--json", json_out, "Also write every run's metrics to this file");
  app.add_option("--only", parts, "Experiments to run")->delimiter(',')
      ->check(CLI::IsMember({"table1", "delta_sweep", "scalability", "scalability_dense", "lifelong"}));
  app.add_option("--scenarios-dir", st.scenarios_dir, "Where the 2-agent mini-game YAML files are");
  app.add_option("--games", st.games, "Mini-games")->delimiter(',')
      ->check(CLI::IsMember({"doorway", "intersection", "hallway", "l_corner"}));
  app.add_option("--controllers", st.controllers, "Methods of Table I")->delimiter(',')
      ->check(CLI::IsMember({"sbc", "orca", "nhttc", "spgp", "spgp_yield"}));
  app.add_option("--scale-controller", st.scale_controller, "The method of the scalability search")
      ->check(CLI::IsMember({"spgp", "spgp_yield"}))
      ->capture_default_str();
  app.add_option("--deltas", st.deltas, "Perturbation radii of the sweep, m")->delimiter(',')
      ->check(CLI::PositiveNumber);
  app.add_option("--max-agents", st.max_agents, "Largest N the scalability search tries")
      ->check(CLI::Range(1, 1000));
  app.add_option("--seeds", st.seeds, "Seeds per configuration")->check(CLI::Range(1, 1000));
  app.add_option("--lifelong-sizes", st.lifelong_sizes, "Lifelong: fleet sizes")->delimiter(',')
      ->check(CLI::Range(1, 5000));
  app.add_option("--lifelong-loads", st.lifelong_loads, "Lifelong: tasks per robot per simulated s")
      ->delimiter(',')->check(CLI::Range(0.0, 10.0));
  app.add_option("--lifelong-minutes", st.lifelong_minutes, "Lifelong: simulated minutes per run")
      ->check(CLI::Range(0.05, 1440.0));
  app.add_option("--jobs", st.jobs, "Worker processes")->check(CLI::Range(1, 256));
  std::string qp_solver = "auto";
  app.add_option("--qp-solver", qp_solver, "SBC/SPGP safety-filter QP: auto or ipopt (every component)")
      ->check(CLI::IsMember({"auto", "ipopt"}));
  app.footer("Exit codes: 0 done; 1 a scenario refused, --doc / --figures unusable, or a run ended in an "
             "error; 2 bad command line; 4 unexpected error.");
  if (const auto rc = fleet::tools::parse_command_line(app, argc, argv)) return *rc;
  st.qp_solver = parse_qp_solver(qp_solver);

  try {
    std::string text = read_file(doc);
    // Fail before hours of runs, not after: every region must exist.
    for (const std::string& part : parts) replace_generated_section(text, part, "");
    std::filesystem::create_directories(figures);
    json raw = json::object();
    for (const std::string& part : parts) {
      std::string body;
      if (part == "table1") body = table_one(st, raw);
      if (part == "delta_sweep") body = delta_sweep(st, figures, raw);
      if (part == "scalability") body = scalability(st, QueueLayout::TwoLanes, figures, raw);
      if (part == "scalability_dense") body = scalability(st, QueueLayout::Dense, figures, raw);
      if (part == "lifelong") body = lifelong(st, figures, raw);
      text = replace_generated_section(text, part, body);
      // After each part, so that a later failure keeps the earlier results.
      write_file(doc, text);
      if (!json_out.empty()) write_file(json_out, raw.dump(1) + "\n");
      std::cout << body << "\n";
    }
  } catch (const std::bad_alloc&) {
    throw;  // not the input's fault: exit 4 below
  } catch (const std::exception& e) {
    std::cerr << "fleet_experiments: " << e.what() << "\n";
    return fleet::tools::kExitInvalidInput;
  }
  return fleet::tools::kExitOk;
} catch (...) {
  return fleet::tools::exit_code_of_current_exception("fleet_experiments");
}
