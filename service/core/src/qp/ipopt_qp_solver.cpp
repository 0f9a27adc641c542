// IpoptQpSolver: the safety-filter QP as an Ipopt TNLP.
//
// Variables x[2k], x[2k+1] = u_k (n = 2N). Constraints (m = rows + N):
//   g_r       = a_i . u_i + a_j . u_j        in [-inf, b]         (linear rows)
//   g_{R + k} = ||u_k||^2                    in [-inf, alpha_k^2] (norm rows)
// Variable bounds [-alpha_k, alpha_k] per component are implied by the norm
// rows; they are given to Ipopt anyway because they keep the iterates bounded.
// The Hessian of the Lagrangian is diagonal:
//   d2L/du_k^2 = 2 * obj_factor + 2 * lambda_{R + k}   (both components).
#include "fleet/qp/ipopt_qp_solver.hpp"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <exception>
#include <limits>
#include <mutex>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace fleet {
namespace {

using Ipopt::Index;
using Ipopt::Number;

/// Ipopt treats any bound at or beyond nlp_{lower,upper}_bound_inf as absent.
constexpr double kIpoptInfinityOption = 1e19;
constexpr double kInfiniteBound = 2e19;

/// MUMPS (sequential build, as used by Ipopt 3.11) keeps process-global state:
/// only one factorisation may be alive at a time. Every interaction with an
/// IpoptApplication that may create or destroy a linear solver goes through
/// this lock.
std::mutex& ipopt_mutex() {
  static std::mutex mutex;
  return mutex;
}

const char* status_name(Ipopt::ApplicationReturnStatus status) {
  switch (status) {
    case Ipopt::Solve_Succeeded: return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates: return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop: return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found: return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed: return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition: return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option: return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected: return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception: return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown: return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory: return "Insufficient_Memory";
    case Ipopt::Internal_Error: return "Internal_Error";
  }
  return "Unknown_Ipopt_Status";
}

/// A row after validation: j == kNoAgent or j != i (a row naming the same
/// agent twice is folded into a single-agent row so that the Jacobian never
/// holds duplicate entries).
struct Row {
  std::size_t i = 0;
  Vec2 ai{0.0, 0.0};
  bool has_j = false;
  std::size_t j = 0;
  Vec2 aj{0.0, 0.0};
  double b = 0.0;
};

/// Checks sizes, indices and finiteness. Returns an empty string when the
/// problem is well formed, else a description of the first defect.
std::string validate(const QpProblem& problem, std::vector<Row>& rows) {
  const std::size_t n_agents = problem.u_hat.size();
  if (problem.alpha.size() != n_agents) {
    std::ostringstream out;
    out << "alpha has " << problem.alpha.size() << " entries for " << n_agents << " agents";
    return out.str();
  }
  for (std::size_t k = 0; k < n_agents; ++k) {
    if (!is_finite(problem.u_hat[k])) return "u_hat[" + std::to_string(k) + "] is not finite";
    const double alpha = problem.alpha[k];
    if (!std::isfinite(alpha) || alpha < 0.0) {
      return "alpha[" + std::to_string(k) + "] is not a finite non-negative number";
    }
  }
  rows.clear();
  rows.reserve(problem.rows.size());
  const auto n = static_cast<std::int64_t>(n_agents);
  for (std::size_t r = 0; r < problem.rows.size(); ++r) {
    const LinearRow& in = problem.rows[r];
    const std::string where = "row " + std::to_string(r);
    if (in.i < 0 || in.i >= n) return where + ": agent i out of range";
    if (in.j != kNoAgent && (in.j < 0 || in.j >= n)) return where + ": agent j out of range";
    if (!is_finite(in.ai) || !std::isfinite(in.b)) return where + ": non-finite coefficient";
    Row row;
    row.i = static_cast<std::size_t>(in.i);
    row.ai = in.ai;
    row.b = in.b;
    if (in.j != kNoAgent) {
      if (!is_finite(in.aj)) return where + ": non-finite coefficient";
      if (in.j == in.i) {
        row.ai += in.aj;
      } else {
        row.has_j = true;
        row.j = static_cast<std::size_t>(in.j);
        row.aj = in.aj;
      }
    }
    rows.push_back(row);
  }
  return {};
}

class QpTnlp final : public Ipopt::TNLP {
 public:
  QpTnlp(const QpProblem& problem, const std::vector<Row>& rows)
      : problem_(problem), rows_(rows) {}

