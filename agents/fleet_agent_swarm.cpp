// fleet_agent_swarm: many simulated agents in one process (one DDS participant),
// real-time mode, for scale tests: agents [from, to) of a scenario file.
// Same behaviour per agent as fleet_agent (exact double integrator, latest command,
// braking watchdog); exit 0 after SIGINT/SIGTERM.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <csignal>
#include <map>
#include <thread>

#include "fleet/dds/convert.hpp"
#include "fleet/dds/fleet_participant.hpp"
#include "fleet/dynamics/double_integrator.hpp"
#include "fleet/scenario/scenario_loader.hpp"

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }
double wall_clock() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
struct Sim {
  fleet::AgentSpec spec;
  fleet::AgentState state;
  fleet::Vec2 u{0.0, 0.0};
  double last_command = 0.0;
};
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Many simulated agents in one process (real-time), for scale tests"};
  std::string file;
  std::size_t from = 0, to = SIZE_MAX;
  int domain = 0;
  int capacity = fleet::dds::kDefaultCapacity;
  double watchdog = 0.5;
  std::string log_level = "info";
  app.add_option("scenario", file, "Scenario YAML")->required();
  app.add_option("--from", from, "First agent index");
  app.add_option("--to", to, "One past the last agent index");
  app.add_option("--domain", domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--capacity", capacity, "Fleet size (agents) the DDS resource limits are sized for")
      ->check(CLI::Range(1, fleet::dds::kMaxCapacity))
      ->capture_default_str();
  app.add_option("--watchdog", watchdog, "Seconds without a command before an agent brakes")
      ->check(CLI::PositiveNumber);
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
  fleet::dds::FleetParticipant p(domain, "fleet_agent_swarm", capacity);
  auto info = p.info_writer();
  auto state = p.state_writer();
  std::vector<std::string> ids;
  for (std::size_t i = from; i < to; ++i) ids.push_back(s.agents[i].id);
  // Only our agents' commands: the daemon's writer filters before sending.
  auto commands = p.command_reader_for(ids);
  std::map<std::string, Sim> sims;
  for (std::size_t i = from; i < to; ++i) {
    const fleet::AgentSpec& a = s.agents[i];
    sims[a.id] = {a, {a.start, fleet::Vec2::Zero()}, fleet::Vec2::Zero(), 0.0};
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
  const double start = wall_clock();
  for (auto& [id, sim] : sims) sim.last_command = start;
  spdlog::info("{} agents on domain {}, capacity {}", sims.size(), domain, capacity);
  std::uint64_t tick = 0;
  std::size_t braking = 0;
  double next = start;
  fleet::msg::AgentCommand c;
  while (!g_stop.load()) {
    const double now = wall_clock();
    while (commands.take(c)) {
      auto it = sims.find(c.agent_id());
      if (it == sims.end()) continue;
      const fleet::Vec2 u = fleet::dds::from_msg(c.acceleration());
      if (!fleet::is_finite(u) || u.norm() > it->second.spec.max_accel * (1 + 1e-6)) continue;
      it->second.u = u;
      it->second.last_command = now;
    }
    if (now < next) {
      commands.wait(std::min(next - now, 0.005));
      continue;
    }
    next += dt;
    if (now > next + dt) next = now + dt;  // overrun: step once, do not burst
    std::size_t braking_now = 0;
    for (auto& [id, sim] : sims) {
      const bool brake = now - sim.last_command > watchdog;
      braking_now += brake;
      const fleet::Vec2 u =
          brake ? fleet::braking_acceleration(sim.state.velocity, sim.spec.max_accel, dt) : sim.u;
      sim.state = fleet::integrate(sim.state, u, dt);
      fleet::msg::AgentState m;
      m.agent_id(id);
      m.position(fleet::dds::to_msg(sim.state.position));
      m.velocity(fleet::dds::to_msg(sim.state.velocity));
      m.stamp(fleet::dds::now_msg());
      m.tick(tick);
      state.write(m);
    }
    if (braking_now != braking)
      spdlog::log(braking_now > braking ? spdlog::level::warn : spdlog::level::info,
                  "{} of {} agents without a command for {} s, braking to rest", braking_now, sims.size(), watchdog);
    braking = braking_now;
    ++tick;
  }
  return 0;
}
