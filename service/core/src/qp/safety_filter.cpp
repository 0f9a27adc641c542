#include "fleet/qp/safety_filter.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "fleet/control/nominal_controller.hpp"
#include "fleet/metrics/stopwatch.hpp"

namespace fleet {

namespace {

/// Components with at least this many rows are warm-started: small ones converge
/// from cold in a few dense iterations, where the key lookups would be most of the
/// saving. A judgement, not swept (warm and cold give the same answers).
constexpr std::size_t kWarmRows = 16;

/// True when no admissible input can violate the row: |a_i.u_i| <= |a_i| alpha_i.
bool implied_by_discs(const LinearRow& r, const std::vector<BarrierAgent>& agents) {
  double reach = r.ai.norm() * agents[static_cast<std::size_t>(r.i)].max_accel;
  if (r.j != kNoAgent) reach += r.aj.norm() * agents[static_cast<std::size_t>(r.j)].max_accel;
  return r.b >= reach;
}

}  // namespace

SafetyFilter::SafetyFilter(const WallMap& walls, SafetyFilterParams params, IpoptQpOptions qp)
    : builder_(walls, params.barrier), params_(params), ipopt_(qp), fast_(params.fast) {}

void SafetyFilter::filter(const std::vector<BarrierAgent>& agents, const std::vector<Vec2>& u_hat,
                          FilterOutput& out) {
  solve_components(agents, u_hat, out);
  // This tick's multipliers are the next one's warm start; rows without them start at 0.
  std::sort(warm_next_.begin(), warm_next_.end());
  warm_.swap(warm_next_);
  warm_next_.clear();
}

void SafetyFilter::drop_implied_rows(const std::vector<BarrierAgent>& agents) {
  const std::vector<std::uint64_t>& keys = builder_.row_keys();
  row_keys_.clear();
  std::size_t kept = 0;
  for (std::size_t r = 0; r < rows_.size(); ++r) {
    if (implied_by_discs(rows_[r], agents)) continue;
    rows_[kept++] = rows_[r];
    row_keys_.push_back(keys[r]);
  }
  rows_.resize(kept);
}

double SafetyFilter::warm_multiplier(std::uint64_t key) const {
  if (key == BarrierBuilder::kNoRowKey) return 0.0;
  const auto it = std::lower_bound(warm_.begin(), warm_.end(), std::make_pair(key, 0.0),
                                   [](const auto& a, const auto& b) { return a.first < b.first; });
  return it != warm_.end() && it->first == key ? it->second : 0.0;
}

void SafetyFilter::solve_components(const std::vector<BarrierAgent>& agents, const std::vector<Vec2>& u_hat,
                                    FilterOutput& out) {
  const std::size_t n = agents.size();
  out.u.resize(n);
  out.fallback.assign(n, false);
  out.deferred.assign(n, false);
  out.stats = {};
  if (rows_.capacity() < 16 * n) {  // grown once, not tick by tick
    rows_.reserve(16 * n);
    row_keys_.reserve(16 * n);
    warm_.reserve(16 * n);
    warm_next_.reserve(16 * n);
  }
  movable_.resize(n);
  local_.resize(n);
  // Without a binding row an agent's optimum is its nominal projected into its disc.
  for (std::size_t i = 0; i < n; ++i) {
    const double alpha = std::max(agents[i].max_accel, 0.0);
    movable_[i] = alpha > 0.0;
    out.u[i] = clamp_norm(u_hat[i], alpha);
  }
  builder_.build(agents, rows_);
  drop_implied_rows(agents);
  out.stats.rows = static_cast<int>(rows_.size());
  if (std::none_of(rows_.begin(), rows_.end(), [&](const LinearRow& r) { return r.slack(out.u) < 0.0; }))
    return;

  components_.build(n, rows_, movable_);
  refused_at_.assign(components_.size(), -1);
  refused_u_.clear();
  to_solve_.clear();
  for (std::size_t c = 0; c < components_.size(); ++c) {
    bool violated = false;
    for (std::size_t k = components_.row_begin(c); k < components_.row_end(c) && !violated; ++k)
      violated = rows_[components_.row(k)].slack(out.u) < 0.0;
    if (violated) to_solve_.push_back(c);  // otherwise u_hat is this component's optimum
  }
  // With a budget the small components go first: a crowd's solve must not cost the
  // rest of the fleet its answers. Without one the order is the components' own (the
  // in-process runs' rounding stays as it was).
  deadline_ = SolveDeadline::after(params_.time_budget_s, params_.clock);
  if (deadline_.set())
    std::stable_sort(to_solve_.begin(), to_solve_.end(), [&](std::size_t a, std::size_t b) {
      return components_.agent_count(a) < components_.agent_count(b);
    });
  to_ipopt_.clear();
  for (const std::size_t c : to_solve_) {
    const auto size = static_cast<int>(components_.agent_count(c));
    if (deadline_.passed()) {
      defer_component(agents, c, out);
      continue;
    }
    ++out.stats.qp_solves;
    out.stats.agents_in_qp += size;
    out.stats.largest_component = std::max(out.stats.largest_component, size);
    if (params_.solver == QpSolverKind::Ipopt || components_.agent_count(c) > params_.max_fast_agents) {
      to_ipopt_.push_back(c);
    } else if (const FastOutcome f = solve_fast(agents, u_hat, c, out); f == FastOutcome::Certified) {
      ++out.stats.fast_solves;
    } else if (f == FastOutcome::Infeasible) {
      // Proven infeasible: Ipopt could only fail too (after its iteration limit).
      ++out.stats.fast_infeasible;
      brake_component(agents, c, out);
    } else if (f == FastOutcome::OutOfTime) {
      defer_component(agents, c, out);  // Ipopt, slower still, would not finish either
    } else {
      ++out.stats.fast_rejected;
      to_ipopt_.push_back(c);
    }
  }
  if (to_ipopt_.empty()) return;
  if (deadline_.passed()) {
    for (const std::size_t c : to_ipopt_) defer_component(agents, c, out);
    return;
  }
  const Stopwatch watch;
  solve_with_ipopt(agents, u_hat, out);
  out.stats.ipopt_wall_s += watch.wall_s();
}

void SafetyFilter::extract(const std::vector<BarrierAgent>& agents, const std::vector<Vec2>& u_hat,
                           std::size_t c, QpProblem& qp) {
  qp.u_hat.clear();
  qp.alpha.clear();
  qp.rows.clear();
  for (std::size_t k = components_.agent_begin(c); k < components_.agent_end(c); ++k) {
    const std::size_t i = components_.agent(k);
    local_[i] = static_cast<std::int32_t>(qp.u_hat.size());
    qp.u_hat.push_back(u_hat[i]);
    qp.alpha.push_back(agents[i].max_accel);
  }
  for (std::size_t k = components_.row_begin(c); k < components_.row_end(c); ++k) {
    const LinearRow& r = rows_[components_.row(k)];
    const bool i_moves = movable_[static_cast<std::size_t>(r.i)] != 0;
    const bool j_moves = r.j != kNoAgent && movable_[static_cast<std::size_t>(r.j)] != 0;
    LinearRow lr;
    lr.b = r.b;  // an agent that cannot move has u = 0: its term vanishes
    if (i_moves) {
      lr.i = local_[static_cast<std::size_t>(r.i)];
      lr.ai = r.ai;
      if (j_moves) {
        lr.j = local_[static_cast<std::size_t>(r.j)];
        lr.aj = r.aj;
      }
    } else {
      lr.i = local_[static_cast<std::size_t>(r.j)];
      lr.ai = r.aj;
    }
    qp.rows.push_back(lr);
  }
}

SafetyFilter::FastOutcome SafetyFilter::solve_fast(const std::vector<BarrierAgent>& agents,
                                                   const std::vector<Vec2>& u_hat, std::size_t c, FilterOutput& out) {
  extract(agents, u_hat, c, component_qp_);
  // Warm start: a row's multiplier of the last tick, if it had one. Any start >= 0
  // converges to the same optimum; a good one saves the active-set search. Small
  // components converge in a few iterations from 0 and skip the lookups.
  const bool warm = components_.row_end(c) - components_.row_begin(c) >= kWarmRows;
  fast_lambda_.clear();
  for (std::size_t k = components_.row_begin(c); k < components_.row_end(c); ++k)
    fast_lambda_.push_back(warm ? warm_multiplier(row_keys_[components_.row(k)]) : 0.0);
  const DualNewtonStatus status = fast_.solve(component_qp_, fast_u_, fast_lambda_, deadline_);
  const bool stopped = status == DualNewtonStatus::Converged || status == DualNewtonStatus::Stalled;
  const bool certified = stopped && certify(out);
  // The next tick starts from these multipliers, certified or not: an iteration cut
  // by its limit hands its progress on (Ipopt answers this tick meanwhile), and so
  // does a solve cut by the deadline (its component waits for a later tick).
  if (warm && (stopped || status == DualNewtonStatus::IterationLimit || status == DualNewtonStatus::OutOfTime))
    remember_multipliers(c);
  if (status == DualNewtonStatus::Infeasible) return FastOutcome::Infeasible;
  if (status == DualNewtonStatus::OutOfTime) return FastOutcome::OutOfTime;
  if (!certified) {
    refused_at_[c] = static_cast<std::int64_t>(refused_u_.size());
    refused_u_.insert(refused_u_.end(), fast_u_.begin(), fast_u_.end());
    return FastOutcome::Uncertified;
  }
  write_back(c, fast_u_, 0, out);
  return FastOutcome::Certified;
}

void SafetyFilter::remember_multipliers(std::size_t c) {
  for (std::size_t k = components_.row_begin(c); k < components_.row_end(c); ++k) {
    const double l = fast_lambda_[k - components_.row_begin(c)];
    const std::uint64_t key = row_keys_[components_.row(k)];
    if (l > 0.0 && std::isfinite(l) && key != BarrierBuilder::kNoRowKey) warm_next_.emplace_back(key, l);
  }
}

bool SafetyFilter::certify(FilterOutput& out) {
  const KktReport plain = check_kkt(component_qp_, fast_u_, fast_lambda_);
  if (plain.certified(params_.certificate)) return true;
  // Feasibility is the applied (double) u's; only the distance bound is limited by
  // double's rounding of the rows. Refined in long double, the candidate is certified
  // there, and |u - u*| <= its bound + |u - u_x| (the rounding to double).
  if (!plain.finite || plain.max_violation > params_.certificate.row_violation ||
      plain.max_disc_excess > params_.certificate.disc_excess || plain.min_multiplier < 0.0)
    return false;
  if (!fast_.refine(component_qp_, fast_lambda_, refined_u_, refined_lambda_)) return false;
  KktReport refined = check_kkt_extended(component_qp_, refined_u_, refined_lambda_);
  long double rounding2 = 0.0L;
  for (std::size_t i = 0; i < refined_u_.size(); ++i) {
    const Vec2 applied = refined_u_[i].cast<double>();
    rounding2 += (refined_u_[i] - applied.cast<long double>()).squaredNorm();
    fast_u_[i] = applied;
  }
  refined.distance_bound += static_cast<double>(std::sqrt(rounding2));
  if (!refined.certified(params_.certificate)) return false;
  const KktReport applied = check_kkt(component_qp_, fast_u_, fast_lambda_);
  for (std::size_t r = 0; r < refined_lambda_.size(); ++r) fast_lambda_[r] = static_cast<double>(refined_lambda_[r]);
  const bool certified = applied.max_violation <= params_.certificate.row_violation &&
                         applied.max_disc_excess <= params_.certificate.disc_excess;
  out.stats.fast_refined += certified ? 1 : 0;
  return certified;
}

void SafetyFilter::solve_with_ipopt(const std::vector<BarrierAgent>& agents, const std::vector<Vec2>& u_hat,
                                    FilterOutput& out) {
  // The components are independent, so one call over their union returns each
  // one's optimum and pays Ipopt's per-solve set-up once.
  batch_qp_.u_hat.clear();
  batch_qp_.alpha.clear();
  batch_qp_.rows.clear();
  batch_offset_.clear();
  for (const std::size_t c : to_ipopt_) {
    extract(agents, u_hat, c, component_qp_);
    const auto offset = static_cast<std::int32_t>(batch_qp_.u_hat.size());
    batch_offset_.push_back(static_cast<std::size_t>(offset));
    batch_qp_.u_hat.insert(batch_qp_.u_hat.end(), component_qp_.u_hat.begin(), component_qp_.u_hat.end());
    batch_qp_.alpha.insert(batch_qp_.alpha.end(), component_qp_.alpha.begin(), component_qp_.alpha.end());
    for (LinearRow r : component_qp_.rows) {
      r.i += offset;
      if (r.j != kNoAgent) r.j += offset;
      batch_qp_.rows.push_back(r);
    }
  }
  ++out.stats.ipopt_calls;
  const QpResult all = ipopt_.solve(batch_qp_, deadline_.remaining());
  if (all.out_of_time) {  // not infeasible: unanswered this tick
    for (const std::size_t c : to_ipopt_) defer_component(agents, c, out);
    return;
  }
  out.stats.ipopt_components += static_cast<int>(to_ipopt_.size());
  if (all.success) {
    for (std::size_t k = 0; k < to_ipopt_.size(); ++k) write_back(to_ipopt_[k], all.u, batch_offset_[k], out);
    return;
  }
  // One infeasible component fails the union: solve them one by one, so that only
  // the components without a solution fall back.
  for (std::size_t k = 0; k < to_ipopt_.size(); ++k) {
    const std::size_t c = to_ipopt_[k];
    if (to_ipopt_.size() == 1) {
      fall_back(agents, u_hat, c, &all, batch_offset_[k], out);
      continue;
    }
    extract(agents, u_hat, c, component_qp_);
    ++out.stats.ipopt_calls;
    const QpResult one = ipopt_.solve(component_qp_, deadline_.remaining());
    if (one.success) {
      write_back(c, one.u, 0, out);
    } else if (one.out_of_time || deadline_.passed()) {
      defer_component(agents, c, out);
    } else {
      fall_back(agents, u_hat, c, &one, 0, out);
    }
  }
}

namespace {
/// The largest row violation of u, each scaled by (1 + |b|) as the certificate's
/// tolerance; 0 when every row holds, infinite when u is not finite.
double scaled_violation(const QpProblem& qp, const std::vector<Vec2>& u) {
  double worst = 0.0;
  for (const LinearRow& r : qp.rows) {
    const double v = -r.slack(u) / (1.0 + std::abs(r.b));
    if (!std::isfinite(v)) return std::numeric_limits<double>::infinity();
    worst = std::max(worst, v);
  }
  return worst;
}
}  // namespace

void SafetyFilter::fall_back(const std::vector<BarrierAgent>& agents, const std::vector<Vec2>& u_hat, std::size_t c,
                             const QpResult* ipopt, std::size_t offset, FilterOutput& out) {
  extract(agents, u_hat, c, component_qp_);
  const std::size_t n = component_qp_.u_hat.size();
  // Candidates are ranked by their violation beyond the certificate's tolerance, then
  // by the QP's objective: of those that keep every row, the nearest the nominal.
  const double tol = params_.certificate.row_violation;
  const auto rank = [&](const std::vector<Vec2>& u) {
    double objective = 0.0;
    for (std::size_t k = 0; k < n; ++k) objective += (u[k] - component_qp_.u_hat[k]).squaredNorm();
    return std::make_pair(std::max(0.0, scaled_violation(component_qp_, u) - tol), objective);
  };
  std::vector<Vec2>& braking = fallback_candidates_[0];
  braking.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const BarrierAgent& a = agents[components_.agent(components_.agent_begin(c) + k)];
    braking[k] = braking_acceleration(a.state.velocity, a.max_accel, params_.barrier.dt);
  }
  auto best = rank(braking);
  const std::vector<Vec2>* choice = nullptr;  // braking
  const auto consider = [&](std::vector<Vec2>& u) {
    for (std::size_t k = 0; k < n; ++k) u[k] = clamp_norm(u[k], component_qp_.alpha[k]);
    const auto r = rank(u);
    if (std::isfinite(r.first) && std::isfinite(r.second) && r < best) {
      best = r;
      choice = &u;
    }
  };
  if (refused_at_[c] >= 0) {
    const auto first = refused_u_.begin() + refused_at_[c];
    fallback_candidates_[1].assign(first, first + static_cast<std::ptrdiff_t>(n));
    consider(fallback_candidates_[1]);
  }
  if (ipopt != nullptr && ipopt->iterate.size() >= offset + n) {
    const auto first = ipopt->iterate.begin() + static_cast<std::ptrdiff_t>(offset);
    fallback_candidates_[2].assign(first, first + static_cast<std::ptrdiff_t>(n));
    consider(fallback_candidates_[2]);
  }
  if (choice == nullptr) return brake_component(agents, c, out);
  write_back(c, *choice, 0, out);
  if (best.first == 0.0)
    ++out.stats.feasible_fallbacks;
  else
    ++out.stats.least_violation_fallbacks;
}