  bool finalized() const { return finalized_; }
  const std::vector<double>& x() const { return x_; }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    const auto agents = static_cast<Index>(problem_.u_hat.size());
    n = 2 * agents;
    m = static_cast<Index>(rows_.size()) + agents;
    Index nnz = 2 * agents;  // norm rows
    for (const Row& row : rows_) nnz += row.has_j ? 4 : 2;
    nnz_jac_g = nnz;
    nnz_h_lag = 2 * agents;
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    const std::size_t agents = problem_.u_hat.size();
    if (static_cast<std::size_t>(n) != 2 * agents) return false;
    if (static_cast<std::size_t>(m) != rows_.size() + agents) return false;
    for (std::size_t k = 0; k < agents; ++k) {
      const double alpha = problem_.alpha[k];
      x_l[2 * k] = x_l[2 * k + 1] = -alpha;
      x_u[2 * k] = x_u[2 * k + 1] = alpha;
    }
    for (std::size_t r = 0; r < rows_.size(); ++r) {
      g_l[r] = -kInfiniteBound;
      g_u[r] = rows_[r].b;
    }
    for (std::size_t k = 0; k < agents; ++k) {
      g_l[rows_.size() + k] = -kInfiniteBound;
      g_u[rows_.size() + k] = problem_.alpha[k] * problem_.alpha[k];
    }
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_l,
                          Number* z_u, Index m, bool init_lambda, Number* lambda) override {
    if (init_x) {
      for (std::size_t k = 0; k < problem_.u_hat.size(); ++k) {
        Vec2 start = problem_.u_hat[k];
        const double norm = start.norm();
        const double alpha = problem_.alpha[k];
        if (norm > alpha) start *= (norm > 0.0 ? alpha / norm : 0.0);
        x[2 * k] = start.x();
        x[2 * k + 1] = start.y();
      }
    }
    // Only asked for with warm_start_init_point; there is no previous dual
    // solution for an unrelated problem, so zeros (Ipopt pushes them positive).
    if (init_z) {
      std::fill(z_l, z_l + n, 0.0);
      std::fill(z_u, z_u + n, 0.0);
    }
    if (init_lambda) std::fill(lambda, lambda + m, 0.0);
    return true;
  }

  bool eval_f(Index /*n*/, const Number* x, bool /*new_x*/, Number& obj_value) override {
    double sum = 0.0;
    for (std::size_t k = 0; k < problem_.u_hat.size(); ++k) {
      const double dx = x[2 * k] - problem_.u_hat[k].x();
      const double dy = x[2 * k + 1] - problem_.u_hat[k].y();
      sum += dx * dx + dy * dy;
    }
    obj_value = sum;
    return true;
  }

  bool eval_grad_f(Index /*n*/, const Number* x, bool /*new_x*/, Number* grad_f) override {
    for (std::size_t k = 0; k < problem_.u_hat.size(); ++k) {
      grad_f[2 * k] = 2.0 * (x[2 * k] - problem_.u_hat[k].x());
      grad_f[2 * k + 1] = 2.0 * (x[2 * k + 1] - problem_.u_hat[k].y());
    }
    return true;
  }

  bool eval_g(Index /*n*/, const Number* x, bool /*new_x*/, Index /*m*/, Number* g) override {
    for (std::size_t r = 0; r < rows_.size(); ++r) {
      const Row& row = rows_[r];
      double value = row.ai.x() * x[2 * row.i] + row.ai.y() * x[2 * row.i + 1];
      if (row.has_j) value += row.aj.x() * x[2 * row.j] + row.aj.y() * x[2 * row.j + 1];
      g[r] = value;
    }
    for (std::size_t k = 0; k < problem_.u_hat.size(); ++k) {
      g[rows_.size() + k] = x[2 * k] * x[2 * k] + x[2 * k + 1] * x[2 * k + 1];
    }
    return true;
  }

