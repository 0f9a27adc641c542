#pragma once
// The interface every collision-avoidance method implements (SBC safety filter,
// ORCA, NH-TTC), so that all run on identical scenarios, seeds and metrics.
// SPGP is SBC plus pseudo-goal perturbation, layered on top by the simulator.
#include <vector>

#include "fleet/barrier/barrier_constraints.hpp"
#include "fleet/sim/run_record.hpp"

namespace fleet {

struct AvoidanceOutput {
  std::vector<Vec2> u;         ///< accelerations to apply, m/s^2, within alpha, never NaN
  std::vector<bool> fallback;  ///< true where a safe braking fallback was used
  TickStats stats;
  /// True where no answer was found within the tick's time budget (the safety filter
  /// with SafetyFilterParams::time_budget_s; u is then the braking fallback). Empty or
  /// all false for methods without a budget.
  std::vector<bool> deferred;
};

class CollisionAvoidance {
 public:
  virtual ~CollisionAvoidance() = default;

  /// One control tick. agents[i]: state and limits; u_hat[i]: nominal acceleration
  /// (m/s^2, within alpha); v_pref[i]: preferred velocity (m/s, within v_max).
  /// Writes into `out`, reusing its storage.
  virtual void compute(const std::vector<BarrierAgent>& agents, const std::vector<Vec2>& u_hat,
                       const std::vector<Vec2>& v_pref, AvoidanceOutput& out) = 0;

  /// The same into a fresh output.
  AvoidanceOutput compute(const std::vector<BarrierAgent>& agents, const std::vector<Vec2>& u_hat,
                          const std::vector<Vec2>& v_pref) {
    AvoidanceOutput out;
    compute(agents, u_hat, v_pref, out);
    return out;
  }
};

}  // namespace fleet
