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
#include <limits>

namespace fleet {

const char* to_string(DualNewtonStatus s) {
  switch (s) {
    case DualNewtonStatus::Converged: return "converged";
    case DualNewtonStatus::Stalled: return "stalled at its rounding floor";
    case DualNewtonStatus::Infeasible: return "infeasible (certified)";
    case DualNewtonStatus::IterationLimit: return "iteration limit";
    case DualNewtonStatus::LineSearchFailed: return "line search failed";
    case DualNewtonStatus::Unbounded: return "dual unbounded (rows infeasible)";
    case DualNewtonStatus::Singular: return "singular Newton system";
    case DualNewtonStatus::Invalid: return "invalid problem";
    case DualNewtonStatus::OutOfTime: return "out of time";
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

// Free rows are numbered in this order, so that the sparse factor needs no ordering
// of its own: an AMD ordering of every row's graph (rows adjacent when they share an
// agent), computed once per solve; a free subset keeps its rows' relative order,
// which keeps most of AMD's low fill and saves an ordering per Newton step (that
// ordering was a quarter of a 200-agent crowd's solve). Small problems, which are
// factorised dense, keep the rows' own order.
void DualNewtonQpSolver::order_rows(const QpProblem& p) {
  const std::size_t m = p.rows.size(), n = p.u_hat.size();
  order_.resize(m);
  for (std::size_t r = 0; r < m; ++r) order_[r] = static_cast<std::int32_t>(r);
  if (static_cast<int>(m) <= o_.dense_rows) return;
  triplets_.clear();
  for (std::size_t i = 0; i < n; ++i) {
    if (!(p.alpha[i] > 0.0)) continue;
    for (auto a = agent_start_[i]; a < agent_start_[i + 1]; ++a)
      for (auto b = a; b < agent_start_[i + 1]; ++b)
        triplets_.emplace_back(incidence_[static_cast<std::size_t>(b)].row, incidence_[static_cast<std::size_t>(a)].row, 1.0);
  }
  for (std::size_t r = 0; r < m; ++r) triplets_.emplace_back(r, r, 1.0);
  row_graph_.resize(static_cast<Eigen::Index>(m), static_cast<Eigen::Index>(m));
  row_graph_.setFromTriplets(triplets_.begin(), triplets_.end());
  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> permutation;
  Eigen::AMDOrdering<int>()(row_graph_.selfadjointView<Eigen::Lower>(), permutation);
  for (std::size_t k = 0; k < m; ++k) order_[k] = permutation.indices()[static_cast<Eigen::Index>(k)];
}

template <class F>
void DualNewtonQpSolver::for_each_hessian_entry(const QpProblem& p, F&& f) const {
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
        if (pb < 0 || pb < pa) continue;  // each pair once, pb >= pa
        const LinearRow& rb = p.rows[static_cast<std::size_t>(eb.row)];
        f(pa, pb, t.dot(eb.second ? rb.aj : rb.ai));
      }
    }
  }
}

// Solves (A_F J A_F^T + tau I) d_F = -s_F for the free rows into direction_.
bool DualNewtonQpSolver::newton_direction(const QpProblem& p) {
  ++factorisations_;
  return static_cast<int>(free_.size()) <= o_.dense_rows ? dense_direction(p) : sparse_direction(p);
}

