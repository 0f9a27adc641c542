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
#include <deque>
#include <memory>
#include <map>
#include <vector>
#include <thread>

#include "fleet/dds/convert.hpp"
#include "fleet/dds/fleet_participant.hpp"
#include "fleet/realtime/latency_log.hpp"
#include "fleet/realtime/sample_phase_lock.hpp"
#include "fleet/realtime/simulated_agent.hpp"
#include "fleet/scenario/scenario_loader.hpp"

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }
double wall_clock() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
struct Sim {
  fleet::SimulatedAgent agent;
  double last_command = 0.0;
  std::uint64_t answered = 0;  ///< newest state tick whose command latency was counted
  std::deque<std::pair<std::uint64_t, double>> sent;  ///< recent (state tick, when published)
};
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
  std::unique_ptr<fleet::dds::FleetParticipant> participant;
  fleet::dds::Writer<fleet::msg::AgentInfo> info;
  fleet::dds::Writer<fleet::msg::AgentState> state;
  fleet::dds::Reader<fleet::msg::AgentCommand> commands;
  try {
    participant = std::make_unique<fleet::dds::FleetParticipant>(
        domain, "fleet_agent_swarm", capacity,
        fleet::dds::Security{security_dir, identity, fleet::dds::Role::Agents, ids});
    info = participant->info_writer();
    state = participant->state_writer();
    // Only our agents' commands: the daemon's writer filters before sending.
    participant->set_stream_delivery(fleet::dds::StreamDelivery::NewestWins);  // real time: commands expire
    commands = participant->command_reader_for(ids);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
  std::map<std::string, Sim> sims;
  for (std::size_t i = from; i < to; ++i) {
    const fleet::AgentSpec& a = s.agents[i];
    sims.emplace(a.id, Sim{fleet::SimulatedAgent({a.start, fleet::Vec2::Zero()}, a.max_accel, a.max_speed, dt), 0.0, 0, {}});
    fleet::msg::AgentInfo m;
    m.agent_id(a.id);
    m.radius(a.radius);
    m.max_accel(a.max_accel);
    m.max_speed(a.max_speed);
    info.write(m);
  }
  // Speak once a coordinator can answer (as fleet_agent does): commands are
  // volatile, so one sent before our reader matched would be lost.
  const double t0 = wall_clock();
  while (!g_stop.load() && commands.matched() == 0 && wall_clock() - t0 < 30.0)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  auto publish = [&](const std::string& id, Sim& sim, std::uint32_t lag) {
    fleet::msg::AgentState m;
    m.agent_id(id);
    m.position(fleet::dds::to_msg(sim.agent.state().position));
    m.velocity(fleet::dds::to_msg(sim.agent.state().velocity));
    m.stamp(fleet::dds::now_msg());
    m.tick(sim.agent.tick());
    m.command_lag(lag);
    state.write(m);
    if (!latency_out.empty()) {
      sim.sent.emplace_back(sim.agent.tick(), wall_clock());
      if (sim.sent.size() > 8) sim.sent.pop_front();
    }
  };
  const double start = wall_clock();
  for (auto& [id, sim] : sims) {
    sim.last_command = start;
    publish(id, sim, fleet::kNoCommandLag);  // tick 0: where it starts
  }
  spdlog::info("{} agents on domain {}, capacity {}", sims.size(), domain, capacity);
  // The wait aimed at grows while some of our states miss their tick (a burst of many
  // states spreads out: locking on the least waited one is not enough) and shrinks
  // back slowly once none does.
  double target = fleet::kTargetStateWait;
  bool missed = false;
  fleet::SampleClock clock(dt, target);
  clock.start(start);
  std::size_t braking = 0;
  double shortest_wait = 1e9;  // over the commands answering our newest states
  std::vector<fleet::LatencySample> latencies;
  fleet::msg::AgentCommand c;
  while (!g_stop.load()) {
    const double now = wall_clock();
    while (commands.take(c)) {
      auto it = sims.find(c.agent_id());
      if (it == sims.end()) continue;
      fleet::SimulatedAgent& agent = it->second.agent;
      const fleet::Vec2 u = fleet::dds::from_msg(c.acceleration());
      if (agent.receive(u, c.state_tick(), c.valid_through_tick()) == fleet::SimulatedAgent::Receipt::Invalid) continue;
      it->second.last_command = now;
      if (c.state_tick() == agent.tick() && c.state_wait() < shortest_wait) {
        // Move the next sample now, before it is due, by the least waited state: the
        // agent closest to missing its tick.
        shortest_wait = c.state_wait();
        clock.correct(shortest_wait, c.tick() == c.state_tick());
      }
      missed |= c.tick() > c.state_tick();  // answered a tick late
      agent.answered(c.state_tick(), c.tick());
      for (const auto& [tick, at] : it->second.sent)
        if (tick == c.state_tick() && tick >= it->second.answered) {
          latencies.push_back({now - at, c.state_wait()});
          it->second.answered = tick + 1;
        }
    }
    // Every step that fell due (a late process catches up: its robots did not stop).
    const int due = clock.take_due(now);
    if (due == 0) {
      commands.wait(std::min(clock.next() - now, 0.005));
      continue;
    }
    shortest_wait = 1e9;
    std::size_t braking_now = 0;
    for (int k = 0; k < due; ++k) {
      braking_now = 0;
      for (auto& [id, sim] : sims) {
        const bool gone = now - sim.last_command > watchdog;
        braking_now += gone;
        std::uint32_t lag = fleet::kNoCommandLag;
        if (gone)
          sim.agent.step_braking();
        else
          lag = sim.agent.step();
        publish(id, sim, lag);
      }
    }
    target = missed ? std::min(target + 0.001, 0.25 * dt) : std::max(fleet::kTargetStateWait, target - 0.0001);
    clock.set_target(target);
    missed = false;
    if (braking_now != braking)
      spdlog::log(braking_now > braking ? spdlog::level::warn : spdlog::level::info,
                  "{} of {} agents without a command for {} s, braking to rest", braking_now, sims.size(), watchdog);
    braking = braking_now;
  }
  if (!latency_out.empty() && !fleet::write_latency_log(latency_out, latencies))
    spdlog::error("cannot write {}", latency_out);
  return 0;
}
