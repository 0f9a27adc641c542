#pragma once
// An independent optimality check of a candidate (u, lambda) for the safety-filter
// QP (qp_problem.hpp, objective taken as 1/2 sum |u_i - u_hat_i|^2): feasibility,
// stationarity with the disc multipliers that u implies, complementarity, and the
// bound they give on |u - u*| (docs/math.md, "Certificate"). Units: m/s^2 for u,
// residuals and the bound; multipliers are those of the rows as given.
#include <vector>

#include "fleet/qp/qp_problem.hpp"

namespace fleet {

struct KktTolerances {
  double row_violation = 1e-9;     ///< a row may be violated by this x (1 + |b|)
  double disc_excess = 1e-12;      ///< |u_i| may exceed alpha_i by this x (1 + alpha_i)
  double distance_bound = 1e-7;    ///< certified |u - u*| (Euclidean over all agents), m/s^2
};

struct KktReport {
  double max_violation = 0.0;      ///< largest (-slack)_+ / (1 + |b|) over rows
  double max_disc_excess = 0.0;    ///< largest (|u_i| - alpha_i)_+ / (1 + alpha_i)
  double min_multiplier = 0.0;     ///< smallest row multiplier (0 when there are no rows)
  double stationarity = 0.0;       ///< |grad of the Lagrangian| at u (Euclidean), m/s^2
  double complementarity = 0.0;    ///< sum lambda_r s_r^+ + sum mu_i (alpha_i^2 - |u_i|^2)_+ / 2
  double infeasibility = 0.0;      ///< sum lambda_r (-s_r)^+ + sum mu_i (|u_i|^2 - alpha_i^2)_+ / 2
  double distance_bound = 0.0;     ///< stationarity + sqrt(complementarity + infeasibility)
  bool finite = true;              ///< u and lambda hold no NaN or infinity

  bool certified(const KktTolerances& tol) const {
    return finite && min_multiplier >= 0.0 && max_violation <= tol.row_violation &&
           max_disc_excess <= tol.disc_excess && distance_bound <= tol.distance_bound;
  }
};

/// `lambda[r]` is the multiplier of problem.rows[r] (sizes must match); the disc
/// multipliers are recovered from u. Allocation-free after the first call of a size
/// (scratch is kept per thread).
KktReport check_kkt(const QpProblem& problem, const std::vector<Vec2>& u,
                    const std::vector<double>& lambda);

/// The same check of a candidate held in extended precision (long double: a 64-bit
/// significand on x86-64), evaluated in it. A component of hundreds of agents pressed
/// together has multipliers of order 10-100 on every row, so in double the rows'
/// rounding (1e-16 x |b| per row) alone makes c about 1e-12 and the bound 1e-6; in
/// extended precision the same candidate's c is 1e-4 of that (docs/math.md, "Certificate").
using Vec2x = Eigen::Matrix<long double, 2, 1>;
KktReport check_kkt_extended(const QpProblem& problem, const std::vector<Vec2x>& u,
                    const std::vector<long double>& lambda);

}  // namespace fleet
