#pragma once
// Shared by the QP solver tests: hand-made rows, random problems with many active
// rows and discs, and Dykstra's projections as an independent reference optimum.
#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "fleet/qp/qp_problem.hpp"

namespace fleet::test {

inline LinearRow single_row(std::int32_t i, Vec2 ai, double b) {
  LinearRow row;
  row.i = i;
  row.ai = ai;
  row.b = b;
  return row;
}

inline LinearRow pair_row(std::int32_t i, Vec2 ai, std::int32_t j, Vec2 aj, double b) {
  LinearRow row;
  row.i = i;
  row.ai = ai;
  row.j = j;
  row.aj = aj;
  row.b = b;
  return row;
}

inline double objective(const QpProblem& p, const std::vector<Vec2>& u) {
  double sum = 0.0;
  for (std::size_t k = 0; k < u.size(); ++k) sum += (u[k] - p.u_hat[k]).squaredNorm();
  return sum;
}

inline double violation(const QpProblem& p, const std::vector<Vec2>& u) {
  double worst = 0.0;
  for (const LinearRow& row : p.rows) worst = std::max(worst, -row.slack(u));
  for (std::size_t k = 0; k < u.size(); ++k) worst = std::max(worst, u[k].norm() - p.alpha[k]);
  return worst;
}

/// A random problem for which u = 0 is strictly feasible: every row has
/// b >= 0.1 and every alpha >= 0.5. Nominals are large enough that many rows
/// and norm bounds are active at the optimum.
inline QpProblem random_problem(std::mt19937& rng, int agents, int rows) {
  std::uniform_real_distribution<double> nominal(-3.0, 3.0);
  std::uniform_real_distribution<double> alpha(0.5, 2.0);
  std::uniform_real_distribution<double> angle(0.0, 6.283185307179586);
  std::uniform_real_distribution<double> scale(0.5, 2.0);
  std::uniform_real_distribution<double> rhs(0.1, 1.0);
  std::uniform_int_distribution<int> agent(0, agents - 1);
  std::bernoulli_distribution paired(0.6);

  QpProblem p;
  for (int k = 0; k < agents; ++k) {
    p.u_hat.emplace_back(nominal(rng), nominal(rng));
    p.alpha.push_back(alpha(rng));
  }
  auto random_vec = [&]() -> Vec2 {
    const double t = angle(rng);
    return Vec2(std::cos(t), std::sin(t)) * scale(rng);
  };
  for (int r = 0; r < rows; ++r) {
    const int i = agent(rng);
    if (agents > 1 && paired(rng)) {
      int j = agent(rng);
      while (j == i) j = agent(rng);
      p.rows.push_back(pair_row(i, random_vec(), j, random_vec(), rhs(rng)));
    } else {
      p.rows.push_back(single_row(i, random_vec(), rhs(rng)));
    }
  }
  return p;
}

/// Independent reference: Dykstra's alternating projections onto the
/// half-planes and discs converge to the Euclidean projection of u_hat onto
/// their intersection, which is exactly the QP's minimiser.
inline std::vector<Vec2> dykstra(const QpProblem& p) {
  const std::size_t n = p.u_hat.size();
  const std::size_t sets = p.rows.size() + n;
  Eigen::VectorXd x(static_cast<Eigen::Index>(2 * n));
  for (std::size_t k = 0; k < n; ++k) x.segment<2>(static_cast<Eigen::Index>(2 * k)) = p.u_hat[k];
  std::vector<Eigen::VectorXd> increments(sets, Eigen::VectorXd::Zero(x.size()));
  for (int sweep = 0; sweep < 200000; ++sweep) {
    const Eigen::VectorXd before = x;
    for (std::size_t s = 0; s < sets; ++s) {
      Eigen::VectorXd y = x + increments[s];
      const Eigen::VectorXd shifted = y;
      if (s < p.rows.size()) {
        const LinearRow& row = p.rows[s];
        Eigen::VectorXd a = Eigen::VectorXd::Zero(x.size());
        a.segment<2>(2 * row.i) += row.ai;
        if (row.j != kNoAgent) a.segment<2>(2 * row.j) += row.aj;
        const double excess = a.dot(y) - row.b;
        if (excess > 0.0) y -= excess / a.squaredNorm() * a;
      } else {
        const auto k = static_cast<Eigen::Index>(s - p.rows.size());
        const double norm = y.segment<2>(2 * k).norm();
        const double alpha = p.alpha[static_cast<std::size_t>(k)];
        if (norm > alpha) y.segment<2>(2 * k) *= alpha / norm;
      }
      increments[s] = shifted - y;
      x = y;
    }
    if ((x - before).norm() < 1e-14) break;
  }
  std::vector<Vec2> u(n);
  for (std::size_t k = 0; k < n; ++k) u[k] = x.segment<2>(static_cast<Eigen::Index>(2 * k));
  return u;
}


}  // namespace fleet::test