  bool eval_jac_g(Index /*n*/, const Number* x, bool /*new_x*/, Index /*m*/, Index nele_jac,
                  Index* i_row, Index* j_col, Number* values) override {
    Index e = 0;
    if (values == nullptr) {
      for (std::size_t r = 0; r < rows_.size(); ++r) {
        const Row& row = rows_[r];
        const auto rr = static_cast<Index>(r);
        i_row[e] = rr; j_col[e++] = static_cast<Index>(2 * row.i);
        i_row[e] = rr; j_col[e++] = static_cast<Index>(2 * row.i + 1);
        if (row.has_j) {
          i_row[e] = rr; j_col[e++] = static_cast<Index>(2 * row.j);
          i_row[e] = rr; j_col[e++] = static_cast<Index>(2 * row.j + 1);
        }
      }
      for (std::size_t k = 0; k < problem_.u_hat.size(); ++k) {
        const auto rr = static_cast<Index>(rows_.size() + k);
        i_row[e] = rr; j_col[e++] = static_cast<Index>(2 * k);
        i_row[e] = rr; j_col[e++] = static_cast<Index>(2 * k + 1);
      }
    } else {
      for (const Row& row : rows_) {
        values[e++] = row.ai.x();
        values[e++] = row.ai.y();
        if (row.has_j) {
          values[e++] = row.aj.x();
          values[e++] = row.aj.y();
        }
      }
      for (std::size_t k = 0; k < problem_.u_hat.size(); ++k) {
        values[e++] = 2.0 * x[2 * k];
        values[e++] = 2.0 * x[2 * k + 1];
      }
    }
    return e == nele_jac;
  }

  bool eval_h(Index n, const Number* /*x*/, bool /*new_x*/, Number obj_factor, Index /*m*/,
              const Number* lambda, bool /*new_lambda*/, Index nele_hess, Index* i_row,
              Index* j_col, Number* values) override {
    if (nele_hess != n) return false;
    if (values == nullptr) {
      for (Index e = 0; e < n; ++e) {
        i_row[e] = e;
        j_col[e] = e;
      }
      return true;
    }
    const std::size_t first_norm_row = rows_.size();
    for (std::size_t k = 0; k < problem_.u_hat.size(); ++k) {
      const double lambda_norm = lambda != nullptr ? lambda[first_norm_row + k] : 0.0;
      const double diag = 2.0 * obj_factor + 2.0 * lambda_norm;
      values[2 * k] = diag;
      values[2 * k + 1] = diag;
    }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn /*status*/, Index n, const Number* x,
                         const Number* /*z_l*/, const Number* /*z_u*/, Index /*m*/,
                         const Number* /*g*/, const Number* /*lambda*/, Number /*obj_value*/,
                         const Ipopt::IpoptData* /*ip_data*/,
                         Ipopt::IpoptCalculatedQuantities* /*ip_cq*/) override {
    if (x != nullptr && n >= 0) {
      x_.assign(x, x + n);
      finalized_ = true;
    }
  }

 private:
  const QpProblem& problem_;
  const std::vector<Row>& rows_;
  std::vector<double> x_;
  bool finalized_ = false;
};

/// Largest violation of u over rows (-slack) and norm bounds (||u_k|| - alpha_k),
/// clamped at zero.
double max_violation(const QpProblem& problem, const std::vector<Vec2>& u) {
  double worst = 0.0;
  for (const LinearRow& row : problem.rows) worst = std::max(worst, -row.slack(u));
  for (std::size_t k = 0; k < u.size(); ++k) {
    worst = std::max(worst, u[k].norm() - problem.alpha[k]);
  }
  return worst;
}

}  // namespace

struct IpoptQpSolver::Impl {
  IpoptQpOptions options;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  Ipopt::ApplicationReturnStatus init_status = Ipopt::Internal_Error;
};

