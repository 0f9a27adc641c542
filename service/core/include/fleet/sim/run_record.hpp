#pragma once
// Everything a simulation run produced, tick by tick: the input of the metrics,
// the CSV/SVG writers and the determinism tests. World frame, SI units.
#include <cstdint>
#include <string>
#include <vector>

#include "fleet/geometry/vec2.hpp"
#include "fleet/sim/agent_mode.hpp"

namespace fleet {

struct PseudoGoalEvent {
  double time = 0.0;         ///< s, when the deadlock was declared
  Vec2 from{0.0, 0.0};       ///< agent position then, m
  Vec2 pseudo_goal{0.0, 0.0};
};

struct AgentTrack {
  std::string id;
  // One entry per tick k = 0..K: state at time k*dt (entry K is the final state).
  std::vector<Vec2> position;  ///< m
  std::vector<Vec2> velocity;  ///< m/s
  // One entry per control tick k = 0..K-1: what was applied over [k dt, (k+1) dt).
  std::vector<Vec2> control;   ///< actual u_i, m/s^2
  std::vector<Vec2> nominal;   ///< u_hat_i, m/s^2
  std::vector<AgentMode> mode;
  std::vector<PseudoGoalEvent> pseudo_goals;
  double arrival_time = -1.0;  ///< s; first time at the goal for good, -1 if never
  Vec2 goal{0.0, 0.0};
  double radius = 0.0;
};

struct TickStats {
  // The safety filter's QP, per tick (docs/math.md): a "component" is a set of agents
  // coupled by pair rows that holds a violated row and so needs a solve.
  int qp_solves = 0;          ///< components solved, by either path
  int fast_solves = 0;        ///< components whose fast-path answer was certified
  int fast_rejected = 0;      ///< fast-path answers that failed the certificate (then Ipopt)
  int fast_refined = 0;       ///< of fast_solves: certified after refinement in extended precision
  int fast_infeasible = 0;    ///< components the fast path proved infeasible (they brake)
  int ipopt_components = 0;   ///< components solved by Ipopt (forced, too large, or rejected)
  int ipopt_calls = 0;        ///< Ipopt solves (a tick's Ipopt components share one)
  int agents_in_qp = 0;       ///< agents in the solved components
  int largest_component = 0;  ///< agents in the largest solved component
  int rows = 0;               ///< barrier rows (or ORCA half-planes, NH-TTC terms) built
  double filter_wall_s = 0.0; ///< wall-clock time of the collision-avoidance step, s
  double filter_cpu_s = 0.0;  ///< CPU time of the calling thread in that step, s
  int fallbacks = 0;          ///< agents given the braking fallback
  /// Components neither path solved given an iterate (the fast path's or Ipopt's) that
  /// meets every row within the certificate's tolerance, instead of braking
  /// (SafetyFilter::fall_back).
  int feasible_fallbacks = 0;
  /// Components neither path solved nor left a feasible iterate, given the iterate (the
  /// fast path's or Ipopt's) that violates their rows least, because braking violated
  /// them more (SafetyFilter::fall_back).
  int least_violation_fallbacks = 0;
  /// Components left unsolved when the tick's time budget ran out (real time only:
  /// SafetyFilterParams::time_budget_s); their agents keep the plans they have.
  int qp_deferred = 0;
  int agents_deferred = 0;    ///< agents in them
  double ipopt_wall_s = 0.0;  ///< wall-clock time of this tick's Ipopt calls, s
  /// Of those: commands the avoidance method returned non-finite (its arithmetic
  /// overflowed on states at the far end of the doubles), replaced by braking.
  int non_finite_commands = 0;
};

struct RunRecord {
  std::string scenario;
  std::string controller;  ///< "sbc", "spgp", "orca" or "nhttc"
  std::string qp_solver;   ///< "auto" or "ipopt" for sbc and spgp, else empty
  std::uint64_t seed = 0;
  double dt = 0.0;
  int ticks = 0;           ///< control ticks executed (K)
  bool timed_out = false;  ///< stopped by the time limit before every agent arrived
  std::vector<AgentTrack> agents;
  std::vector<TickStats> stats;  ///< one per tick
  int deadlocks_detected = 0;
};

}  // namespace fleet
