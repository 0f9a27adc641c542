// fleet_agent: one simulated robot process (double integrator) on Fast DDS.
// Exit codes: 0 clean stop (SIGINT/SIGTERM), 1 bad arguments, 2 DDS failure.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <optional>

#include "agent_node.hpp"
#include "fleet/dds/teardown_guard.hpp"

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Simulated fleet agent (double integrator) over Fast DDS"};
  fleet::AgentNodeOptions o;
  std::vector<double> start{0.0, 0.0};
  std::string log_level = "info";
  app.add_option("--id", o.id, "Agent id (unique in the fleet)")->required();
  app.add_option("--start", start, "Start position x y, metres")->expected(2);
  app.add_option("--radius", o.radius, "Radius, m")->check(CLI::PositiveNumber);
  app.add_option("--max-accel", o.max_accel, "Acceleration limit, m/s^2")->check(CLI::PositiveNumber);
  app.add_option("--max-speed", o.max_speed, "Speed limit, m/s")->check(CLI::PositiveNumber);
  app.add_option("--dt", o.dt, "Control period, s")->check(CLI::PositiveNumber);
  app.add_option("--domain", o.domain, "DDS domain id (0-232)")->check(CLI::Range(0, 232));
  app.add_option("--capacity", o.capacity, "Fleet size (agents) the DDS resource limits are sized for")
      ->check(CLI::Range(1, fleet::dds::kMaxCapacity))
      ->capture_default_str();
  app.add_flag("--lockstep", o.lockstep, "Step once per command of the current tick");
  app.add_option("--watchdog", o.watchdog, "Seconds without a command before braking")->check(CLI::PositiveNumber);
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error");
  app.add_option("--security", o.security_dir,
                 "DDS Security: the fleet's credentials (deploy/security/make-fleet-pki.sh OUT); off when unset");
  app.add_option("--identity", o.identity, "Identity under DIR/identities to present (default: agent-ID)");
  app.add_option("--latency-out", o.latency_out, "Write state-to-command latencies (s) to this file at exit");
  CLI11_PARSE(app, argc, argv);
  if (!std::isfinite(start[0]) || !std::isfinite(start[1])) {
    spdlog::error("--start must be finite");
    return 1;
  }
  o.start = fleet::Vec2(start[0], start[1]);
  spdlog::set_level(spdlog::level::from_str(log_level));
  spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e [agent " + o.id + "] %l %v");
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    std::optional<fleet::dds::TeardownGuard> teardown;  // outlives the node: armed while it is torn down
    fleet::AgentNode node(o);
    const int rc = node.run(g_stop);
    spdlog::default_logger()->flush();
    teardown.emplace("fleet_agent", fleet::dds::kTeardownSeconds, rc);
    return rc;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
}
