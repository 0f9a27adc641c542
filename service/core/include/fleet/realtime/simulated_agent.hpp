#pragma once
// A simulated robot's side of the fleet protocol, without DDS (fleet_agent,
// fleet_agent_swarm and fleet_chaos wrap it). It integrates its double integrator
// exactly, one control step per sample, always within its own limits (within_limits).
//
// Real time, it follows one plan at a time (committed_future.hpp): an acceleration
// through the plan's last step, then braking to rest. It takes a commanded plan only
// at the plan's anchor step and only when its own state there is the one the plan was
// computed for, so what it does is always one of the futures the coordinator checked;
// and, knowing the walls, it refuses a plan whose future would bring it nearer to a
// wall than its current one (its own safety layer, whatever the coordinator sent).
// Lockstep, it applies the command of each step as it comes. World frame, SI units.
#include <cstdint>
#include <vector>

#include "fleet/dynamics/double_integrator.hpp"
#include "fleet/geometry/wall_map.hpp"
#include "fleet/realtime/command_validity.hpp"
#include "fleet/realtime/committed_future.hpp"

namespace fleet {

/// A plan as commanded: the plan, and the state the robot must be in at its anchor.
struct PlanCommand {
  Plan plan;
  AgentState expected;
  std::uint64_t state_tick = 0;  ///< the state it answers (its wait locks the sampling phase)
  /// s from that state's arrival at the coordinator to T_k of the plan's tick k: whole
  /// periods of it say the state belonged to an earlier tick than k (alignment).
  double state_wait = 0.0;
  /// The numbering of the robot's ticks it was computed in (numbering()): a plan of
  /// another numbering is not taken, since its anchor tick means another step.
  std::uint32_t numbering = 0;
  /// The term of the daemon that sent it: a robot takes no plan of a term lower than the
  /// highest it has received (a daemon that was replaced and came back: docs/math.md,
  /// "Standby").
  std::uint32_t term = 0;
};

class SimulatedAgent {
 public:
  SimulatedAgent(const AgentState& start, double max_accel, double max_speed, double dt);
  /// A robot whose tick numbers are the coordinator's already (a process carrying on a
  /// robot that was running): no first alignment.
  void set_aligned() { aligned_ = true; }
  /// ... and the plan it was driving (its own controller held it while no process ran).
  void keep_plan(const Plan& p) { plan_ = p; }
  /// The walls it keeps away from on its own (none: no local check), and its radius, m.
  void set_walls(const WallMap* walls, double radius) {
    walls_ = walls;
    radius_ = radius;
  }

  enum class Receipt { Taken, Invalid, Late, Fenced };
  /// Real time: a plan to take at its anchor (its id is the coordinator's tick, which the
  /// robot aligns its numbering to first: answered()). Non-finite ones, ones beyond alpha
  /// and ones whose last step is before their anchor are Invalid; ones whose anchor has
  /// passed are Late; ones of a term lower than the highest received are Fenced. All are
  /// dropped. A plan of a higher term drops the buffered plans of lower ones.
  Receipt receive(const PlanCommand& c);

  /// Real time: step tick() -> tick() + 1 under the current plan, after taking the plan
  /// anchored here if it was computed for this very state (and keeps off the walls).
  /// Returns the lag of what drove the step (tick() - the plan's anchor before it), or
  /// kNoCommandLag when the plan had run out and the robot braked.
  std::uint32_t step();
  /// Lockstep: step with `u`, the command of this very step (within the limits).
  void step_with(const Vec2& u);
  /// Step braking to rest (lockstep's watchdog: the coordinator is gone).
  void step_braking();
  /// A restarted coordinator may be ahead: continue from its tick.
  void set_tick(std::uint64_t tick) { tick_ = tick; }
  /// Real time: the coordinator answered this robot's state `state_tick` at its own tick
  /// `k`. The robot's steps carry the coordinator's tick numbers (plans are anchored in
  /// them, and recordings of all robots line up by tick): the first answer aligns them.
  /// Later only an offset k - state_tick of more than kRealignBeyond ticks that stays
  /// the same over kRealignAfter answers in a row does (a process suspended for longer
  /// than it catches up, a coordinator with another numbering), and only at rest with no
  /// plan left to drive: moving, a renumbering would move the robot in time; a smaller
  /// offset is how late its states come, not another numbering.
  void answered(std::uint64_t state_tick, std::uint64_t k);
  static constexpr std::int64_t kRealignBeyond = 8;
  /// The coordinator tick a state answered by tick k belonged to: k, less the whole
  /// periods it waited there before T_k.
  std::uint64_t tick_of_state(std::uint64_t k, double state_wait) const;
  static constexpr int kRealignAfter = 3;
  /// Moves every tick (the plan's and the buffered ones' with them) by k - state_tick.
  void align(std::uint64_t state_tick, std::uint64_t k);

  const AgentState& state() const { return state_; }
  std::uint64_t tick() const { return tick_; }
  /// The plan it follows (the one that drove its last step).
  const Plan& plan() const { return plan_; }
  /// The newest plan it has received, and its tick when that one arrived.
  std::uint64_t heard_tick() const { return heard_tick_; }
  std::uint64_t heard_at() const { return heard_at_; }
  /// How many times its tick numbers changed (its states say which numbering they are in).
  std::uint32_t numbering() const { return numbering_; }
  /// Plans refused by its own wall check.
  std::uint64_t refused() const { return refused_; }
  /// Plans received but not taken: late, or computed for another state.
  std::uint64_t missed() const { return missed_; }
  /// The highest term of the plans received, and how many plans of lower terms came since.
  std::uint32_t term() const { return term_; }
  std::uint64_t fenced() const { return fenced_; }
  /// Lockstep: whether a command of `term` may be applied (it raises the highest term).
  bool admit_term(std::uint32_t term);
  bool at_rest() const { return state_.velocity.isZero() || state_.velocity.norm() <= 1e-9; }

 private:
  bool clear_of_walls(const Plan& p) const;

  AgentState state_;
  RobotLimits limits_;
  std::uint64_t tick_ = 0;
  Plan plan_;
  std::vector<PlanCommand> buffered_;  ///< anchors >= tick_
  std::uint64_t heard_tick_ = 0, heard_at_ = 0, refused_ = 0, missed_ = 0, fenced_ = 0;
  std::uint32_t term_ = 0;
  const WallMap* walls_ = nullptr;
  double radius_ = 0.0;
  bool aligned_ = false;
  std::uint32_t numbering_ = 0;
  std::int64_t offset_ = 0;  ///< k - state_tick of the last answers
  int same_offset_ = 0;      ///< how many in a row
};

}  // namespace fleet
