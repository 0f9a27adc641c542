// Fuzz target: FleetController::tick over arbitrary state sequences. The input is a
// program: byte 0 picks the method (sbc, spgp, orca, nhttc) and the world (open, or a
// doorway); then each byte is an operation on the controller, as the daemon would
// call it: add an agent (appearing), overwrite an agent's state (far, huge, infinite,
// NaN, anything), move it a little, set a goal, make it an obstacle or take that back
// (vanishing and coming back), give an obstacle its reach or an agent its command
// delay, or run a tick, after which the states move by the commands, as robots would.
//
// Respected, as fleet_controller.hpp documents them: one state per agent, reach and
// delay >= 0. Agent specs are finite and positive (every AgentSpec source, the loader
// and the daemon's AgentInfo check, makes them so). Everything else is probed.
// After every tick: a decision per agent, each acceleration finite and within its
// agent's alpha (AvoidanceOutput's promise), zero for obstacles, and no method's
// command replaced for being non-finite unless the states were extreme.
#include <string>
#include <vector>

#include "fleet/control/fleet_controller.hpp"
#include "fleet/dynamics/double_integrator.hpp"
#include "fuzz_check.hpp"

namespace {

constexpr std::size_t kMaxAgents = 8;
constexpr int kMaxTicks = 24;

fleet::WorldSpec make_world(bool doorway) {
  fleet::WorldSpec w;
  w.bounds = {{-4.0, -3.0}, {4.0, 3.0}};
  if (doorway) {
    w.walls.push_back({"upper", fleet::Polygon::thick_segment({0.0, 3.0}, {0.0, 0.4}, 0.2)});
    w.walls.push_back({"lower", fleet::Polygon::thick_segment({0.0, -3.0}, {0.0, -0.4}, 0.2)});
  }
  return w;
}

/// Finite and > 0: mostly plausible, sometimes tiny or huge.
double positive(fleet::fuzz::ByteReader& in, double lo, double hi) {
  const std::uint8_t k = in.byte();
  if (k == 0) return 1e-9;
  if (k == 1) return 1e9;
  return in.in(lo, hi);
}

void check_tick(const fleet::FleetController& c, const fleet::FleetTick& t, const std::vector<fleet::AgentState>& s,
                const std::vector<bool>& obstacle) {
  if (std::getenv("FUZZ_TRACE"))  // what the controller saw and decided, tick by tick (debugging a finding)
    for (std::size_t i = 0; i < c.size(); ++i)
      std::fprintf(stderr, "agent %zu: p (%g, %g) v (%g, %g) obstacle %d mode %d u (%g, %g) u_hat (%g, %g)\n", i,
                   s[i].position.x(), s[i].position.y(), s[i].velocity.x(), s[i].velocity.y(),
                   obstacle[i] ? 1 : 0, static_cast<int>(t.agents[i].mode), t.agents[i].u.x(), t.agents[i].u.y(),
                   t.agents[i].u_hat.x(), t.agents[i].u_hat.y());
  FUZZ_CHECK(t.agents.size() == c.size(), "%zu decisions for %zu agents", t.agents.size(), c.size());
  for (std::size_t i = 0; i < c.size(); ++i) {
    const fleet::Vec2& u = t.agents[i].u;
    const double alpha = c.spec(i).max_accel;
    FUZZ_CHECK(fleet::is_finite(u), "agent %zu: acceleration (%g, %g) is not finite", i, u.x(), u.y());
    FUZZ_CHECK(u.norm() <= alpha * (1.0 + 1e-6), "agent %zu: |u| = %g above alpha %g", i, u.norm(), alpha);
    if (obstacle[i]) FUZZ_CHECK(u.isZero(0.0), "obstacle %zu commanded (%g, %g)", i, u.x(), u.y());
  }
  // The controller replaces a method's non-finite command by braking; on plain numbers
  // (every coordinate within 1e6, every limit below 1e6) that would hide a method's bug.
  bool plain = true;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const fleet::AgentSpec& a = c.spec(i);
    plain = plain && s[i].position.cwiseAbs().maxCoeff() <= 1e6 && s[i].velocity.cwiseAbs().maxCoeff() <= 1e6 &&
            a.radius < 1e6 && a.max_accel < 1e6 && a.max_speed < 1e6;
  }
  FUZZ_CHECK(!plain || t.stats.non_finite_commands == 0, "%d non-finite commands on plain inputs",
             t.stats.non_finite_commands);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fleet::fuzz::ByteReader in(data, size);
  const std::uint8_t setup = in.byte();
  const fleet::ControllerKind kinds[] = {fleet::ControllerKind::Sbc, fleet::ControllerKind::Spgp,
                                         fleet::ControllerKind::Orca, fleet::ControllerKind::NhTtc};
  fleet::ControllerParams params;
  params.planner_time_limit = 0.01;  // executions per second over plan quality
  params.pseudo_goal_timeout = 1.0;
  params.deadlock.hold_time = 0.2;   // SPGP's perturbations within a short input
  fleet::FleetControllerOptions options;
  options.controller = kinds[setup % 4];
  // Bit 3 turns SPGP into the variant that gives way (the older inputs all have it clear).
  if (options.controller == fleet::ControllerKind::Spgp && (setup & 8)) options.controller = fleet::ControllerKind::SpgpYield;
  fleet::FleetController c(make_world(setup & 4), params, options);

