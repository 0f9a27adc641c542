#pragma once
// The fast exact path for the safety-filter QP (qp_problem.hpp): projected Newton
// on the dual of the linear rows, with the norm discs kept in the inner problem.
// For multipliers lambda >= 0 the Lagrangian's minimiser over the discs is an exact
// projection, u_i(lambda) = P_{|u| <= alpha_i}(u_hat_i - (A^T lambda)_i), and the
// dual's gradient is the row slack s(lambda) = b - A u(lambda); the method solves
// the bound-constrained dual (Bertsekas 1982) and returns u(lambda). Derivation,
// convergence and the certificate that decides whether the answer is used:
// docs/math.md. Allocation-free once its buffers have grown to a problem's size, except
// for the sparse Newton systems of large components (Eigen allocates their factors).
#include <Eigen/SparseCholesky>
#include <vector>

#include "fleet/qp/kkt_certificate.hpp"
#include "fleet/qp/qp_problem.hpp"
#include "fleet/qp/solve_deadline.hpp"

namespace fleet {

struct DualNewtonOptions {
  int max_iterations = 200;
  double tolerance = 1e-14;      ///< projected dual gradient: |s_r| (or violation) / (1 + |b_r|)
  double armijo = 1e-4;          ///< sufficient-decrease fraction of the line search
  int max_backtracks = 50;
  double ridge = 1e-12;          ///< relative ridge on the Newton matrix (dependent rows)
  /// Adds this x the largest scaled projected-gradient entry to the diagonal of the
  /// sparse Newton systems (a Levenberg-Marquardt term: it vanishes at the solution).
  double residual_regularisation = 0.1;
  double bound_band = 1e-3;      ///< Bertsekas' epsilon: multipliers this small may be held at 0
  double max_multiplier = 1e8;   ///< beyond it the rows are taken to be infeasible
  /// Stalled: the projected gradient is below stall_floor but has not halved for
  /// stall_iterations iterations. Large multipliers (a compressed ring's hoop tension)
  /// put the rounding of the slacks above `tolerance`; such a dual is as solved as
  /// double allows, and the certificate (refined in extended precision) decides.
  double stall_floor = 1e-12;
  int stall_iterations = 10;
  /// Newton systems over more free rows are factorised sparse (AMD-ordered Cholesky);
  /// smaller ones dense. Not tuned: below it the crowds of fleet_bench_filter never
  /// reach the sparse path, above it the dense cubic cost dominates.
  int dense_rows = 96;
};

/// Converged: the dual stopped (the answer still needs check_kkt). Stalled: it stopped
/// at its rounding floor, short of the tolerance (DualNewtonOptions::stall_floor; the
/// answer needs check_kkt as well). Infeasible: the rows cannot all hold within the
/// discs, certified (infeasibility_certificate). The others certify nothing. OutOfTime: the deadline passed before the dual stopped; lambda holds
/// the progress so far (a warm start for the next tick's solve).
enum class DualNewtonStatus {
  Converged,
  Stalled,
  Infeasible,
  IterationLimit,
  LineSearchFailed,
  Unbounded,
  Singular,
  Invalid,
  OutOfTime
};
const char* to_string(DualNewtonStatus s);

class DualNewtonQpSolver {
 public:
  explicit DualNewtonQpSolver(DualNewtonOptions options = {});

  /// Solves `p`. `lambda` holds a warm start when its size equals the number of
  /// rows (negative entries count as 0), else the solve starts from 0; on return it
  /// holds the multipliers and `u` the minimiser u(lambda). Converged only says the
  /// dual stopped; whether u is the optimum is for check_kkt (kkt_certificate.hpp).
  /// Invalid (u empty) for mismatched sizes, indices out of range or non-finite data.
  /// `deadline` is read before each Newton iteration (none by default).
  DualNewtonStatus solve(const QpProblem& p, std::vector<Vec2>& u, std::vector<double>& lambda,
                         const SolveDeadline& deadline = {});
  int iterations() const { return iterations_; }
  /// Newton systems factorised by the last solve (iterations plus re-solves).
  int factorisations() const { return factorisations_; }

  /// Iterative refinement of a converged solve in extended precision: the slacks of
  /// u(lambda) are evaluated in long double and corrected by Newton steps on the rows
  /// with lambda_r > 0 (the matrix in double: each step gains its accuracy again), so
  /// that active rows hold to long double's rounding instead of double's. Writes the
  /// refined multipliers and u(lambda) in long double; false when a step fails. Call
  /// after solve() on the same problem, with the lambda it returned.
  bool refine(const QpProblem& p, const std::vector<double>& lambda, std::vector<Vec2x>& u,
              std::vector<long double>& lambda_x, int steps = 2);