bool DualNewtonQpSolver::dense_direction(const QpProblem& p) {
  const auto k = static_cast<Eigen::Index>(free_.size());
  hessian_.assign(static_cast<std::size_t>(k * k), 0.0);
  Eigen::Map<Eigen::MatrixXd> h(hessian_.data(), k, k);
  for_each_hessian_entry(p, [&](std::int32_t pa, std::int32_t pb, double v) { h(pb, pa) += v; });
  double max_diag = 0.0;
  for (Eigen::Index q = 0; q < k; ++q) max_diag = std::max(max_diag, h(q, q));
  const double tau = o_.ridge * (1.0 + max_diag) + regularisation_;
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

// The same system for large components: each row couples only with the rows of its
// one or two agents, so A_F J A_F^T has a few entries per column and an AMD-ordered
// Cholesky factor stays sparse (a planar crowd's graph separates well).
bool DualNewtonQpSolver::sparse_direction(const QpProblem& p) {
  const auto k = static_cast<Eigen::Index>(free_.size());
  triplets_.clear();
  diagonal_.assign(static_cast<std::size_t>(k), 0.0);
  // The rest of the pattern is the incidence of the free rows (J_i = 0 only where
  // alpha_i = 0, fixed within a solve); every diagonal entry exists (the ridge).
  for_each_hessian_entry(p, [&](std::int32_t pa, std::int32_t pb, double v) {
    if (pa == pb) diagonal_[static_cast<std::size_t>(pa)] += v;
    else triplets_.emplace_back(pa, pb, v);  // upper triangle: row pa <= column pb
  });
  double max_diag = 0.0;
  for (const double d : diagonal_) max_diag = std::max(max_diag, d);
  const double tau = o_.ridge * (1.0 + max_diag) + regularisation_;
  for (Eigen::Index q = 0; q < k; ++q) triplets_.emplace_back(q, q, diagonal_[static_cast<std::size_t>(q)] + tau);
  sparse_hessian_.resize(k, k);
  sparse_hessian_.setFromTriplets(triplets_.begin(), triplets_.end());
  if (!analysed_ || analysed_free_ != free_) {
    sparse_llt_.analyzePattern(sparse_hessian_);
    analysed_free_ = free_;
    analysed_ = true;
  }
  sparse_llt_.factorize(sparse_hessian_);
  if (sparse_llt_.info() != Eigen::Success) {
    analysed_ = false;
    return false;
  }
  rhs_.resize(static_cast<std::size_t>(k));
  Eigen::Map<Eigen::VectorXd> x(rhs_.data(), k);
  for (Eigen::Index q = 0; q < k; ++q) x(q) = -slack_[static_cast<std::size_t>(free_[static_cast<std::size_t>(q)])];
  x = sparse_llt_.solve(x).eval();
  for (Eigen::Index q = 0; q < k; ++q) direction_[static_cast<std::size_t>(free_[static_cast<std::size_t>(q)])] = x(q);
  return true;
}

void DualNewtonQpSolver::evaluate_extended(const QpProblem& p, const std::vector<long double>& lambda,
                                           std::vector<Vec2x>& u, std::vector<long double>& slack) {
  const std::size_t n = p.u_hat.size();
  u.resize(n);
  for (std::size_t i = 0; i < n; ++i) u[i] = p.u_hat[i].cast<long double>();
  for (std::size_t r = 0; r < p.rows.size(); ++r) {
    const LinearRow& row = p.rows[r];
    u[static_cast<std::size_t>(row.i)] -= lambda[r] * row.ai.cast<long double>();
    if (row.j != kNoAgent) u[static_cast<std::size_t>(row.j)] -= lambda[r] * row.aj.cast<long double>();
  }
  for (std::size_t i = 0; i < n; ++i) {  // u holds w here; project it onto the disc
    const long double alpha = p.alpha[i];
    const long double norm = u[i].norm();
    w_[i] = u[i].cast<double>();
    projected_[i] = 0;
    if (!(alpha > 0)) {
      u[i] = Vec2x::Zero();
      scale_[i] = 0.0;
    } else if (norm <= alpha) {
      scale_[i] = 1.0;
    } else {
      u[i] *= alpha / norm;
      e_[i] = w_[i] / w_[i].norm();
      scale_[i] = static_cast<double>(alpha / norm);
      projected_[i] = 1;
    }
  }
  slack.resize(p.rows.size());
  for (std::size_t r = 0; r < p.rows.size(); ++r) {
    const LinearRow& row = p.rows[r];
    long double lhs = row.ai.cast<long double>().dot(u[static_cast<std::size_t>(row.i)]);
    if (row.j != kNoAgent) lhs += row.aj.cast<long double>().dot(u[static_cast<std::size_t>(row.j)]);
    slack[r] = row.b - lhs;
    slack_[r] = static_cast<double>(slack[r]);
  }
}

bool DualNewtonQpSolver::refine(const QpProblem& p, const std::vector<double>& lambda, std::vector<Vec2x>& u,
                                std::vector<long double>& lambda_x, int steps) {
  const std::size_t m = p.rows.size();
  if (lambda.size() != m || slack_.size() != m) return false;
  lambda_x.assign(lambda.begin(), lambda.end());
  free_.clear();
  for (const std::int32_t row : order_) {
    const auto r = static_cast<std::size_t>(row);
    position_[r] = lambda[r] > 0.0 ? static_cast<std::int32_t>(free_.size()) : -1;
    if (lambda[r] > 0.0) free_.push_back(row);
  }
  regularisation_ = 0.0;
  evaluate_extended(p, lambda_x, u, slack_x_);
  for (int k = 0; k < steps && !free_.empty(); ++k) {
    if (!newton_direction(p)) return false;
    for (const std::int32_t r : free_) {
      const auto q = static_cast<std::size_t>(r);
      lambda_x[q] = std::max(0.0L, lambda_x[q] + static_cast<long double>(direction_[q]));
    }
    evaluate_extended(p, lambda_x, u, slack_x_);
  }
  return true;
}

// The full step failed its test. Where it did because free rows crossed their bound
// (the arc clips them to 0 while the others' step assumed they went on: in a crowd
// with more free rows than degrees of freedom the free rows cannot all be active),
// set those rows to 0, solve the Newton system again for the rest from there, and
// repeat once more if more cross (two rounds: the best p99 of 0, 1, 2, 4 and 8 on
// the 200-agent circle, fleet_bench_filter). A crowd whose active set must lose
// many rows then loses them in one iteration instead of one by one. The caller takes
// the result only if phi decreases; its direction and free set are left as they were.
bool DualNewtonQpSolver::resolve_without_clipped(const QpProblem& p, const std::vector<double>& lambda,
                                                 double& resolved_phi) {
  const std::size_t m = p.rows.size();
  resolved_lambda_.resize(m);
  resolved_slack_.resize(m);
  resolved_u_.resize(p.u_hat.size());
  for (std::size_t r = 0; r < m; ++r) resolved_lambda_[r] = std::max(0.0, lambda[r] + direction_[r]);
  saved_direction_ = direction_;
  saved_free_ = free_;
  saved_position_ = position_;
  bool solved = false, ok = true;
  for (int round = 0; round < 2 && ok; ++round) {
    bool dropped = false;
    std::size_t kept = 0;
    for (const std::int32_t r : free_) {
      const auto q = static_cast<std::size_t>(r);
      if (lambda[q] + direction_[q] < 0.0) {
        resolved_lambda_[q] = 0.0;
        position_[q] = -1;
        dropped = true;
      } else {
        position_[q] = static_cast<std::int32_t>(kept);
        free_[kept++] = r;
      }
    }
    free_.resize(kept);
    if (!dropped) break;
    // The rows that stay start from lambda, the dropped ones from 0: their Newton step again.
    for (const std::int32_t r : free_) resolved_lambda_[static_cast<std::size_t>(r)] = lambda[static_cast<std::size_t>(r)];
    evaluate(p, resolved_lambda_, resolved_u_, resolved_slack_);
    slack_.swap(resolved_slack_);  // newton_direction reads the right-hand side from slack_
    ok = free_.empty() || newton_direction(p);
    slack_.swap(resolved_slack_);
    for (const std::int32_t r : free_) {
      const auto q = static_cast<std::size_t>(r);
      resolved_lambda_[q] = std::max(0.0, lambda[q] + direction_[q]);
    }
    solved = ok;
  }
  if (solved) resolved_phi = evaluate(p, resolved_lambda_, resolved_u_, resolved_slack_);
  // Copied back, not swapped: each buffer keeps its own capacity (no allocation in steady state).
  direction_ = saved_direction_;
  free_ = saved_free_;
  position_ = saved_position_;
  return solved && std::isfinite(resolved_phi);
}

DualNewtonQpSolver::Progress DualNewtonQpSolver::projected_gradient(const QpProblem& p,
                                                                  const std::vector<double>& lambda,
                                                                  const std::vector<double>& slack) {
  // Slack where lambda > 0, violation where lambda = 0.
  Progress g;
  for (std::size_t r = 0; r < lambda.size(); ++r) {
    const double s = slack[r];
    const double pg = lambda[r] > 0.0 ? std::abs(s) : std::max(-s, 0.0);
    g.worst = std::max(g.worst, pg / (1.0 + std::abs(p.rows[r].b)));
    g.band = std::max(g.band, std::abs(lambda[r] - std::max(lambda[r] - s, 0.0)));
    g.largest = std::max(g.largest, lambda[r]);
  }
  return g;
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

DualNewtonStatus DualNewtonQpSolver::solve(const QpProblem& p, std::vector<Vec2>& u, std::vector<double>& lambda,
                                           const SolveDeadline& deadline) {
  const std::size_t n = p.u_hat.size(), m = p.rows.size();
  iterations_ = 0;
  factorisations_ = 0;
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
  analysed_ = false;  // a new problem: a new pattern
  order_rows(p);

  double phi = evaluate(p, lambda, u, slack_);
  double best = std::numeric_limits<double>::infinity();
  int since_best = 0;  // iterations since the projected gradient last halved
  for (; iterations_ < o_.max_iterations; ++iterations_) {
    const auto [worst, band, largest] = projected_gradient(p, lambda, slack_);
    if (worst <= o_.tolerance) return DualNewtonStatus::Converged;
    if (worst <= 0.5 * best) {
      best = worst;
      since_best = 0;
    } else if (++since_best >= o_.stall_iterations && best <= o_.stall_floor) {
      return DualNewtonStatus::Stalled;
    }
    if (deadline.passed()) return DualNewtonStatus::OutOfTime;
    if (!(largest <= o_.max_multiplier) || !std::isfinite(phi)) {
      // A diverging dual points along a ray that proves the rows infeasible; check it.
      return infeasibility_certificate(p, lambda) > kInfeasibleMargin ? DualNewtonStatus::Infeasible
                                                                       : DualNewtonStatus::Unbounded;
    }

    // Rows at (or within epsilon of) their bound whose gradient pushes into it are
    // held there with a gradient step; the rest take the Newton step.
    const double eps = std::min(o_.bound_band, band);
    free_.clear();
    for (const std::int32_t row : order_) {
      const auto r = static_cast<std::size_t>(row);
      if (lambda[r] <= eps && slack_[r] > 0.0) {
        position_[r] = -1;
        direction_[r] = -slack_[r];
      } else {
        position_[r] = static_cast<std::int32_t>(free_.size());
        free_.push_back(row);
      }
    }
    // Levenberg-Marquardt term proportional to the residual, for the sparse systems
    // only: it bounds the steps of a crowd whose free rows outnumber its degrees of
    // freedom, and vanishes at the solution, so the last steps stay Newton's. Small
    // systems converge faster without it (measured: fleet_bench_filter, 5% on the
    // spread-out worlds; without it a 200-agent circle's p99 is 10x).
    regularisation_ = static_cast<int>(free_.size()) > o_.dense_rows ? o_.residual_regularisation * worst : 0.0;
    if (!free_.empty() && !newton_direction(p)) return DualNewtonStatus::Singular;
    double predicted = 0.0;  // s_F^T (H_FF + tau I)^-1 s_F >= 0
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
      // Near the optimum the decrease is below rounding of phi (a sum over every row
      // and agent): accept those steps, and a full step that halves the projected
      // gradient while phi moves only within its rounding, where the Armijo test
      // would compare noise with noise.
      const bool decreased = phi - trial_phi >= required - 1e-15 * (1.0 + std::abs(phi));
      const bool in_rounding = bt == 0 && std::abs(phi - trial_phi) <= 1e-12 * (1.0 + std::abs(phi)) &&
                               projected_gradient(p, trial_lambda_, trial_slack_).worst <= 0.5 * worst;
      auto take = [&](std::vector<double>& l, std::vector<Vec2>& v, std::vector<double>& s, double value) {
        lambda.swap(l);
        u.swap(v);
        slack_.swap(s);
        phi = value;
        accepted = true;
      };
      if (decreased || in_rounding) {
        take(trial_lambda_, trial_u_, trial_slack_, trial_phi);
        break;
      }
      // A full step that overshoots because free rows crossed their bound: those
      // rows leave and the rest are solved again (resolve_without_clipped).
      double resolved_phi = 0.0;
      if (bt == 0 && resolve_without_clipped(p, lambda, resolved_phi) &&
          phi - resolved_phi > 1e-15 * (1.0 + std::abs(phi))) {
        take(resolved_lambda_, resolved_u_, resolved_slack_, resolved_phi);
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
