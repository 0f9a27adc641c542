#include "fleet/qp/kkt_certificate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace fleet {

namespace {
// |u_i| within this of alpha_i counts as on the circle (the disc may carry a multiplier).
constexpr double kOnCircle = 1e-9;
}  // namespace

KktReport check_kkt(const QpProblem& problem, const std::vector<Vec2>& u,
                    const std::vector<double>& lambda) {
  const std::size_t n = problem.u_hat.size();
  if (u.size() != n || lambda.size() != problem.rows.size() || problem.alpha.size() != n)
    throw std::invalid_argument("check_kkt: sizes of u, lambda and the problem differ");
  thread_local std::vector<Vec2> grad;  // u - u_hat + A^T lambda, per agent
  grad.resize(n);
  KktReport rep;
  for (std::size_t i = 0; i < n; ++i) {
    rep.finite &= is_finite(u[i]);
    grad[i] = u[i] - problem.u_hat[i];
  }
  rep.min_multiplier = problem.rows.empty() ? 0.0 : lambda.front();
  for (std::size_t r = 0; r < problem.rows.size(); ++r) {
    const LinearRow& row = problem.rows[r];
    const double l = lambda[r];
    rep.finite &= std::isfinite(l);
    rep.min_multiplier = std::min(rep.min_multiplier, l);
    grad[static_cast<std::size_t>(row.i)] += l * row.ai;
    if (row.j != kNoAgent) grad[static_cast<std::size_t>(row.j)] += l * row.aj;
    const double s = row.slack(u);
    rep.max_violation = std::max(rep.max_violation, -s / (1.0 + std::abs(row.b)));
    const double lp = std::max(l, 0.0);
    rep.complementarity += lp * std::max(s, 0.0);
    rep.infeasibility += lp * std::max(-s, 0.0);
  }
  double stationarity2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double alpha = problem.alpha[i];
    const double norm = u[i].norm();
    rep.max_disc_excess = std::max(rep.max_disc_excess, (norm - alpha) / (1.0 + alpha));
    if (!(alpha > 0.0)) continue;  // a point: its normal cone is the whole plane
    Vec2 r = grad[i];
    if (norm >= alpha - kOnCircle * (1.0 + alpha) && norm > 0.0) {
      // The disc multiplier that best cancels the gradient along u_i, kept >= 0.
      const double mu = std::max(0.0, -r.dot(u[i]) / (norm * norm));
      r += mu * u[i];
      const double gap = 0.5 * (alpha * alpha - norm * norm);
      (gap >= 0.0 ? rep.complementarity : rep.infeasibility) += mu * std::abs(gap);
    }
    stationarity2 += r.squaredNorm();
  }
  rep.max_violation = std::max(rep.max_violation, 0.0);
  rep.max_disc_excess = std::max(rep.max_disc_excess, 0.0);
  rep.stationarity = std::sqrt(stationarity2);
  rep.distance_bound = rep.stationarity + std::sqrt(rep.complementarity + rep.infeasibility);
  if (!rep.finite) rep.distance_bound = std::numeric_limits<double>::infinity();
  return rep;
}

}  // namespace fleet