IpoptQpSolver::IpoptQpSolver(IpoptQpOptions options) : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  std::lock_guard<std::mutex> lock(ipopt_mutex());
  impl_->app = new Ipopt::IpoptApplication();
  Ipopt::SmartPtr<Ipopt::OptionsList> opts = impl_->app->Options();
  opts->SetIntegerValue("print_level", 0);
  opts->SetStringValue("sb", "yes");
  opts->SetNumericValue("tol", options.tolerance);
  opts->SetNumericValue("constr_viol_tol", options.constraint_tolerance);
  opts->SetIntegerValue("max_iter", options.max_iterations);
  opts->SetStringValue("mu_strategy", "adaptive");
  opts->SetStringValue("hessian_approximation", "exact");
  // The problem is a convex QCQP, for which Mehrotra's predictor-corrector
  // needs ~40% fewer iterations (200 agents: ~15 instead of ~25, about half the
  // CPU time) with the same optimum. Price: it has no line search and hence no
  // restoration phase, so an infeasible problem runs to max_iter and reports
  // Maximum_Iterations_Exceeded instead of Infeasible_Problem_Detected.
  opts->SetStringValue("mehrotra_algorithm", "yes");
  // Ipopt relaxes every bound by bound_relax_factor * max(1, |bound|) (1e-8)
  // before solving; with large |b| or a squared norm bound of a small alpha
  // the relaxed optimum then fails feasibility_check. Without the relaxation
  // the result is feasible up to constr_viol_tol on g.
  opts->SetNumericValue("bound_relax_factor", 0.0);
  opts->SetNumericValue("nlp_lower_bound_inf", -kIpoptInfinityOption);
  opts->SetNumericValue("nlp_upper_bound_inf", kIpoptInfinityOption);
  // An empty stream instead of the default "ipopt.opt": a stray options file
  // in the working directory must not change the filter's behaviour.
  std::istringstream no_options_file;
  impl_->init_status = impl_->app->Initialize(no_options_file);
}

IpoptQpSolver::~IpoptQpSolver() {
  // Releasing the application may release a MUMPS instance.
  std::lock_guard<std::mutex> lock(ipopt_mutex());
  impl_->app = nullptr;
}

QpResult IpoptQpSolver::solve(const QpProblem& problem, double max_cpu_s) {
  QpResult result;
  std::vector<Row> rows;
  const std::string defect = validate(problem, rows);
  if (!defect.empty()) {
    result.status = std::string(status_name(Ipopt::Invalid_Problem_Definition)) + ": " + defect;
    result.max_violation = std::numeric_limits<double>::infinity();
    return result;
  }
  if (problem.u_hat.empty()) {
    result.success = true;
    result.status = "Empty_Problem";
    return result;
  }
  if (impl_->init_status != Ipopt::Solve_Succeeded) {
    result.status = std::string("Initialize: ") + status_name(impl_->init_status);
    result.max_violation = std::numeric_limits<double>::infinity();
    return result;
  }

  Ipopt::SmartPtr<QpTnlp> tnlp = new QpTnlp(problem, rows);
  Ipopt::ApplicationReturnStatus status = Ipopt::Internal_Error;
  {
    std::lock_guard<std::mutex> lock(ipopt_mutex());
    try {
      Ipopt::SmartPtr<Ipopt::TNLP> as_tnlp = Ipopt::GetRawPtr(tnlp);
      // Read again by every OptimizeTNLP; 1e20 is Ipopt's own default (no limit).
      impl_->app->Options()->SetNumericValue("max_cpu_time",
                                             std::isfinite(max_cpu_s) ? std::max(max_cpu_s, 1e-6) : 1e20);
      status = impl_->app->OptimizeTNLP(as_tnlp);
      Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = impl_->app->Statistics();
      if (Ipopt::IsValid(stats)) result.iterations = stats->IterationCount();
    } catch (const std::exception& e) {
      result.status = std::string(status_name(Ipopt::NonIpopt_Exception_Thrown)) + ": " + e.what();
      result.max_violation = std::numeric_limits<double>::infinity();
      return result;
    } catch (...) {
      result.status = status_name(Ipopt::Unrecoverable_Exception);
      result.max_violation = std::numeric_limits<double>::infinity();
      return result;
    }
  }
  result.status = status_name(status);
  result.out_of_time = status == Ipopt::Maximum_CpuTime_Exceeded;

  const std::size_t agents = problem.u_hat.size();
  const std::vector<double>& x = tnlp->x();
  bool finite = tnlp->finalized() && x.size() == 2 * agents;
  for (std::size_t e = 0; finite && e < x.size(); ++e) finite = std::isfinite(x[e]);
  if (!finite) {
    result.max_violation = std::numeric_limits<double>::infinity();
    return result;
  }
  std::vector<Vec2> u(agents);
  for (std::size_t k = 0; k < agents; ++k) u[k] = Vec2(x[2 * k], x[2 * k + 1]);
  result.max_violation = max_violation(problem, u);
  result.iterate = u;

  const bool converged =
      status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level;
  if (converged && result.max_violation <= impl_->options.feasibility_check) {
    result.success = true;
    result.u = std::move(u);
  }
  return result;
}

}  // namespace fleet
