// Projected Newton on the dual of the safety-filter QP (docs/math.md, "Fast path").
//
// phi(lambda) = -min_{u in discs} [1/2 |u - u_hat|^2 + lambda^T (A u - b)]
//             = lambda^T s(lambda) - 1/2 |u(lambda) - u_hat|^2,  s = b - A u(lambda),
// is convex and C^1 with gradient s(lambda) and generalised Hessian A J A^T, J the
// block-diagonal Jacobian of the disc projections. It is minimised over lambda >= 0.
#include "fleet/qp/dual_newton_qp_solver.hpp"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>

namespace fleet {

const char* to_string(DualNewtonStatus s) {
  switch (s) {
    case DualNewtonStatus::Converged: return "converged";
    case DualNewtonStatus::Infeasible: return "infeasible (certified)";
    case DualNewtonStatus::IterationLimit: return "iteration limit";
    case DualNewtonStatus::LineSearchFailed: return "line search failed";
    case DualNewtonStatus::Unbounded: return "dual unbounded (rows infeasible)";
    case DualNewtonStatus::Singular: return "singular Newton system";
    case DualNewtonStatus::Invalid: return "invalid problem";
  }
  return "unknown";
}

DualNewtonQpSolver::DualNewtonQpSolver(DualNewtonOptions options) : o_(options) {}

namespace {
/// The certificate's value must clear rounding: the rows are unit-scaled (m/s^2).
constexpr double kInfeasibleMargin = 1e-9;

bool well_formed(const QpProblem& p) {
  const auto n = static_cast<std::int64_t>(p.u_hat.size());
  if (p.alpha.size() != p.u_hat.size()) return false;
  for (std::size_t i = 0; i < p.u_hat.size(); ++i)
    if (!is_finite(p.u_hat[i]) || !std::isfinite(p.alpha[i]) || p.alpha[i] < 0.0) return false;
  for (const LinearRow& r : p.rows) {
    if (r.i < 0 || r.i >= n || !is_finite(r.ai) || !std::isfinite(r.b)) return false;
    if (r.j != kNoAgent && (r.j < 0 || r.j >= n || !is_finite(r.aj))) return false;
  }
  return true;
}
}  // namespace

double DualNewtonQpSolver::evaluate(const QpProblem& p, const std::vector<double>& lambda,
                                    std::vector<Vec2>& u, std::vector<double>& slack) {
  const std::size_t n = p.u_hat.size();
  for (std::size_t i = 0; i < n; ++i) w_[i] = p.u_hat[i];
  for (std::size_t r = 0; r < p.rows.size(); ++r) {
    const LinearRow& row = p.rows[r];
    w_[static_cast<std::size_t>(row.i)] -= lambda[r] * row.ai;
    if (row.j != kNoAgent) w_[static_cast<std::size_t>(row.j)] -= lambda[r] * row.aj;
  }
  double half_dist2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double alpha = p.alpha[i];
    const double norm = w_[i].norm();
    if (!(alpha > 0.0)) {
      u[i] = Vec2::Zero();
      scale_[i] = 0.0;
      projected_[i] = 0;
    } else if (norm <= alpha) {
      u[i] = w_[i];
      scale_[i] = 1.0;
      projected_[i] = 0;
    } else {
      e_[i] = w_[i] / norm;
      u[i] = alpha * e_[i];
      scale_[i] = alpha / norm;
      projected_[i] = 1;
    }
    half_dist2 += 0.5 * (u[i] - p.u_hat[i]).squaredNorm();
  }
  double phi = -half_dist2;
  for (std::size_t r = 0; r < p.rows.size(); ++r) {
    slack[r] = p.rows[r].slack(u);
    phi += lambda[r] * slack[r];
  }
  return phi;
}

