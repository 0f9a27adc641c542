// fleet_daemon: the fleet-manager daemon. Loads a world (a scenario file, whose
// agents are expected and keep their goals, or a map with none), serves agents
// over Fast DDS on the given domain; with --http, a live web view of the fleet.
// Exit codes: 0 clean stop (SIGINT/SIGTERM or --max-time), 1 bad scenario or
// arguments (or a goal journal that cannot be used), 2 DDS or web view failure (e.g. its port is taken).
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <unistd.h>

#include <csignal>
#include <memory>
#include <optional>

#include "coordinator_node.hpp"
#include "fleet/dds/security_log.hpp"
#include "fleet/dds/teardown_guard.hpp"
#include "fleet/runtime/allocator_setup.hpp"
#include "fleet/scenario/scenario_loader.hpp"

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }
/// fleet_daemon@HOST (fleet_standby@HOST for a standby): a primary and a standby tell
/// themselves apart, on one host or two.
std::string default_name(bool standby) {
  const std::string base = standby ? "fleet_standby" : "fleet_daemon";
  char host[256] = {};
  if (gethostname(host, sizeof host - 1) != 0 || host[0] == '\0') return base;
  return base + "@" + host;
}
}  // namespace

int main(int argc, char** argv) {
  fleet::configure_allocator();
  CLI::App app{"Fleet-manager daemon: SBC safety filter + SPGP deadlock resolution over Fast DDS"};
  std::string scenario_file, controller = "spgp", qp_solver = "auto", log_level = "info";
  fleet::DaemonOptions o;
  bool no_agents = false;
  app.add_option("scenario", scenario_file, "Scenario YAML (world, and the agents to expect)")->required();
  app.add_flag("--map-only", no_agents, "Use only the scenario's world; agents join over DDS");
  o.name.clear();  // the default depends on --role (below)
  app.add_option("--name", o.name,
                 "Which daemon this is, on the diagnostics topic, in fleet_ctl agents, the web view and /metrics "
                 "(default: fleet_daemon@HOST, fleet_standby@HOST with --role standby)");
  std::string role;
  app.add_option("--role", role,
                 "Failover: primary (commands from the start) or standby (computes every tick and sends nothing "
                 "until the commander falls silent, then commands in a new term); each daemon its own --name; real "
                 "time, not with --security yet "
                 "(docs/operations.md, \"A standby daemon\")")
      ->check(CLI::IsMember({"primary", "standby"}));
  app.add_option("--takeover-after", o.failover.params.takeover_after,
                 "Failover: seconds without the commander's diagnostics before a standby takes over")
      ->check(CLI::Range(0.02, 10.0))
      ->capture_default_str();

  app.add_option("--domain", o.domain, "DDS domain id (0-232); transports from FASTRTPS_DEFAULT_PROFILES_FILE")
      ->check(CLI::Range(0, 232));
  app.add_option("--capacity", o.capacity,
                 "Agents served at most (scenario agents plus joiners); sizes every DDS resource limit")
      ->check(CLI::Range(1, fleet::dds::kMaxCapacity))
      ->capture_default_str();
  app.add_flag("--lockstep", o.coordinator.lockstep, "Tick k waits for every agent's state of tick k (reproducible)");
  app.add_option("--controller", controller, "sbc, spgp, orca, nhttc or spgp_yield (SPGP that gives way)")
      ->check(CLI::IsMember({"sbc", "spgp", "orca", "nhttc", "spgp_yield"}));
  app.add_option("--qp-solver", qp_solver, "SBC/SPGP safety-filter QP: auto (certified fast path) or ipopt")
      ->check(CLI::IsMember({"auto", "ipopt"}));
  app.add_option("--seed", o.coordinator.controller.seed, "Random seed (pseudo-goals, planning)");
  app.add_option("--planner-tries", o.coordinator.controller.planner_tries,
                 "RRT-Connect runs per path, the shortest kept (a warehouse's shelf rows: 24, as fleet_sim lifelong)")
      ->check(CLI::Range(1, 100))->capture_default_str();
  app.add_option("--stale-after", o.coordinator.stale_after, "Seconds without a state before an agent is stale");
  app.add_option("--lockstep-timeout", o.coordinator.lockstep_timeout, "Seconds a lockstep tick waits for a state");
  app.add_option("--lockstep-pace", o.coordinator.lockstep_pace,
                 "Lockstep: at most this many ticks per second (e.g. 20 for the scenario's own pace, to watch it "
                 "in the web view); 0: as fast as the agents answer")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--startup-timeout", o.coordinator.startup_timeout, "Seconds lockstep waits for the scenario's agents");
  o.coordinator.filter_budget = 0.5;
  app.add_option("--filter-budget", o.coordinator.filter_budget,
                 "Real time: share of the control period the safety filter's solves may take per tick; the robots "
                 "of a component left unsolved keep the plans they have (docs/math.md, \"Time budget\"); 0: none")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app.add_option("--max-time", o.coordinator.max_time, "Stop after this much simulated time (0: run until signalled)");
  app.add_option("--security", o.security.dir,
                 "DDS Security: the fleet's credentials (deploy/security/make-fleet-pki.sh OUT); off when unset");
  o.security.identity = "daemon";
  app.add_option("--identity", o.security.identity, "Identity under DIR/identities to present")
      ->capture_default_str();
  app.add_flag("--ros2-names", o.ros2_names,
               "Also write states, commands, statuses, diagnostics and the map under ROS 2's names (rt/fleet/..., "
               "fleet_msgs::msg::dds_::*_ types, keyless) for ROS 2 tools; not with --security (docs/interop.md)");
  app.add_option("--http", o.web.listen,
                 "Serve the live web view on HOST:PORT (e.g. 127.0.0.1:8080; off by default; docs/operations.md)");
  app.add_option("--http-token-file", o.web.token_file,
                 "File whose first line is the token that sending goals from the web needs (default: a random "
                 "token, printed at start)");
  app.add_option("--http-tokens", o.web.tokens_file,
                 "File of 'NAME TOKEN' lines, one per operator, read again at every request: deleting a line "
                 "revokes that operator's token at once (instead of --http-token-file)");
  app.add_option("--http-cert", o.web.cert_file,
                 "PEM certificate (chain) to serve the web view over HTTPS (with --http-key; "
                 "make-fleet-pki.sh --web issues one)");
  app.add_option("--http-key", o.web.key_file, "The unencrypted PEM private key of --http-cert");
  app.add_option("--http-assets", o.web.assets_dir, "The web page's files (default: installed, else the source tree's)");
  app.add_option("--http-runs", o.web.runs_dir,
                 "Directory of recorded runs (fleet_sim run / fleet_launch --out-dir) the page can replay");
  std::string journal_file;
  app.add_option("--journal", journal_file,
                 "SQLite file where accepted goals are recorded before the answer, and read back at start so that "
                 "they survive the daemon (created if missing; one per world; docs/operations.md)");
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
  CLI11_PARSE(app, argc, argv);
  o.failover.enabled = !role.empty();
  o.failover.primary = role != "standby";
  if (o.name.empty()) o.name = default_name(role == "standby");
  spdlog::set_level(spdlog::level::from_str(log_level));
  spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e [daemon] %l %v");

  fleet::Scenario scenario;
  std::unique_ptr<fleet::SqliteGoalJournal> journal;
  try {
    scenario = fleet::load_scenario(scenario_file);
    o.coordinator.controller.controller = fleet::parse_controller(controller);
    o.coordinator.controller.qp_solver = fleet::parse_qp_solver(qp_solver);
    if (o.web.enabled()) fleet::check_web_options(o.web);  // bad web options are bad arguments, before any DDS
    if (!journal_file.empty()) journal = std::make_unique<fleet::SqliteGoalJournal>(journal_file, scenario.name);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
  if (no_agents) scenario.agents.clear();
  // What the security plugins refuse is written to Fast DDS's log only: counted and
  // logged as ours (fleet/diagnostics' refused_participants and refused_endpoints).
  if (!o.security.dir.empty()) fleet::dds::watch_security_log(o.name);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    std::optional<fleet::dds::TeardownGuard> teardown;  // outlives the node: armed while it is torn down
    fleet::CoordinatorNode node(scenario, o, journal.get());
    const int rc = node.run(g_stop);
    spdlog::default_logger()->flush();
    teardown.emplace("fleet_daemon", fleet::dds::kTeardownSeconds, rc);
    return rc;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
}
