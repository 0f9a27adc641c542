#pragma once
// The centralized SBC safety filter (paper eq. 11), solved per component of its
// coupling graph: when u_hat satisfies every barrier row, u = u_hat with no solve;
// otherwise each component (agents joined by pair rows) that holds a violated row
// is an independent QP. With QpSolverKind::Auto a component goes to the certified
// fast path (dual Newton, then the KKT certificate) and to Ipopt when it is larger
// than max_fast_agents or the certificate fails; a component the fast path proves
// infeasible brakes at once. With Ipopt every component goes to Ipopt.
// The Ipopt-bound components of a tick share one Ipopt call. docs/math.md.
// With a time budget (real time), components are solved smallest first and those
// the budget does not reach are deferred: no answer this tick (docs/math.md, "Time
// budget"); a fast solve the deadline cuts hands its multipliers to the next tick.
#include <array>
#include <vector>

#include "fleet/barrier/barrier_constraints.hpp"
#include "fleet/control/collision_avoidance.hpp"
#include "fleet/qp/coupling_components.hpp"
#include "fleet/qp/dual_newton_qp_solver.hpp"
#include "fleet/qp/ipopt_qp_solver.hpp"
#include "fleet/qp/kkt_certificate.hpp"
#include "fleet/qp/qp_solver_kind.hpp"
#include "fleet/qp/solve_deadline.hpp"
#include "fleet/sim/run_record.hpp"

namespace fleet {

struct SafetyFilterParams {
  BarrierParams barrier;
  QpSolverKind solver = QpSolverKind::Auto;
  /// Auto: components with more agents go to Ipopt. With the sparse Newton system the
  /// fast path is 50x cheaper than Ipopt at 1600 random agents (fleet_bench_qp,
  /// docs/performance.md); the bound is the largest size measured, not a cost limit.
  std::size_t max_fast_agents = 5000;
  DualNewtonOptions fast;
  /// The fast path's answer is used only within these (|u - u*| <= 1e-6 m/s^2).
  KktTolerances certificate{1e-9, 1e-12, 1e-6};
  /// Wall-clock seconds a tick's solves may take, from the start of filter(); 0: no
  /// budget, every component is solved however long it takes (in process, lockstep).
  double time_budget_s = 0.0;
  /// The clock the budget runs on (steady clock when null; tests count calls).
  SolveClock clock = nullptr;
};

using FilterOutput = AvoidanceOutput;

class SafetyFilter : public CollisionAvoidance {
 public:
  SafetyFilter(const WallMap& walls, SafetyFilterParams params, IpoptQpOptions qp = {});

  /// u_hat[i] is agent i's nominal acceleration (m/s^2). Writes into `out`, reusing
  /// its storage: in steady state a tick allocates nothing unless Ipopt or the sparse
  /// path of a large component runs. Call once per tick, in tick order: large
  /// components start from the multipliers their rows had on the previous call
  /// (by BarrierAgent::id; the answer is the same from any start, docs/math.md).
  void filter(const std::vector<BarrierAgent>& agents, const std::vector<Vec2>& u_hat, FilterOutput& out);
  FilterOutput filter(const std::vector<BarrierAgent>& agents, const std::vector<Vec2>& u_hat) {
    FilterOutput out;
    filter(agents, u_hat, out);
    return out;
  }

  /// Reference: every agent in one Ipopt solve, with every pair row (`all_pairs`)
  /// or with the rows within the cutoff only (the same QP, docs/math.md).
  FilterOutput filter_monolithic(const std::vector<BarrierAgent>& agents,
                                 const std::vector<Vec2>& u_hat, bool all_pairs = true);

  /// CollisionAvoidance: the SBC filter needs only the nominal accelerations.
  using CollisionAvoidance::compute;
  void compute(const std::vector<BarrierAgent>& agents, const std::vector<Vec2>& u_hat,
               const std::vector<Vec2>& /*v_pref*/, AvoidanceOutput& out) override {
    filter(agents, u_hat, out);
  }

