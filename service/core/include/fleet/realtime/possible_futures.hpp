#pragma once
// What the coordinator knows of one real-time robot: the plan its newest state says it
// follows, and the plans sent since that it may still take (each only at its anchor,
// from the state it was computed for). From those it knows every way the robot can
// move from now on: one Future per plan it may be on, each ending at rest
// (committed_future.hpp; docs/math.md, "Real time: committed futures").
// Ticks are the coordinator's; world frame, SI units.
#include <cstdint>
#include <vector>

#include "fleet/realtime/committed_future.hpp"

namespace fleet {

class PossibleFutures {
 public:
  PossibleFutures() = default;
  PossibleFutures(RobotLimits limits, double radius) : limits_(limits), radius_(radius) {}

  /// The robot's newest report: at tick `tick` it was in `state`, and `plan` drove the
  /// step that ended there (it keeps driving unless a pending plan is taken). Plans sent
  /// before `tick` are settled by it; the rest are kept while the robot can still reach
  /// the state each was computed for.
  /// `numbering`: of the report's ticks; pending plans of another numbering are settled
  /// (the robot takes only plans of the numbering it is in, which only grows).
  void confirm(std::uint64_t tick, const AgentState& state, const Plan& plan, std::uint32_t numbering = 0);
  /// A plan sent to the robot, computed for it being in `expected` at the plan's anchor,
  /// in the numbering `numbering` of its ticks.
  void add(const Plan& plan, const AgentState& expected, std::uint32_t numbering = 0);

  bool known() const { return known_; }
  std::uint64_t report_tick() const { return tick_; }
  const AgentState& reported_state() const { return state_; }
  const Plan& reported_plan() const { return plan_; }
  std::size_t pending() const { return pending_.size(); }

  /// Its state at tick t (>= report_tick()) if it takes every pending plan it can: the
  /// newest one anchored at each step whose state it is in.
  AgentState predict(std::uint64_t t) const;
  /// Every way it may move: the reported plan's future from the report on, and the
  /// future of each pending plan from its anchor on.
  const std::vector<Future>& futures() const { return futures_; }
  /// The farthest any future takes it from `centre` at tick `from` or later, m.
  double reach(const Vec2& centre, std::uint64_t from) const;

 private:
  struct Sent {
    Plan plan;
    AgentState expected;
    std::uint32_t numbering = 0;
  };
  void rebuild();

  RobotLimits limits_;
  double radius_ = 0.2;
  bool known_ = false;
  std::uint64_t tick_ = 0;
  AgentState state_;
  Plan plan_;
  std::vector<Sent> pending_;  ///< anchors >= tick_, in the order sent
  std::vector<Future> futures_;
};

}  // namespace fleet
