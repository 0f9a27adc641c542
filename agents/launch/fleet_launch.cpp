// fleet_launch: the whole fleet over DDS for one scenario: starts fleet_daemon and
// one fleet_agent process per agent (or K fleet_agent_swarm processes with
// --swarm K), waits until every agent has arrived (or the scenario's time limit),
// stops them, prints the metrics and writes CSV/SVG. With --http the daemon serves
// its live web view (and can replay the runs in --out-dir); --hold keeps the fleet
// running after that, for goals from the page or fleet_ctl, until Ctrl-C.
// Exit codes (service/tools/tool_exit.hpp): 0 every agent arrived, no collision,
// nothing missing; 1 the scenario refused (or does not fit --capacity, or --swarm
// without --realtime); 2 bad command line; 3 the run failed; 4 unexpected error.
#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <chrono>
#include <cstdio>
#include <sstream>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include "fleet/runtime/allocator_setup.hpp"
#include "fleet/metrics/run_metrics.hpp"
#include "fleet/report/svg_picture.hpp"
#include "fleet/report/trajectory_csv.hpp"
#include "fleet/report/world_json.hpp"
#include "fleet/http/view_server.hpp"
#include "fleet/scenario/scenario_limits.hpp"
#include "fleet/scenario/scenario_loader.hpp"
#include "fleet/sim/experiment.hpp"
#include "fleet/dds/convert.hpp"
#include "fleet/dds/teardown_guard.hpp"
#include "fleet_run.hpp"
#include "metrics_json.hpp"
#include "tool_exit.hpp"

#include <nlohmann/json.hpp>

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

/// "exit code 3" or "signal 11", from a ChildExit status.
std::string ended_with(int status) {
  return status > 128 ? "signal " + std::to_string(status - 128) : "exit code " + std::to_string(status);
}

/// An agent away from its goal when the run ended: where, in which mode, and why.
struct NotArrived {
  std::string id, mode, reason;
  fleet::AgentState state;
  fleet::Vec2 goal;
  double distance() const { return (state.position - goal).norm(); }
};

std::vector<NotArrived> not_arrived(const fleet::Scenario& s, const fleet::FleetRun& run) {
  std::vector<NotArrived> left;
  for (std::size_t i = 0; i < s.agents.size(); ++i) {
    if (run.at_goal(i)) continue;
    const fleet::msg::AgentStatus* st = run.status(s.agents[i].id);
    left.push_back({s.agents[i].id, st ? fleet::dds::mode_name(st->mode()) : "no status", st ? st->reason() : "",
                    run.latest(i), st ? fleet::dds::from_msg(st->goal()) : s.agents[i].goal});
  }
  return left;
}

void print_not_arrived(const std::vector<NotArrived>& left, bool timed_out) {
  if (left.empty()) return;
  std::printf("  not arrived         %zu agents%s:\n", left.size(), timed_out ? " when the scenario's time was up" : "");
  constexpr std::size_t kListed = 20;
  for (std::size_t k = 0; k < left.size() && k < kListed; ++k) {
    const NotArrived& a = left[k];
    std::printf("    %-12s %-10s at (%.2f, %.2f), %.2f m/s, %.2f m from its goal (%.2f, %.2f)%s%s\n", a.id.c_str(),
                a.mode.c_str(), a.state.position.x(), a.state.position.y(), a.state.velocity.norm(), a.distance(),
                a.goal.x(), a.goal.y(), a.reason.empty() ? "" : ": ", a.reason.c_str());
  }
  if (left.size() > kListed) std::printf("    ... and %zu more (every one in --json)\n", left.size() - kListed);
}

nlohmann::json not_arrived_json(const std::vector<NotArrived>& left) {
  nlohmann::json out = nlohmann::json::array();
  for (const NotArrived& a : left)
    out.push_back({{"id", a.id},
                   {"mode", a.mode},
                   {"reason", a.reason},
                   {"position", {a.state.position.x(), a.state.position.y()}},
                   {"speed", a.state.velocity.norm()},
                   {"goal", {a.goal.x(), a.goal.y()}},
                   {"distance_to_goal", a.distance()}});
  return out;
}
}  // namespace