  const SafetyFilterParams& params() const { return params_; }
  /// The rows of the last tick that can bind (barrier rows implied by the discs dropped).
  const std::vector<LinearRow>& last_rows() const { return rows_; }
  /// The coupling components of the last tick (over last_rows()).
  const CouplingComponents& last_components() const { return components_; }
  /// The QP of component c of the last tick, in its own agent indices (the inputs
  /// must be that tick's). For benchmarks and tests.
  void extract(const std::vector<BarrierAgent>& agents, const std::vector<Vec2>& u_hat,
               std::size_t c, QpProblem& qp);

 private:
  enum class FastOutcome { Certified, Infeasible, Uncertified, OutOfTime };
  void solve_components(const std::vector<BarrierAgent>& agents, const std::vector<Vec2>& u_hat, FilterOutput& out);
  void drop_implied_rows(const std::vector<BarrierAgent>& agents);
  /// The certificate of the fast path's answer in component_qp_, refined in extended
  /// precision when double's rounding alone fails it; may replace fast_u_ by the
  /// refined answer.
  bool certify(FilterOutput& out);
  /// Keeps component c's multipliers (fast_lambda_) for the next tick's warm start.
  void remember_multipliers(std::size_t c);
  double warm_multiplier(std::uint64_t key) const;
  FastOutcome solve_fast(const std::vector<BarrierAgent>& agents, const std::vector<Vec2>& u_hat, std::size_t c,
                         FilterOutput& out);
  void solve_with_ipopt(const std::vector<BarrierAgent>& agents, const std::vector<Vec2>& u_hat,
                        FilterOutput& out);
  void brake_component(const std::vector<BarrierAgent>& agents, std::size_t c, FilterOutput& out) const;
  /// For a component neither path solved: of the fast path's refused iterate, Ipopt's
  /// last iterate (`ipopt`, from `offset`; may be null) and braking, each in the agents'
  /// discs, the one that violates its rows least (scaled as the certificate's
  /// tolerance). Braking keeps no row, so it is taken only when it violates least
  /// (docs/math.md, "The QP and its decomposition").
  void fall_back(const std::vector<BarrierAgent>& agents, const std::vector<Vec2>& u_hat, std::size_t c,
                 const QpResult* ipopt, std::size_t offset, FilterOutput& out);
  /// No answer for component c this tick: braking in u, and marked deferred.
  void defer_component(const std::vector<BarrierAgent>& agents, std::size_t c, FilterOutput& out) const;
  void write_back(std::size_t c, const std::vector<Vec2>& u, std::size_t offset, FilterOutput& out) const;

  std::array<std::vector<Vec2>, 3> fallback_candidates_;  ///< fall_back's candidates: braking, fast, Ipopt
  BarrierBuilder builder_;
  SafetyFilterParams params_;
  IpoptQpSolver ipopt_;
  DualNewtonQpSolver fast_;
  CouplingComponents components_;
  std::vector<LinearRow> rows_;
  std::vector<std::uint64_t> row_keys_;     ///< BarrierBuilder::row_keys() of rows_
  /// Row multipliers by key, sorted: the last tick's (warm starts) and this tick's.
  std::vector<std::pair<std::uint64_t, double>> warm_, warm_next_;
  std::vector<char> movable_, violated_;
  std::vector<std::int32_t> local_;          ///< agent -> index in its component's problem
  std::vector<std::size_t> to_solve_;        ///< components with a violated row, in solving order
  std::vector<std::size_t> to_ipopt_;        ///< components for this tick's Ipopt call
  std::vector<std::size_t> batch_offset_;    ///< their first agent in batch_qp_
  SolveDeadline deadline_;                   ///< this tick's (none without a budget)
  QpProblem component_qp_, batch_qp_;
  std::vector<Vec2> fast_u_;
  std::vector<Vec2> refused_u_;                ///< refused fast-path iterates, one block per component
  std::vector<std::int64_t> refused_at_;       ///< component -> its block in refused_u_, or -1
  std::vector<double> fast_lambda_;
  std::vector<Vec2x> refined_u_;
  std::vector<long double> refined_lambda_;
};

}  // namespace fleet