  /// For lambda >= 0: -lambda^T b - sum_i alpha_i |(A^T lambda)_i|, the minimum of
  /// lambda^T (A u - b) over the discs, for lambda scaled to max_r lambda_r = 1. Positive
  /// means no u in the discs meets every row (docs/math.md, "Infeasibility").
  static double infeasibility_certificate(const QpProblem& p, const std::vector<double>& lambda);

 private:
  struct Incidence {
    std::int32_t row;
    bool second;  ///< the row's j side
  };
  struct Progress {
    double worst = 0.0;    ///< largest projected-gradient entry over 1 + |b_r|
    double band = 0.0;     ///< |lambda - [lambda - s]_+|_inf (Bertsekas' epsilon)
    double largest = 0.0;  ///< largest multiplier
  };
  static Progress projected_gradient(const QpProblem& p, const std::vector<double>& lambda,
                                     const std::vector<double>& slack);
  double evaluate(const QpProblem& p, const std::vector<double>& lambda, std::vector<Vec2>& u,
                  std::vector<double>& slack);
  void build_incidence(const QpProblem& p);
  void order_rows(const QpProblem& p);
  /// u(lambda) and the slacks in long double; also sets the projection state (w_, e_,
  /// scale_, projected_) in double for the Newton matrix, and slack_ rounded.
  void evaluate_extended(const QpProblem& p, const std::vector<long double>& lambda, std::vector<Vec2x>& u,
                         std::vector<long double>& slack);
  bool newton_direction(const QpProblem& p);
  bool resolve_without_clipped(const QpProblem& p, const std::vector<double>& lambda, double& resolved_phi);
  bool dense_direction(const QpProblem& p);
  bool sparse_direction(const QpProblem& p);
  /// Calls f(pa, pb, value) for each entry of A_F J A_F^T with pb >= pa (positions in free_).
  template <class F>
  void for_each_hessian_entry(const QpProblem& p, F&& f) const;

  DualNewtonOptions o_;
  int iterations_ = 0;
  int factorisations_ = 0;
  double regularisation_ = 0.0;
  // Per agent: w = u_hat - A^T lambda and the Jacobian of the disc projection at w,
  // kept as scale * (I - e e^T * projected): inside the disc I, outside it
  // (alpha/|w|)(I - e e^T) with e = w/|w|.
  std::vector<Vec2> w_, e_;
  std::vector<double> scale_;
  std::vector<char> projected_;
  std::vector<double> slack_, trial_lambda_, trial_slack_, direction_;
  std::vector<Vec2> trial_u_;
  std::vector<long double> slack_x_;
  std::vector<double> resolved_lambda_, resolved_slack_, saved_direction_;
  std::vector<Vec2> resolved_u_;
  std::vector<std::int32_t> saved_free_, saved_position_;
  std::vector<std::int32_t> free_, position_;  ///< free rows; row -> position in free_ or -1
  std::vector<std::int32_t> agent_start_;
  std::vector<Incidence> incidence_;           ///< rows touching each agent (CSR)
  std::vector<double> hessian_, rhs_;          ///< the free rows' Newton system, dense
  // The sparse system: within a solve its pattern depends only on the free rows, so
  // the symbolic analysis (ordering, elimination tree) is redone only when they change.
  // The upper triangle, with Eigen::Index indices and NaturalOrdering<Eigen::Index>:
  // Eigen 3.4's SimplicialLLT then factorises the matrix in place; with a lower
  // triangle, or int indices (its test for "no ordering" is NaturalOrdering<Index>),
  // it copied the matrix once per analysis and once per factorisation (9% of a
  // 200-agent crowd's solve under perf).
  using SparseSystem = Eigen::SparseMatrix<double, Eigen::ColMajor, Eigen::Index>;
  std::vector<Eigen::Triplet<double>> triplets_;
  Eigen::SparseMatrix<double> row_graph_;  ///< order_rows' adjacency of rows
  SparseSystem sparse_hessian_;
  Eigen::SimplicialLLT<SparseSystem, Eigen::Upper, Eigen::NaturalOrdering<Eigen::Index>> sparse_llt_;
  std::vector<double> diagonal_;
  std::vector<std::int32_t> order_;  ///< rows in the order free rows are numbered (order_rows)
  std::vector<std::int32_t> analysed_free_;
  bool analysed_ = false;
};

}  // namespace fleet