int main(int argc, char** argv) try {
  fleet::configure_allocator();
  CLI::App app{"Run a scenario as a fleet of processes over Fast DDS and report its metrics"};
  fleet::FleetRunOptions o;
  std::string out_dir = "out";
  bool realtime = false;
  std::string filter_budget;
  app.add_option("scenario", o.scenario_file, "Scenario YAML")->required();
  app.add_option("--controller", o.controller, "sbc, spgp, orca, nhttc or spgp_yield (SPGP that gives way)")
      ->check(CLI::IsMember({"sbc", "spgp", "orca", "nhttc", "spgp_yield"}));
  app.add_option("--qp-solver", o.qp_solver, "The daemon's safety-filter QP: auto or ipopt")
      ->check(CLI::IsMember({"auto", "ipopt"}));
  app.add_option("--seed", o.seed, "Random seed");
  app.add_option("--filter-budget", filter_budget,
                 "Real time: the daemon's --filter-budget (share of the period its safety filter may take per tick; "
                 "0: none; default the daemon's)");
  app.add_option("--domain", o.domain, "DDS domain id (0-232)")->check(CLI::Range(0, 232));
  app.add_flag("--realtime", realtime, "Real-time mode instead of lockstep");
  app.add_option("--capacity", o.capacity, "Fleet size (agents) every process sizes its DDS resource limits for")
      ->check(CLI::Range(1, fleet::dds::kMaxCapacity))
      ->capture_default_str();
  app.add_option("--swarm", o.swarm, "Run the agents in K fleet_agent_swarm processes (real time) instead of one "
                                     "fleet_agent process each")
      ->check(CLI::PositiveNumber);
  app.add_option("--security", o.security_dir,
                 "DDS Security: the fleet's credentials (deploy/security/make-fleet-pki.sh OUT) for every process");
  app.add_option("--out-dir", out_dir, "Directory for logs, CSV, JSON and SVG");
  std::string json_out;
  app.add_option("--json", json_out, "Write a summary (run metrics, tick budget, latency) to FILE");
  std::vector<std::string> agent_programs;
  app.add_option("--agent-program", agent_programs,
                 "ID=PATH: run agent ID with PATH instead of fleet_agent (same command line; a name without '/' "
                 "is looked up beside fleet_launch), e.g. a=fleet_cyclone_agent; repeatable")
      ->allow_extra_args(false);
  std::string daemon_prefix;
  app.add_option("--daemon-prefix", daemon_prefix,
                 "Words (space-separated, the first an absolute path) run before the daemon's command, which "
                 "they must exec, e.g. '/usr/sbin/ip netns exec NS' (deploy/netfault.sh)");
  std::string standby_prefix;
  app.add_option("--standby-prefix", standby_prefix,
                 "With --standby: the words run before the standby's command instead of --daemon-prefix's; "
                 "'none' for none (the standby beside the launcher, deploy/netfault.sh --case standby)");
  std::string http_listen, http_cert, http_key;
  bool hold = false;
  app.add_option("--http", http_listen,
                 "The daemon serves its live web view on HOST:PORT (e.g. 127.0.0.1:8080); the page's URL, with "
                 "the token for goals, is printed (token in OUT/web-token)");
  app.add_option("--http-cert", http_cert,
                 "With --http: serve the view over HTTPS with this PEM certificate (make-fleet-pki.sh --web)");
  app.add_option("--http-key", http_key, "With --http-cert: its unencrypted PEM key");
  app.add_flag("--hold", hold, "Keep the fleet running once every agent has arrived, until Ctrl-C");
  app.add_flag("--standby", o.standby,
               "Also a standby daemon (fleet_daemon --role standby --name fleet_standby; its log "
               "standby.log), which takes over if the daemon dies (docs/operations.md, \"A standby daemon\"); with --security, as the identity daemon-standby");
  double pace = 0.0;
  app.add_option("--pace", pace, "Lockstep: at most this many ticks per second (20: the scenario's own pace)")
      ->check(CLI::NonNegativeNumber);
  if (const auto rc = fleet::tools::parse_command_line(app, argc, argv)) return *rc;
  o.lockstep = !realtime;
  {
    std::istringstream words(daemon_prefix);
    for (std::string w; words >> w;) o.daemon_prefix.push_back(w);
  }
  if (!standby_prefix.empty()) {
    o.standby_prefix.emplace();
    std::istringstream words(standby_prefix == "none" ? std::string() : standby_prefix);
    for (std::string w; words >> w;) o.standby_prefix->push_back(w);
  }
  for (const std::string& spec : agent_programs) {
    try {
      fleet::add_agent_program(o.agent_programs, spec);
    } catch (const std::invalid_argument& e) {
      std::cerr << "fleet_launch: --agent-program: " << e.what() << "\n";
      return fleet::tools::kExitUsage;
    }
  }
  if (o.swarm > 0 && !o.agent_programs.empty()) {
    std::cerr << "fleet_launch: --agent-program replaces fleet_agent processes, not swarm processes: drop --swarm\n";
    return 1;
  }
  if (o.swarm > 0 && o.lockstep) {
    std::cerr << "fleet_launch: --swarm runs real time (swarm processes do not step in lockstep): add --realtime\n";
    return 1;
  }
  if (o.standby && !o.security_dir.empty() &&
      !std::filesystem::exists(o.security_dir + "/identities/daemon-standby/cert.pem")) {
    std::cerr << "fleet_launch: --standby with --security needs the standby's identity daemon-standby in "
              << o.security_dir << " (deploy/security/make-fleet-pki.sh " << o.security_dir << " --daemons standby)\n";
    return 1;
  }

  // What check accepts fits the fleet's DDS limits: ids are keys, and --capacity
  // can cover every agent.
  static_assert(fleet::limits::kMaxIdLength <= fleet::dds::kMaxAgentIdLength);
  static_assert(fleet::limits::kMaxAgents <= static_cast<std::size_t>(fleet::dds::kMaxCapacity));
  fleet::Scenario s;
  try {
    s = fleet::load_scenario(o.scenario_file);
  } catch (const fleet::ScenarioError& e) {
    std::cerr << e.what() << "\n";
    return fleet::tools::kExitInvalidInput;
  }
  if (s.agents.size() > static_cast<std::size_t>(o.capacity)) {
    std::cerr << "fleet_launch: the scenario has " << s.agents.size() << " agents, more than --capacity "
              << o.capacity << " (at most " << fleet::dds::kMaxCapacity << ")\n";
    return fleet::tools::kExitInvalidInput;
  }
  std::filesystem::create_directories(out_dir);
  o.log_dir = out_dir;
  if (!filter_budget.empty()) o.daemon_args.insert(o.daemon_args.end(), {std::string("--filter-budget"), filter_budget});
  if (pace > 0.0) o.daemon_args.insert(o.daemon_args.end(), {"--lockstep-pace", std::to_string(pace)});
  std::string web_url;
  if (!http_listen.empty()) {
    std::string host;
    int port = 0;
    try {
      fleet::http::parse_listen_address(http_listen, host, port);
    } catch (const std::invalid_argument& e) {
      std::cerr << "fleet_launch: " << e.what() << "\n";
      return fleet::tools::kExitUsage;
    }
    const std::string token_file = out_dir + "/web-token", token = fleet::http::random_token();
    {
      std::ofstream(token_file) << token << "\n";
    }
    std::filesystem::permissions(token_file, std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
    o.daemon_args.insert(o.daemon_args.end(),
                         {"--http", http_listen, "--http-token-file", token_file, "--http-runs", out_dir});
    if (!http_cert.empty() || !http_key.empty()) {
      try {
        fleet::http::check_tls_files(http_cert, http_key);
      } catch (const std::runtime_error& e) {
        std::cerr << "fleet_launch: " << e.what() << "\n";
        return fleet::tools::kExitInvalidInput;
      }
      o.daemon_args.insert(o.daemon_args.end(), {"--http-cert", http_cert, "--http-key", http_key});
    }
    web_url = std::string(http_cert.empty() ? "http://" : "https://") + host + ":" + std::to_string(port) + "/#token=" + token;
  }
  o.measure_latency = true;
  for (const auto& e : std::filesystem::directory_iterator(out_dir))  // a previous run's
    if (e.path().filename().string().rfind("latency_", 0) == 0) std::filesystem::remove(e.path());
  const auto t0 = std::chrono::steady_clock::now();
  auto run = std::make_unique<fleet::FleetRun>(s, o);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  run->start_all();
  if (o.swarm > 0)
    std::printf("fleet_launch: daemon and %zu agents in %d swarm processes on domain %d (real-time), capacity %d\n",
                s.agents.size(), o.swarm, o.domain, o.capacity);
  else
    std::printf("fleet_launch: daemon and %zu agent processes on domain %d (%s), capacity %d\n", s.agents.size(),
                o.domain, o.lockstep ? "lockstep" : "real-time", o.capacity);
  if (!web_url.empty()) std::printf("fleet_launch: live web view at %s\n", web_url.c_str());
  std::fflush(stdout);
  // Wall time by the clock: lockstep may run slower than real time, real time
  // gets 10 s beyond the scenario's limit for start-up.
  const double wall_limit = o.lockstep ? 600.0 : s.run.time_limit + 10.0;
  auto last_check = std::chrono::steady_clock::now();
  auto report_ended = [&] {  // once a second: a process that died is named at once
    if (std::chrono::steady_clock::now() - last_check < std::chrono::seconds(1)) return;
    last_check = std::chrono::steady_clock::now();
    for (const fleet::ChildExit& e : run->check_processes())
      std::fprintf(stderr, "fleet_launch: %s (pid %d) ended during the run with %s\n", e.program.c_str(),
                   static_cast<int>(e.pid), ended_with(e.status).c_str());
  };
  const bool arrived = run->poll_until([&] {
    report_ended();
    if (g_stop.load() || run->all_arrived()) return true;
    for (std::size_t i = 0; i < s.agents.size(); ++i)
      if (run->latest_tick(i) * s.controller.dt >= s.run.time_limit) return true;
    return false;
  }, wall_limit) && run->all_arrived();
  if (hold && !g_stop.load()) {
    std::printf("fleet_launch: %s; the fleet keeps running for new goals until Ctrl-C (--hold)\n",
                arrived ? "every agent arrived" : "the scenario's time is up");
    std::fflush(stdout);
    while (!g_stop.load()) run->poll_until([&] {
      report_ended();
      return g_stop.load();
    }, 3600.0);
  }
  // Every agent's last tick too: the recorder hears the agents one by one.
  const std::uint64_t last = run->settle();
  fleet::RunRecord rec = run->record(last);
  const fleet::MeasuredSafety measured = run->measured();
  if (const std::size_t filled = run->interpolated_ticks())
    std::fprintf(stderr, "fleet_launch: %zu agent ticks interpolated across gaps of at most 5 ticks for the record's "
                 "metrics (the verdict uses measured states only)\n", filled);
  for (std::size_t i = 0; i < s.agents.size(); ++i)
    if (run->samples(i) == 0)
      std::fprintf(stderr, "fleet_launch: agent '%s' never published a state\n", s.agents[i].id.c_str());
  const std::vector<NotArrived> left = not_arrived(s, *run);  // before the processes go
  run->shutdown();
  // A process that crashed during the run (its status is there at once) or needed
  // SIGKILL is named: the run's figures do not hide it.
  std::size_t killed = 0, failed = 0;
  for (const fleet::ChildExit& e : run->exits()) {
    killed += e.killed;
    if (e.killed)
      std::fprintf(stderr, "fleet_launch: %s (pid %d) had not exited %.1f s after SIGTERM: killed\n",
                   e.program.c_str(), static_cast<int>(e.pid), e.seconds);
    if (e.killed || e.status == 0) continue;
    ++failed;
    std::fprintf(stderr, "fleet_launch: %s (pid %d) ended with %s%s\n", e.program.c_str(), static_cast<int>(e.pid),
                 ended_with(e.status).c_str(), e.status > 128 ? " (it crashed or was killed during the run)" : "");
  }
  const fleet::RunTiming timing = run->timing();  // the agents write their latencies as they exit
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // Results first: everything is printed and written before DDS is torn down.
  rec.timed_out = !arrived;
  for (fleet::AgentTrack& t : rec.agents) t.arrival_time = fleet::arrival_time(t, rec.dt, s.controller.goal_tolerance);
  fleet::SimulatorOptions so;
  so.controller = fleet::parse_controller(o.controller);
  so.qp_solver = fleet::parse_qp_solver(o.qp_solver);
  so.seed = o.seed;
  const auto solo = fleet::solo_trajectories(s, so);
  fleet::RunMetrics m = fleet::compute_metrics(s, rec, solo);
  // The verdict and the safety figures from every measured state, past any gap of the
  // recording; the record's own figures (velocity change, path deviation) cover its
  // aligned part.
  m.success = measured.success();
  m.arrived = measured.arrived;
  m.collisions = measured.collisions;
  m.min_separation = measured.min_separation;
  m.min_wall_clearance = measured.min_wall_clearance;
  m.makespan = measured.makespan;
  m.fallbacks = static_cast<int>(timing.fallbacks);
  std::printf("%s over DDS (%s, %s, seed %llu): %.1f s wall\n", s.name.c_str(), o.controller.c_str(),
              o.lockstep ? "lockstep" : "real-time", static_cast<unsigned long long>(o.seed), wall);
  std::printf("  success             %s (%d/%d arrived, %d collisions; from %llu measured states)\n",
              m.success ? "yes" : "no", m.arrived, m.agents, m.collisions,
              static_cast<unsigned long long>(measured.states));
  std::printf("  avg velocity change %.4f m/s per tick\n", m.avg_delta_velocity);
  std::printf("  path deviation      %.3f m\n", m.path_deviation);
  std::printf("  makespan            %.2f s\n", m.makespan);
  std::printf("  min separation      %.4f m%s%s\n", m.min_separation, measured.closest_pair.empty() ? "" : ", ",
              measured.closest_pair.c_str());
  std::printf("  min wall clearance  %.4f m%s%s\n", m.min_wall_clearance, measured.closest_wall.empty() ? "" : ", ",
              measured.closest_wall.c_str());
  std::printf("  recording           %llu ticks, %d aligned; %llu agent ticks without a measured state "
              "(lost or late; the verdict covers every state measured)\n",
              static_cast<unsigned long long>(measured.last_tick), m.aligned_samples,
              static_cast<unsigned long long>(measured.missing));
  std::printf("  daemon ticks        %llu, %llu overran, on-time ratio %.4f (compute median %.2f ms, up to %.1f ms, "
              "late up to %.1f ms); %llu braking fallbacks in %zu diagnostics received\n",
              static_cast<unsigned long long>(timing.ticks), static_cast<unsigned long long>(timing.overruns),
              timing.on_time_ratio, timing.median_compute_ms, timing.max_compute_ms, timing.max_late_ms,
              static_cast<unsigned long long>(timing.fallbacks), timing.diagnostics);
  std::printf("  state-to-command    median %.2f ms, p99 %.2f ms, max %.2f ms over %zu commands (states in before "
              "their tick was due: median %.2f ms, p99 %.2f ms)\n",
              timing.latency_median_ms, timing.latency_p99_ms, timing.latency_max_ms, timing.latency_samples,
              timing.state_wait_median_ms, timing.state_wait_p99_ms);
  if (o.lockstep) {
  } else if (run->all_commanded_after() >= 0.0)  // (lockstep states do not say what was heard)
    std::printf("  discovery           every agent commanded %.2f s after the launch (as the recorder saw it)\n",
                run->all_commanded_after());
  else
    std::printf("  discovery           not every agent was ever commanded\n");
  std::printf("  processes           %zu: %zu exited cleanly, %zu failed or crashed, %zu killed at the end\n",
              run->exits().size(), run->exits().size() - failed - killed, failed, killed);
  print_not_arrived(left, rec.timed_out);
  if (!json_out.empty()) {
    nlohmann::json j;
    j["timed_out"] = rec.timed_out;
    j["not_arrived"] = not_arrived_json(left);
    j["processes"] = run->exits().size();
    j["processes_killed"] = killed;
    j["processes_failed"] = failed;  // a non-zero exit code or a signal, not SIGKILL at the end
    j["scenario"] = s.name;
    j["mode"] = o.lockstep ? "lockstep" : "real-time";
    j["agents"] = s.agents.size();
    j["swarm"] = o.swarm;
    j["wall_s"] = wall;
    j["metrics"] = fleet::metrics_to_json(m);
    j["measured"] = {{"states", measured.states},
                     {"missing", measured.missing},
                     {"last_tick", measured.last_tick},
                     {"closest_pair", measured.closest_pair},
                     {"closest_wall", measured.closest_wall}};
    j["ticks"] = timing.ticks;
    j["overruns"] = timing.overruns;
    j["on_time_ratio"] = timing.on_time_ratio;
    j["fallbacks"] = timing.fallbacks;
    j["diagnostics"] = timing.diagnostics;
    j["max_compute_ms"] = timing.max_compute_ms;
    j["median_compute_ms"] = timing.median_compute_ms;
    j["max_late_ms"] = timing.max_late_ms;
    j["latency_samples"] = timing.latency_samples;
    j["latency_median_ms"] = timing.latency_median_ms;
    j["latency_p99_ms"] = timing.latency_p99_ms;
    j["latency_max_ms"] = timing.latency_max_ms;
    j["state_wait_median_ms"] = timing.state_wait_median_ms;
    j["state_wait_p99_ms"] = timing.state_wait_p99_ms;
    if (!o.lockstep) j["all_commanded_s"] = run->all_commanded_after();  // -1: never
    std::ofstream out(json_out);
    out << j.dump(2) << "\n";
    if (!out) std::fprintf(stderr, "fleet_launch: cannot write %s\n", json_out.c_str());
  }
  const std::string base = out_dir + "/" + s.name + "_dds_" + o.controller + "_s" + std::to_string(o.seed);
  std::string err;
  fleet::write_trajectory_csv_file(rec, base + ".csv", &err);
  fleet::write_svg_file(s, rec, {}, base + ".svg", &err);
  fleet::write_world_json_file(s, base + "_world.json", &err);
  std::printf("  wrote %s.{csv,svg} and %s_world.json (to replay it: --http); process logs in %s/\n", base.c_str(),
              base.c_str(), out_dir.c_str());
  std::fflush(stdout);
  const int rc = m.success ? fleet::tools::kExitOk : fleet::tools::kExitRunFailed;
  {
    // Longer than the others': its recorder holds every agent's instances.
    const fleet::dds::TeardownGuard guard("fleet_launch", 3 * fleet::dds::kTeardownSeconds, rc);
    run.reset();
  }
  return rc;
} catch (...) {
  // Unwinding stops the fleet's processes (FleetRun's destructor) before the exit.
  return fleet::tools::exit_code_of_current_exception("fleet_launch");
}