void SafetyFilter::write_back(std::size_t c, const std::vector<Vec2>& u, std::size_t offset,
                              FilterOutput& out) const {
  for (std::size_t k = components_.agent_begin(c); k < components_.agent_end(c); ++k)
    out.u[components_.agent(k)] = u[offset + k - components_.agent_begin(c)];
}

void SafetyFilter::brake_component(const std::vector<BarrierAgent>& agents, std::size_t c,
                                   FilterOutput& out) const {
  for (std::size_t k = components_.agent_begin(c); k < components_.agent_end(c); ++k) {
    const std::size_t i = components_.agent(k);
    out.u[i] = braking_acceleration(agents[i].state.velocity, agents[i].max_accel, params_.barrier.dt);
    out.fallback[i] = true;
    ++out.stats.fallbacks;
  }
}

void SafetyFilter::defer_component(const std::vector<BarrierAgent>& agents, std::size_t c,
                                   FilterOutput& out) const {
  ++out.stats.qp_deferred;
  for (std::size_t k = components_.agent_begin(c); k < components_.agent_end(c); ++k) {
    const std::size_t i = components_.agent(k);
    out.u[i] = braking_acceleration(agents[i].state.velocity, agents[i].max_accel, params_.barrier.dt);
    out.deferred[i] = true;
    ++out.stats.agents_deferred;
  }
}

