#pragma once
// Solves a QpProblem with Ipopt (interior point, MUMPS) through a TNLP with a
// sparse Jacobian and a diagonal Hessian. Not thread-safe: MUMPS under Ipopt
// 3.11 allows one solve at a time per process, so solve() serialises callers.
#include <limits>
#include <memory>

#include "fleet/qp/qp_problem.hpp"

namespace fleet {

struct IpoptQpOptions {
  double tolerance = 1e-12;           ///< Ipopt "tol" (looser left optima 1e-6 off; docs/math.md)
  double constraint_tolerance = 1e-10;///< Ipopt "constr_viol_tol"
  int max_iterations = 200;
  double feasibility_check = 1e-6;    ///< a result violating rows by more is a failure
};

class IpoptQpSolver {
 public:
  explicit IpoptQpSolver(IpoptQpOptions options = {});
  ~IpoptQpSolver();
  IpoptQpSolver(const IpoptQpSolver&) = delete;
  IpoptQpSolver& operator=(const IpoptQpSolver&) = delete;

  /// Never returns NaN in u: on any failure success is false and u is empty.
  /// `max_cpu_s`: Ipopt's max_cpu_time for this solve (the process's CPU time, so other
  /// busy threads cut it sooner); out_of_time says it stopped there.
  QpResult solve(const QpProblem& problem, double max_cpu_s = std::numeric_limits<double>::infinity());

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fleet
