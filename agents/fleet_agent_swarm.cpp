// fleet_agent_swarm: many simulated agents in one process (one DDS participant),
// real-time mode, for scale tests: agents [from, to) of a scenario file.
// Same behaviour per agent as fleet_agent in real time (a SimulatedAgent each: exact
// double integrator within its limits, a command drives only its valid steps, braking
// otherwise), all sampled together on the coordinator's tick clock (one phase lock,
// on the shortest wait any of them reports); exit 0 after SIGINT/SIGTERM.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <csignal>
#include <fstream>
#include <memory>
#include <optional>
#include <vector>
#include <thread>

#include "fleet/dds/convert.hpp"
#include "fleet/dds/fleet_participant.hpp"
#include "fleet/dds/teardown_guard.hpp"
#include "fleet/realtime/agent_loop.hpp"
#include "fleet/realtime/participant_lease.hpp"
#include "fleet/realtime/latency_log.hpp"
#include "fleet/scenario/scenario_loader.hpp"

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }
double wall_clock() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Many simulated agents in one process (real-time), for scale tests"};
  std::string file;
  std::size_t from = 0, to = SIZE_MAX;
  int domain = 0;
  int capacity = fleet::dds::kDefaultCapacity;
  double watchdog = 0.5;
  std::string log_level = "info", latency_out, security_dir, identity;
  app.add_option("scenario", file, "Scenario YAML")->required();
  app.add_option("--from", from, "First agent index");
  app.add_option("--to", to, "One past the last agent index");
  app.add_option("--domain", domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--capacity", capacity, "Fleet size (agents) the DDS resource limits are sized for")
      ->check(CLI::Range(1, fleet::dds::kMaxCapacity))
      ->capture_default_str();
  app.add_option("--watchdog", watchdog, "Seconds without a command before an agent brakes")
      ->check(CLI::PositiveNumber);
  app.add_option("--latency-out", latency_out,
                 "Write every agent's state-to-command latencies (s) to this file at exit");
  app.add_option("--security", security_dir,
                 "DDS Security: the fleet's credentials (deploy/security/make-fleet-pki.sh OUT); off when unset");
  app.add_option("--identity", identity, "Identity under DIR/identities to present (with --security: swarm-J)");
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
  CLI11_PARSE(app, argc, argv);
  spdlog::set_level(spdlog::level::from_str(log_level));
  fleet::Scenario s;
  try {
    s = fleet::parse_scenario([&] {
      std::ifstream in(file);
      return std::string(std::istreambuf_iterator<char>(in), {});
    }(), file);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const double dt = s.controller.dt;
  to = std::min(to, s.agents.size());
  if (from >= to) {
    spdlog::error("no agents in [{}, {}) of {} ({} agents)", from, to, file, s.agents.size());
    return 1;
  }
  spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e [swarm " + std::to_string(from) + "-" + std::to_string(to - 1) +
                      "] %l %v");
  std::vector<std::string> ids;
  for (std::size_t i = from; i < to; ++i) ids.push_back(s.agents[i].id);
  if (!security_dir.empty() && identity.empty()) {
    spdlog::error("--security needs --identity (the swarm-J identity whose permissions cover agents {}-{})", from,
                  to - 1);
    return 1;
  }
  std::optional<fleet::dds::TeardownGuard> teardown;  // outlives the DDS entities below
  std::unique_ptr<fleet::dds::FleetParticipant> participant;
  fleet::dds::Writer<fleet::msg::AgentInfo> info;
  fleet::dds::Writer<fleet::msg::AgentState> state;
  fleet::dds::Reader<fleet::msg::AgentCommand> commands;
  // Joins the domain and announces the agents; again after a stop the daemon may have
  // dropped this process for (fleet/realtime/participant_lease.hpp).
  auto connect = [&] {
    info = {};  // the handles first: the participant deletes what they point to
    state = {};
    commands = {};
    participant.reset();
    participant = std::make_unique<fleet::dds::FleetParticipant>(
        domain, "fleet_agent_swarm", capacity,
        fleet::dds::Security{security_dir, identity, fleet::dds::Role::Agents, ids});
    info = participant->info_writer();
    state = participant->state_writer();
    // Only our agents' commands: the daemon's writer filters before sending.
    participant->set_stream_delivery(fleet::dds::StreamDelivery::NewestWins);  // real time: commands expire
    commands = participant->command_reader_for(ids);
    for (std::size_t i = from; i < to; ++i) {
      const fleet::AgentSpec& a = s.agents[i];
      fleet::msg::AgentInfo m;
      m.agent_id(a.id);
      m.radius(a.radius);
      m.max_accel(a.max_accel);
      m.max_speed(a.max_speed);
      info.write(m);
    }
  };
  try {
    connect();
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
  std::vector<fleet::AgentSetup> robots;
  for (std::size_t i = from; i < to; ++i) {
    const fleet::AgentSpec& a = s.agents[i];
    robots.push_back({a.id, {a.start, fleet::Vec2::Zero()}, a.max_accel, a.max_speed, a.radius});
  }
  // Speak once a coordinator can answer (as fleet_agent does): commands are
  // volatile, so one sent before our reader matched would be lost.
  const double t0 = wall_clock();
  while (!g_stop.load() && commands.matched() == 0 && wall_clock() - t0 < 30.0)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  const fleet::WallMap walls = s.world.enclosed_wall_map();  // the robots' own safety layer keeps off them
  fleet::AgentLoopOptions lo;
  lo.walls = &walls;
  lo.dt = dt;
  lo.watchdog = watchdog;
  lo.adaptive_target = true;  // 50 states go out one write after the other
  lo.record_latency = !latency_out.empty();
  fleet::AgentLoop loop(std::move(robots), lo, [](bool warning, const std::string& line) {
    spdlog::log(warning ? spdlog::level::warn : spdlog::level::info, "{}", line);
  });
  std::vector<fleet::StateOut> out;
  auto publish = [&]() {
    for (const fleet::StateOut& st : out) {
      fleet::msg::AgentState m;
      m.agent_id(loop.id(st.agent));
      m.position(fleet::dds::to_msg(st.state.position));
      m.velocity(fleet::dds::to_msg(st.state.velocity));
      m.stamp(fleet::dds::now_msg());
      m.tick(st.tick);
      m.command_lag(st.command_lag);
      m.plan_tick(st.plan.id);
      m.plan_anchor_tick(st.plan.anchor);
      m.plan_acceleration(fleet::dds::to_msg(st.plan.u));
      m.plan_last_tick(st.plan.last);
      m.heard_tick(st.heard_tick);
      m.heard_at_tick(st.heard_at);
      m.numbering(st.numbering);
      m.term(st.term);
      state.write(m);
    }
    out.clear();
  };
  loop.start(wall_clock(), out);
  publish();
  spdlog::info("{} agents on domain {}, capacity {}", loop.size(), domain, capacity);
  fleet::msg::AgentCommand c;
  fleet::StopWatcher stop_watcher;
  while (!g_stop.load()) {
    const double now = wall_clock();
    if (const double stopped = stop_watcher.take(); fleet::may_have_been_dropped(stopped)) {
      spdlog::warn("this process did not run for {:.2f} s (stopped or starved): leaving the domain and joining it "
                   "again as a new participant, so that the daemon matches it afresh (docs/wire-protocol.md, "
                   "\"Participant lease\")",
                   stopped);
      try {
        connect();
      } catch (const std::exception& e) {
        spdlog::error("{}", e.what());
        return 2;
      }
    }
    while (commands.take(c)) loop.receive(fleet::dds::command_in(c), now);
    loop.step_due(now, out);
    if (out.empty()) {
      commands.wait(std::clamp(loop.next_wake() - now, 0.0, 0.005));
      continue;
    }
    publish();
  }
  const std::vector<fleet::LatencySample>& latencies = loop.latencies();
  if (!latency_out.empty() && !fleet::write_latency_log(latency_out, latencies))
    spdlog::error("cannot write {}", latency_out);
  spdlog::default_logger()->flush();
  teardown.emplace("fleet_agent_swarm", fleet::dds::kTeardownSeconds, 0);
  return 0;
}
