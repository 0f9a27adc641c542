#pragma once
// The safety-filter QP (paper eq. 11) in sparse form:
//   minimise   sum_i ||u_i - u_hat_i||^2
//   subject to a_i . u_i + a_j . u_j <= b   for every row (j optional)
//              ||u_i|| <= alpha_i          for every agent
// u are accelerations in the world frame, m/s^2.
#include <cstdint>
#include <string>
#include <vector>

#include "fleet/geometry/vec2.hpp"

namespace fleet {

inline constexpr std::int32_t kNoAgent = -1;

struct LinearRow {
  std::int32_t i = 0;         ///< first agent (index into the problem)
  Vec2 ai{0.0, 0.0};          ///< coefficients on u_i
  std::int32_t j = kNoAgent;  ///< second agent, or kNoAgent for a single-agent row
  Vec2 aj{0.0, 0.0};          ///< coefficients on u_j (ignored without j)
  double b = 0.0;             ///< right-hand side

  double slack(const std::vector<Vec2>& u) const {
    double lhs = ai.dot(u[static_cast<std::size_t>(i)]);
    if (j != kNoAgent) lhs += aj.dot(u[static_cast<std::size_t>(j)]);
    return b - lhs;
  }
};

struct QpProblem {
  std::vector<Vec2> u_hat;    ///< nominal accelerations, m/s^2
  std::vector<double> alpha;  ///< acceleration bounds, m/s^2 (same size as u_hat)
  std::vector<LinearRow> rows;
};

struct QpResult {
  bool success = false;        ///< Ipopt converged to a feasible point
  std::vector<Vec2> u;         ///< the minimiser (meaningful only on success)
  std::vector<Vec2> iterate;   ///< the last iterate, success or not, when finite (else empty)
  std::string status;          ///< Ipopt's return status, for logs
  int iterations = 0;
  double max_violation = 0.0;  ///< largest row or bound violation of u, >= 0
  bool out_of_time = false;    ///< stopped by its CPU-time limit (IpoptQpSolver::solve)
};

}  // namespace fleet
