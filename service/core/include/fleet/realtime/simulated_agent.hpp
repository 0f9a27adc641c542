#pragma once
// A simulated robot's side of the fleet protocol, without DDS (fleet_agent and
// fleet_agent_swarm wrap it). It integrates its double integrator exactly, one
// control step per sample, always within its own limits (within_limits), whatever
// it is commanded. A command answers the state of one step (state_tick) and may
// drive steps state_tick .. valid_through; for a step no held command may drive,
// the agent brakes on its own. World frame, SI units.
#include <cstdint>

#include "fleet/dynamics/double_integrator.hpp"
#include "fleet/realtime/command_validity.hpp"

namespace fleet {

class SimulatedAgent {
 public:
  SimulatedAgent(const AgentState& start, double max_accel, double max_speed, double dt);

  enum class Receipt { Taken, Invalid, Older };
  /// Non-finite commands, ones beyond alpha, and ones for a future step are Invalid;
  /// one answering an older state than the held command is Older. Both are dropped.
  Receipt receive(const Vec2& u, std::uint64_t state_tick, std::uint64_t valid_through);

  /// Real time: step tick() -> tick() + 1 with the held command if it may drive this
  /// step, else braking. Returns the command's lag (tick() - state_tick before the
  /// step), or kNoCommandLag when the agent braked.
  std::uint32_t step();
  /// Lockstep: step with `u`, the command of this very step (within the limits).
  void step_with(const Vec2& u);
  /// Step braking to rest (a watchdog: the coordinator is gone).
  void step_braking();
  /// A restarted coordinator may be ahead: continue from its tick.
  void set_tick(std::uint64_t tick) { tick_ = tick; }
  /// Real time: the coordinator answered this agent's state `state_tick` at its own
  /// tick `k`. The agent's steps carry the coordinator's tick numbers (so that
  /// recordings of all agents line up by tick): the first answer aligns them, and
  /// so does an offset k - state_tick that stays the same over kRealignAfter answers
  /// in a row (a restarted coordinator, or a phase settled just after the tick). A
  /// single state that missed its tick moves nothing: it was sampled for that tick.
  void answered(std::uint64_t state_tick, std::uint64_t k);
  static constexpr int kRealignAfter = 3;
  /// Moves every tick, the held command's with them, by k - state_tick.
  void align(std::uint64_t state_tick, std::uint64_t k);

  const AgentState& state() const { return state_; }
  std::uint64_t tick() const { return tick_; }

 private:
  AgentState state_;
  double max_accel_, max_speed_, dt_;
  std::uint64_t tick_ = 0;
  bool held_ = false;
  Vec2 u_{0.0, 0.0};
  std::uint64_t state_tick_ = 0, valid_through_ = 0;
  bool aligned_ = false;
  std::int64_t offset_ = 0;  ///< k - state_tick of the last answers
  int same_offset_ = 0;      ///< how many in a row
};

}  // namespace fleet
