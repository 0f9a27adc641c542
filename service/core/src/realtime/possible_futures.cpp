#include "fleet/realtime/possible_futures.hpp"

#include <algorithm>

namespace fleet {

void PossibleFutures::confirm(std::uint64_t tick, const AgentState& state, const Plan& plan, std::uint32_t numbering) {
  known_ = true;
  tick_ = tick;
  state_ = state;
  plan_ = plan;
  // A plan anchored before the report was taken (the report's plan says so) or not.
  pending_.erase(std::remove_if(pending_.begin(), pending_.end(),
                                [&](const Sent& s) { return s.plan.anchor < tick || s.numbering != numbering; }),
                 pending_.end());
  rebuild();
}

void PossibleFutures::add(const Plan& plan, const AgentState& expected, std::uint32_t numbering) {
  pending_.push_back({plan, expected, numbering});
  futures_.emplace_back(plan.anchor, expected, plan, limits_, radius_);
}

void PossibleFutures::rebuild() {
  futures_.clear();
  futures_.emplace_back(tick_, state_, plan_, limits_, radius_);
  // In anchor order, a pending plan stays possible while some possible future puts the
  // robot in the state it was computed for, at its anchor.
  std::stable_sort(pending_.begin(), pending_.end(),
                   [](const Sent& a, const Sent& b) { return a.plan.anchor < b.plan.anchor; });
  std::vector<Sent> kept;
  for (const Sent& s : pending_) {
    const bool reachable = std::any_of(futures_.begin(), futures_.end(), [&](const Future& f) {
      return f.start() <= s.plan.anchor && same_state(f.at(s.plan.anchor), s.expected);
    });
    if (!reachable) continue;
    kept.push_back(s);
    futures_.emplace_back(s.plan.anchor, s.expected, s.plan, limits_, radius_);
  }
  pending_.swap(kept);
}

AgentState PossibleFutures::predict(std::uint64_t t) const {
  AgentState x = state_;
  Plan current = plan_;
  for (std::uint64_t s = tick_; s < t; ++s) {
    const Sent* best = nullptr;
    for (const Sent& p : pending_)
      if (p.plan.anchor == s && same_state(x, p.expected) && (!best || p.plan.id > best->plan.id)) best = &p;
    if (best) current = best->plan;
    x = integrate(x, plan_acceleration(current, s, x.velocity, limits_), limits_.dt);
  }
  return x;
}

double PossibleFutures::reach(const Vec2& centre, std::uint64_t from) const {
  double far = 0.0;
  for (const Future& f : futures_)
    for (std::uint64_t t = std::max(from, f.start()); t <= f.rest(); ++t)
      far = std::max(far, (f.at(t).position - centre).norm());
  return far;
}

}  // namespace fleet