void DualNewtonQpSolver::build_incidence(const QpProblem& p) {
  const std::size_t n = p.u_hat.size();
  agent_start_.assign(n + 1, 0);
  for (const LinearRow& row : p.rows) {
    ++agent_start_[static_cast<std::size_t>(row.i) + 1];
    if (row.j != kNoAgent) ++agent_start_[static_cast<std::size_t>(row.j) + 1];
  }
  for (std::size_t i = 0; i < n; ++i) agent_start_[i + 1] += agent_start_[i];
  incidence_.resize(static_cast<std::size_t>(agent_start_[n]));
  // Fill with a moving cursor per agent (position_ doubles as the cursor here).
  position_.assign(agent_start_.begin(), agent_start_.end() - 1);
  for (std::size_t r = 0; r < p.rows.size(); ++r) {
    const LinearRow& row = p.rows[r];
    incidence_[static_cast<std::size_t>(position_[static_cast<std::size_t>(row.i)]++)] = {static_cast<std::int32_t>(r), false};
    if (row.j != kNoAgent)
      incidence_[static_cast<std::size_t>(position_[static_cast<std::size_t>(row.j)]++)] = {static_cast<std::int32_t>(r), true};
  }
}

// Solves (A_F J A_F^T + tau I) d_F = -s_F for the free rows into direction_.
bool DualNewtonQpSolver::newton_direction(const QpProblem& p) {
  const auto k = static_cast<Eigen::Index>(free_.size());
  hessian_.assign(static_cast<std::size_t>(k * k), 0.0);
  Eigen::Map<Eigen::MatrixXd> h(hessian_.data(), k, k);
  const std::size_t n = p.u_hat.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (scale_[i] == 0.0) continue;
    for (auto a = agent_start_[i]; a < agent_start_[i + 1]; ++a) {
      const Incidence& ea = incidence_[static_cast<std::size_t>(a)];
      const std::int32_t pa = position_[static_cast<std::size_t>(ea.row)];
      if (pa < 0) continue;
      const LinearRow& ra = p.rows[static_cast<std::size_t>(ea.row)];
      const Vec2& ca = ea.second ? ra.aj : ra.ai;
      Vec2 t = scale_[i] * ca;  // J_i a
      if (projected_[i]) t -= scale_[i] * e_[i].dot(ca) * e_[i];
      for (auto b = agent_start_[i]; b < agent_start_[i + 1]; ++b) {
        const Incidence& eb = incidence_[static_cast<std::size_t>(b)];
        const std::int32_t pb = position_[static_cast<std::size_t>(eb.row)];
        if (pb < 0 || pb < pa) continue;  // lower triangle: h(pb, pa) with pb >= pa
        const LinearRow& rb = p.rows[static_cast<std::size_t>(eb.row)];
        h(pb, pa) += t.dot(eb.second ? rb.aj : rb.ai);
      }
    }
  }
  double max_diag = 0.0;
  for (Eigen::Index q = 0; q < k; ++q) max_diag = std::max(max_diag, h(q, q));
  const double tau = o_.ridge * (1.0 + max_diag);
  for (Eigen::Index q = 0; q < k; ++q) h(q, q) += tau;
  Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>, Eigen::Lower> llt(h);
  if (llt.info() != Eigen::Success) return false;
  rhs_.resize(static_cast<std::size_t>(k));
  Eigen::Map<Eigen::VectorXd> x(rhs_.data(), k);
  for (Eigen::Index q = 0; q < k; ++q) x(q) = -slack_[static_cast<std::size_t>(free_[static_cast<std::size_t>(q)])];
  llt.solveInPlace(x);
  for (Eigen::Index q = 0; q < k; ++q) direction_[static_cast<std::size_t>(free_[static_cast<std::size_t>(q)])] = x(q);
  return true;
}

double DualNewtonQpSolver::infeasibility_certificate(const QpProblem& p, const std::vector<double>& lambda) {
  double scale = 0.0;
  for (const double l : lambda) scale = std::max(scale, l);
  if (!(scale > 0.0) || !std::isfinite(scale) || lambda.size() != p.rows.size()) return -1.0;
  thread_local std::vector<Vec2> g;  // (A^T nu)_i
  g.assign(p.u_hat.size(), Vec2::Zero());
  double value = 0.0;
  for (std::size_t r = 0; r < p.rows.size(); ++r) {
    const double nu = std::max(lambda[r], 0.0) / scale;
    const LinearRow& row = p.rows[r];
    g[static_cast<std::size_t>(row.i)] += nu * row.ai;
    if (row.j != kNoAgent) g[static_cast<std::size_t>(row.j)] += nu * row.aj;
    value -= nu * row.b;
  }
  for (std::size_t i = 0; i < g.size(); ++i) value -= std::max(p.alpha[i], 0.0) * g[i].norm();
  return value;
}