FilterOutput SafetyFilter::filter_monolithic(const std::vector<BarrierAgent>& agents,
                                             const std::vector<Vec2>& u_hat, bool all_pairs) {
  const std::size_t n = agents.size();
  FilterOutput out{u_hat, std::vector<bool>(n, false), {}, std::vector<bool>(n, false)};
  if (all_pairs)
    builder_.build_all_pairs(agents, rows_);
  else
    builder_.build(agents, rows_);
  out.stats.rows = static_cast<int>(rows_.size());
  QpProblem qp;
  qp.u_hat = u_hat;
  for (const BarrierAgent& a : agents) qp.alpha.push_back(a.max_accel);
  qp.rows = rows_;
  out.stats.qp_solves = 1;
  out.stats.agents_in_qp = out.stats.largest_component = static_cast<int>(n);
  out.stats.ipopt_calls = out.stats.ipopt_components = 1;
  const QpResult res = ipopt_.solve(qp);
  if (res.success) {
    out.u = res.u;
    return out;
  }
  for (std::size_t i = 0; i < n; ++i) {
    out.u[i] = braking_acceleration(agents[i].state.velocity, agents[i].max_accel, params_.barrier.dt);
    out.fallback[i] = true;
    ++out.stats.fallbacks;
  }
  return out;
}

}  // namespace fleet
