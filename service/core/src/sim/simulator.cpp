#include "fleet/sim/simulator.hpp"

#include <stdexcept>

namespace fleet {

Simulator::Simulator(const Scenario& scenario, SimulatorOptions options)
    : scenario_(scenario),
      controller_(std::make_unique<FleetController>(scenario.world, scenario.controller, options)) {
  record_.scenario = scenario_.name;
  record_.controller = to_string(options.controller);
  if (options.controller == ControllerKind::Sbc || options.controller == ControllerKind::Spgp ||
      options.controller == ControllerKind::SpgpYield)
    record_.qp_solver = to_string(options.qp_solver);
  record_.seed = options.seed;
  record_.dt = scenario_.controller.dt;
  for (const AgentSpec& spec : scenario_.agents) {
    std::string error;
    const std::size_t i = controller_->add_agent(spec, true, &error);
    if (!error.empty()) throw std::runtime_error("agent '" + spec.id + "': " + error);
    initial_paths_.push_back(controller_->path(i));
    states_.push_back({spec.start, Vec2::Zero()});
    AgentTrack track;
    track.id = spec.id;
    track.goal = spec.goal;
    track.radius = spec.radius;
    track.position.push_back(spec.start);
    track.velocity.push_back(Vec2::Zero());
    record_.agents.push_back(std::move(track));
  }
}

Simulator::~Simulator() = default;

void Simulator::step() {
  if (finished_) return;
  const double dt = scenario_.controller.dt;
  const FleetTick& t = controller_->tick(tick_ * dt, states_);
  record_.deadlocks_detected += t.deadlocks;
  for (const auto& [i, event] : t.new_pseudo_goals) record_.agents[i].pseudo_goals.push_back(event);
  bool all_arrived = true;
  for (std::size_t i = 0; i < states_.size(); ++i) {
    const AgentDecision& d = t.agents[i];
    // A simulated robot enforces its own limits whatever it is commanded (identity
    // for every controller's commands up to rounding, so trajectories are unchanged).
    const AgentSpec& spec = controller_->spec(i);
    const Vec2 u = within_limits(states_[i].velocity, d.u, spec.max_accel, spec.max_speed, dt);
    states_[i] = integrate(states_[i], u, dt);
    AgentTrack& track = record_.agents[i];
    track.control.push_back(u);
    track.nominal.push_back(d.u_hat);
    track.mode.push_back(d.mode);
    track.position.push_back(states_[i].position);
    track.velocity.push_back(states_[i].velocity);
    all_arrived &= controller_->arrived(i, states_[i]);
  }
  record_.stats.push_back(t.stats);
  record_.ticks = ++tick_;
  const bool out_of_time = tick_ * dt >= scenario_.run.time_limit - 1e-9;
  if (all_arrived || out_of_time) {
    record_.timed_out = !all_arrived;
    finish_record();
  }
}

double arrival_time(const AgentTrack& t, double dt, double tolerance) {
  int first = -1;
  for (int k = static_cast<int>(t.position.size()) - 1; k >= 0; --k) {
    if ((t.position[static_cast<std::size_t>(k)] - t.goal).norm() > tolerance) break;
    first = k;
  }
  return first < 0 ? -1.0 : first * dt;
}

void Simulator::finish_record() {
  finished_ = true;
  for (AgentTrack& t : record_.agents)
    t.arrival_time = arrival_time(t, record_.dt, scenario_.controller.goal_tolerance);
}

const RunRecord& Simulator::run() {
  while (!finished_) step();
  return record_;
}

}  // namespace fleet
