#include "fleet/realtime/simulated_agent.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace fleet {

namespace {
/// Plans held for later anchors at most (a coordinator anchors a few steps ahead).
constexpr std::size_t kMaxBuffered = 16;
}  // namespace

SimulatedAgent::SimulatedAgent(const AgentState& start, double max_accel, double max_speed, double dt)
    : state_(start), limits_{max_accel, max_speed, dt}, plan_(Plan::none()) {}

SimulatedAgent::Receipt SimulatedAgent::receive(const PlanCommand& c) {
  const Plan& p = c.plan;
  if (!is_finite(p.u) || p.u.norm() > limits_.max_accel * (1.0 + 1e-6) || p.last < p.anchor ||
      !is_finite(c.expected.position) || !is_finite(c.expected.velocity))
    return Receipt::Invalid;
  if (!admit_term(c.term)) return Receipt::Fenced;
  // The plan's ticks are the coordinator's: align first. Only by an answer to a state of
  // the numbering it is in: an answer to an older state, sent before the coordinator
  // heard of our renumbering, would shift us a second time by the same offset.
  if (c.numbering == numbering_) answered(c.state_tick, tick_of_state(p.id, c.state_wait));
  heard_tick_ = std::max(heard_tick_, p.id);
  heard_at_ = tick_;
  // Its step has been taken already, or it was computed in another numbering of our
  // ticks (before we renumbered, perhaps because of this very plan): its anchor tick
  // is another step now, which the coordinator may have settled as not taken.
  if (p.anchor < tick_ || c.numbering != numbering_) {
    ++missed_;
    return Receipt::Late;
  }
  buffered_.push_back(c);
  if (buffered_.size() > kMaxBuffered) {
    const auto oldest = std::min_element(buffered_.begin(), buffered_.end(), [](const PlanCommand& a, const PlanCommand& b) {
      return a.plan.id < b.plan.id;
    });
    buffered_.erase(oldest);
  }
  return Receipt::Taken;
}

bool SimulatedAgent::admit_term(std::uint32_t term) {
  if (term < term_) {
    ++fenced_;
    return false;
  }
  if (term > term_) {  // a new commander: its predecessor's plans are not taken any more
    term_ = term;
    buffered_.erase(std::remove_if(buffered_.begin(), buffered_.end(),
                                   [&](const PlanCommand& b) { return b.term < term_; }),
                    buffered_.end());
  }
  return true;
}

bool SimulatedAgent::clear_of_walls(const Plan& p) const {
  if (!walls_) return true;
  const double dt = limits_.dt;
  const double next = least_wall_gap(Future(tick_, state_, p, limits_, radius_), *walls_, dt);
  // Already touching one: no nearer than the current plan goes (as the coordinator checks).
  return next >= 0.0 || no_deeper(next, least_wall_gap(Future(tick_, state_, plan_, limits_, radius_), *walls_, dt), dt);
}

std::uint32_t SimulatedAgent::step() {
  const std::uint64_t t = tick_;
  const PlanCommand* best = nullptr;
  for (const PlanCommand& c : buffered_)
    if (c.plan.anchor == t && same_state(state_, c.expected) && (!best || c.plan.id > best->plan.id)) best = &c;
  if (best) {
    if (clear_of_walls(best->plan))
      plan_ = best->plan;
    else
      ++refused_;
  }
  for (const PlanCommand& c : buffered_)
    if (c.plan.anchor == t && &c != best) ++missed_;
  buffered_.erase(std::remove_if(buffered_.begin(), buffered_.end(), [&](const PlanCommand& c) { return c.plan.anchor <= t; }),
                  buffered_.end());
  const std::uint32_t lag = plan_.drives(t) ? static_cast<std::uint32_t>(t - plan_.anchor) : kNoCommandLag;
  state_ = integrate(state_, plan_acceleration(plan_, t, state_.velocity, limits_), limits_.dt);
  ++tick_;
  return lag;
}

std::uint64_t SimulatedAgent::tick_of_state(std::uint64_t k, double state_wait) const {
  if (!(state_wait > 0.0) || !(limits_.dt > 0.0)) return k;
  const double periods = std::floor(state_wait / limits_.dt);
  return periods >= static_cast<double>(k) ? 0 : k - static_cast<std::uint64_t>(periods);
}

void SimulatedAgent::answered(std::uint64_t state_tick, std::uint64_t k) {
  const auto offset = static_cast<std::int64_t>(k - state_tick);  // two's complement: signed difference
  if (!aligned_) {
    aligned_ = true;
    align(state_tick, k);
    return;
  }
  if (std::abs(offset) <= kRealignBeyond) {
    same_offset_ = 0;
    return;
  }
  same_offset_ = offset == offset_ ? same_offset_ + 1 : 1;
  offset_ = offset;
  if (same_offset_ >= kRealignAfter && at_rest() && !plan_.drives(tick_)) {
    align(state_tick, k);
    same_offset_ = 0;
  }
}

void SimulatedAgent::align(std::uint64_t state_tick, std::uint64_t k) {
  if (k == state_tick || state_tick > tick_) return;
  // Unsigned arithmetic wraps consistently: every tick moves by the same k - state_tick.
  const std::uint64_t shift = k - state_tick;
  if (k < state_tick && state_tick - k > tick_) return;  // would go below 0
  ++numbering_;
  tick_ += shift;
  heard_at_ += shift;
  // The plan it drives keeps its meaning (its steps move with the numbering); plans
  // buffered were anchored in the coordinator's numbering already.
  plan_.anchor += shift;
  plan_.last += shift;
  buffered_.erase(std::remove_if(buffered_.begin(), buffered_.end(), [&](const PlanCommand& c) { return c.plan.anchor < tick_; }),
                  buffered_.end());
}

void SimulatedAgent::step_with(const Vec2& u) {
  state_ = integrate(state_, within_limits(state_.velocity, u, limits_.max_accel, limits_.max_speed, limits_.dt),
                     limits_.dt);
  ++tick_;
}

void SimulatedAgent::step_braking() { step_with(braking_acceleration(state_.velocity, limits_.max_accel, limits_.dt)); }

}  // namespace fleet