  std::vector<fleet::AgentState> states;
  std::vector<bool> obstacle;
  double now = 0.0;
  int ticks = 0;
  while (!in.empty() && ticks < kMaxTicks) {
    const std::uint8_t op = in.byte();
    const std::size_t i = states.empty() ? 0 : in.byte() % states.size();
    switch (op % 8) {
      case 0:
      case 1: {  // an agent appears
        if (states.size() >= kMaxAgents) break;
        fleet::AgentSpec a;
        a.id = "a" + std::to_string(states.size());
        a.start = {in.coordinate(4.0), in.coordinate(3.0)};
        a.goal = {in.coordinate(4.0), in.coordinate(3.0)};
        a.radius = positive(in, 0.05, 0.6);
        a.max_accel = positive(in, 0.1, 3.0);
        a.max_speed = positive(in, 0.1, 2.0);
        std::string error;
        c.add_agent(a, op & 1, &error);
        states.push_back({a.start, fleet::Vec2::Zero()});
        obstacle.push_back(false);
        break;
      }
      case 2:  // a state from nowhere
        if (states.empty()) break;
        states[i] = {{in.coordinate(5.0), in.coordinate(4.0)}, {in.coordinate(1.0), in.coordinate(1.0)}};
        break;
      case 3:  // a small move, as measurement noise would make
        if (states.empty()) break;
        states[i].position += fleet::Vec2(in.in(-0.1, 0.1), in.in(-0.1, 0.1));
        states[i].velocity += fleet::Vec2(in.in(-0.2, 0.2), in.in(-0.2, 0.2));
        break;
      case 4: {  // a goal request
        if (states.empty()) break;
        std::string error;
        c.set_goal(i, states[i].position, {in.coordinate(4.0), in.coordinate(3.0)}, &error);
        break;
      }
      case 5:  // vanishes (stale: an obstacle), or comes back
        if (states.empty()) break;
        obstacle[i] = in.byte() & 1;
        c.set_obstacle(i, obstacle[i], op & 8);
        break;
      case 6:
        if (states.empty()) break;
        if (op & 8)
          c.set_obstacle_reach(i, in.in(0.0, 3.0));
        else
          c.set_command_delay(i, in.in(0.0, 0.5));
        break;
      case 7: {
        now += params.dt * (op & 8 ? 40.0 : 1.0);  // sometimes a long gap (timeouts)
        const fleet::FleetTick& t = c.tick(now, states);
        check_tick(c, t, states, obstacle);
        ++ticks;
        for (std::size_t k = 0; k < states.size(); ++k)
          if (!obstacle[k]) states[k] = fleet::integrate(states[k], t.agents[k].u, params.dt);
        break;
      }
    }
  }
  check_tick(c, c.tick(now + params.dt, states), states, obstacle);
  return 0;
}