DualNewtonStatus DualNewtonQpSolver::solve(const QpProblem& p, std::vector<Vec2>& u,
                                           std::vector<double>& lambda) {
  const std::size_t n = p.u_hat.size(), m = p.rows.size();
  iterations_ = 0;
  if (!well_formed(p)) {
    u.clear();
    return DualNewtonStatus::Invalid;
  }
  if (lambda.size() != m) lambda.assign(m, 0.0);
  for (double& l : lambda) l = std::isfinite(l) ? std::max(l, 0.0) : 0.0;
  u.resize(n);
  w_.resize(n);
  e_.resize(n);
  scale_.resize(n);
  projected_.resize(n);
  trial_u_.resize(n);
  slack_.resize(m);
  trial_lambda_.resize(m);
  trial_slack_.resize(m);
  direction_.resize(m);
  free_.reserve(m);
  build_incidence(p);
  position_.resize(m);

  double phi = evaluate(p, lambda, u, slack_);
  for (; iterations_ < o_.max_iterations; ++iterations_) {
    // Projected gradient: slack where lambda > 0, violation where lambda = 0.
    double worst = 0.0, band = 0.0, largest = 0.0;
    for (std::size_t r = 0; r < m; ++r) {
      const double s = slack_[r];
      const double pg = lambda[r] > 0.0 ? std::abs(s) : std::max(-s, 0.0);
      worst = std::max(worst, pg / (1.0 + std::abs(p.rows[r].b)));
      band = std::max(band, std::abs(lambda[r] - std::max(lambda[r] - s, 0.0)));
      largest = std::max(largest, lambda[r]);
    }
    if (worst <= o_.tolerance) return DualNewtonStatus::Converged;
    if (!(largest <= o_.max_multiplier) || !std::isfinite(phi)) {
      // A diverging dual points along a ray that proves the rows infeasible; check it.
      return infeasibility_certificate(p, lambda) > kInfeasibleMargin ? DualNewtonStatus::Infeasible
                                                                       : DualNewtonStatus::Unbounded;
    }

    // Rows at (or within epsilon of) their bound whose gradient pushes into it are
    // held there with a gradient step; the rest take the Newton step.
    const double eps = std::min(o_.bound_band, band);
    free_.clear();
    for (std::size_t r = 0; r < m; ++r) {
      if (lambda[r] <= eps && slack_[r] > 0.0) {
        position_[r] = -1;
        direction_[r] = -slack_[r];
      } else {
        position_[r] = static_cast<std::int32_t>(free_.size());
        free_.push_back(static_cast<std::int32_t>(r));
      }
    }
    if (!free_.empty() && !newton_direction(p)) return DualNewtonStatus::Singular;
    double predicted = 0.0;  // s_F^T H^-1 s_F >= 0
    for (const std::int32_t r : free_) predicted -= slack_[static_cast<std::size_t>(r)] * direction_[static_cast<std::size_t>(r)];

    // Armijo search along the projection arc lambda(t) = [lambda + t d]_+.
    bool accepted = false;
    double t = 1.0;
    for (int bt = 0; bt <= o_.max_backtracks; ++bt, t *= 0.5) {
      double held = 0.0;
      for (std::size_t r = 0; r < m; ++r) {
        trial_lambda_[r] = std::max(0.0, lambda[r] + t * direction_[r]);
        if (position_[r] < 0) held += slack_[r] * (lambda[r] - trial_lambda_[r]);
      }
      const double trial_phi = evaluate(p, trial_lambda_, trial_u_, trial_slack_);
      const double required = o_.armijo * (t * predicted + held);
      // Near the optimum the decrease is below rounding of phi: accept those steps.
      if (phi - trial_phi >= required - 1e-15 * (1.0 + std::abs(phi))) {
        lambda.swap(trial_lambda_);
        u.swap(trial_u_);
        slack_.swap(trial_slack_);
        phi = trial_phi;
        accepted = true;
        break;
      }
    }
    if (!accepted) {
      evaluate(p, lambda, u, slack_);  // u back in step with lambda
      return DualNewtonStatus::LineSearchFailed;
    }
  }
  return DualNewtonStatus::IterationLimit;
}

}  // namespace fleet
