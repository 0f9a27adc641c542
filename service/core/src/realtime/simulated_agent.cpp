#include "fleet/realtime/simulated_agent.hpp"

#include <algorithm>

namespace fleet {

SimulatedAgent::SimulatedAgent(const AgentState& start, double max_accel, double max_speed, double dt)
    : state_(start), max_accel_(max_accel), max_speed_(max_speed), dt_(dt) {}

SimulatedAgent::Receipt SimulatedAgent::receive(const Vec2& u, std::uint64_t state_tick, std::uint64_t valid_through) {
  if (!is_finite(u) || u.norm() > max_accel_ * (1.0 + 1e-6) || state_tick > tick_ || valid_through < state_tick)
    return Receipt::Invalid;
  if (held_ && state_tick < state_tick_) return Receipt::Older;
  held_ = true;
  u_ = u;
  state_tick_ = state_tick;
  valid_through_ = valid_through;
  return Receipt::Taken;
}

void SimulatedAgent::answered(std::uint64_t state_tick, std::uint64_t k) {
  const auto offset = static_cast<std::int64_t>(k - state_tick);  // two's complement: signed difference
  if (!aligned_) {
    aligned_ = true;
    align(state_tick, k);
    return;
  }
  if (offset == 0) {
    same_offset_ = 0;
    return;
  }
  same_offset_ = offset == offset_ ? same_offset_ + 1 : 1;
  offset_ = offset;
  if (same_offset_ >= kRealignAfter) {
    align(state_tick, k);
    same_offset_ = 0;
  }
}

void SimulatedAgent::align(std::uint64_t state_tick, std::uint64_t k) {
  if (k == state_tick || state_tick > tick_) return;
  // Unsigned arithmetic wraps consistently: every tick moves by the same k - state_tick.
  const std::uint64_t shift = k - state_tick;
  if (k < state_tick && state_tick - k > std::min(tick_, held_ ? state_tick_ : tick_)) return;  // would go below 0
  tick_ += shift;
  state_tick_ += shift;
  valid_through_ += shift;
}

std::uint32_t SimulatedAgent::step() {
  if (held_ && state_tick_ <= tick_ && tick_ <= valid_through_) {
    const auto lag = static_cast<std::uint32_t>(tick_ - state_tick_);
    step_with(u_);
    return lag;
  }
  step_braking();
  return kNoCommandLag;
}

void SimulatedAgent::step_with(const Vec2& u) {
  state_ = integrate(state_, within_limits(state_.velocity, u, max_accel_, max_speed_, dt_), dt_);
  ++tick_;
}

void SimulatedAgent::step_braking() { step_with(braking_acceleration(state_.velocity, max_accel_, dt_)); }

}  // namespace fleet
