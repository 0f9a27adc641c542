#include "fleet/qp/kkt_certificate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace fleet {

namespace {
// |u_i| within this of alpha_i counts as on the circle (the disc may carry a multiplier).
constexpr double kOnCircle = 1e-9;

template <class T>
KktReport check(const QpProblem& problem, const std::vector<Eigen::Matrix<T, 2, 1>>& u,
                const std::vector<T>& lambda) {
  using V = Eigen::Matrix<T, 2, 1>;
  const std::size_t n = problem.u_hat.size();
  thread_local std::vector<V> grad;  // u - u_hat + A^T lambda, per agent
  grad.resize(n);
  KktReport rep;
  T complementarity = 0, infeasibility = 0, min_multiplier = problem.rows.empty() ? T(0) : lambda.front();
  T max_violation = 0, max_disc_excess = 0;
  for (std::size_t i = 0; i < n; ++i) {
    rep.finite &= std::isfinite(u[i].x()) && std::isfinite(u[i].y());
    grad[i] = u[i] - problem.u_hat[i].cast<T>();
  }
  for (std::size_t r = 0; r < problem.rows.size(); ++r) {
    const LinearRow& row = problem.rows[r];
    const T l = lambda[r];
    rep.finite &= std::isfinite(l);
    min_multiplier = std::min(min_multiplier, l);
    const V ai = row.ai.cast<T>();
    grad[static_cast<std::size_t>(row.i)] += l * ai;
    T lhs = ai.dot(u[static_cast<std::size_t>(row.i)]);
    if (row.j != kNoAgent) {
      const V aj = row.aj.cast<T>();
      grad[static_cast<std::size_t>(row.j)] += l * aj;
      lhs += aj.dot(u[static_cast<std::size_t>(row.j)]);
    }
    const T s = T(row.b) - lhs;
    max_violation = std::max(max_violation, -s / (1 + std::abs(T(row.b))));
    const T lp = std::max(l, T(0));
    complementarity += lp * std::max(s, T(0));
    infeasibility += lp * std::max(-s, T(0));
  }
  T stationarity2 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const T alpha = problem.alpha[i];
    const T norm = u[i].norm();
    max_disc_excess = std::max(max_disc_excess, (norm - alpha) / (1 + alpha));
    if (!(alpha > 0)) continue;  // a point: its normal cone is the whole plane
    V r = grad[i];
    if (norm >= alpha - T(kOnCircle) * (1 + alpha) && norm > 0) {
      // The disc multiplier that best cancels the gradient along u_i, kept >= 0.
      const T mu = std::max(T(0), -r.dot(u[i]) / (norm * norm));
      r += mu * u[i];
      const T gap = (alpha * alpha - norm * norm) / 2;
      (gap >= 0 ? complementarity : infeasibility) += mu * std::abs(gap);
    }
    stationarity2 += r.squaredNorm();
  }
  rep.min_multiplier = static_cast<double>(min_multiplier);
  rep.max_violation = static_cast<double>(std::max(max_violation, T(0)));
  rep.max_disc_excess = static_cast<double>(std::max(max_disc_excess, T(0)));
  rep.complementarity = static_cast<double>(complementarity);
  rep.infeasibility = static_cast<double>(infeasibility);
  rep.stationarity = static_cast<double>(std::sqrt(stationarity2));
  rep.distance_bound = static_cast<double>(std::sqrt(stationarity2) + std::sqrt(complementarity + infeasibility));
  if (!rep.finite) rep.distance_bound = std::numeric_limits<double>::infinity();
  return rep;
}

template <class U, class L>
void check_sizes(const QpProblem& problem, const U& u, const L& lambda) {
  if (u.size() != problem.u_hat.size() || lambda.size() != problem.rows.size() ||
      problem.alpha.size() != problem.u_hat.size())
    throw std::invalid_argument("check_kkt: sizes of u, lambda and the problem differ");
}

}  // namespace

KktReport check_kkt(const QpProblem& problem, const std::vector<Vec2>& u, const std::vector<double>& lambda) {
  check_sizes(problem, u, lambda);
  return check<double>(problem, u, lambda);
}

KktReport check_kkt_extended(const QpProblem& problem, const std::vector<Vec2x>& u, const std::vector<long double>& lambda) {
  check_sizes(problem, u, lambda);
  return check<long double>(problem, u, lambda);
}

}  // namespace fleet
