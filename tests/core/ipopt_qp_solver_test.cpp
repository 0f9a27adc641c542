#include "fleet/qp/ipopt_qp_solver.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <random>
#include <thread>
#include <vector>

#include "qp_test_support.hpp"

namespace fleet {
namespace {

using test::dykstra;
using test::objective;
using test::pair_row;
using test::random_problem;
using test::single_row;
using test::violation;

constexpr double kFeasTol = 1e-6;

void expect_failure_shape(const QpResult& r) {
  EXPECT_FALSE(r.success);
  EXPECT_TRUE(r.u.empty());
  EXPECT_FALSE(r.status.empty());
  EXPECT_FALSE(std::isnan(r.max_violation));
  EXPECT_GE(r.max_violation, 0.0);
}

/// Independent optimality check: with the active set read off u, solve
/// G^T lambda = 2 (u_hat - u) in the least-squares sense and require a small
/// residual and lambda >= 0. Together with feasibility this is the KKT system
/// of the convex QP, i.e. global optimality.
void expect_kkt(const QpProblem& p, const std::vector<Vec2>& u) {
  const std::size_t n = 2 * u.size();
  constexpr double kActive = 1e-5;
  std::vector<Eigen::VectorXd> gradients;
  for (const LinearRow& row : p.rows) {
    if (row.slack(u) > kActive) continue;
    Eigen::VectorXd g = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
    g.segment<2>(2 * row.i) += row.ai;
    if (row.j != kNoAgent) g.segment<2>(2 * row.j) += row.aj;
    gradients.push_back(g);
  }
  for (std::size_t k = 0; k < u.size(); ++k) {
    if (p.alpha[k] - u[k].norm() > kActive || u[k].norm() == 0.0) continue;
    Eigen::VectorXd g = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
    g.segment<2>(static_cast<Eigen::Index>(2 * k)) = u[k] / u[k].norm();
    gradients.push_back(g);
  }
  Eigen::VectorXd rhs(static_cast<Eigen::Index>(n));
  for (std::size_t k = 0; k < u.size(); ++k) {
    rhs.segment<2>(static_cast<Eigen::Index>(2 * k)) = 2.0 * (p.u_hat[k] - u[k]);
  }
  if (gradients.empty()) {
    EXPECT_LT(rhs.norm(), 1e-5) << "no active constraint but u != u_hat";
    return;
  }
  Eigen::MatrixXd gt(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(gradients.size()));
  for (std::size_t c = 0; c < gradients.size(); ++c) gt.col(static_cast<Eigen::Index>(c)) = gradients[c];
  const Eigen::VectorXd lambda = gt.colPivHouseholderQr().solve(rhs);
  EXPECT_LT((gt * lambda - rhs).norm(), 1e-5) << "stationarity fails";
  EXPECT_GT(lambda.minCoeff(), -1e-5) << "a multiplier is negative";
}

TEST(IpoptQpSolverTest, EmptyProblemSucceeds) {
  IpoptQpSolver solver;
  const QpResult r = solver.solve(QpProblem{});
  EXPECT_TRUE(r.success);
  EXPECT_TRUE(r.u.empty());
  EXPECT_EQ(r.iterations, 0);
  EXPECT_EQ(r.max_violation, 0.0);
}

TEST(IpoptQpSolverTest, FeasibleNominalIsReturnedUnchanged) {
  QpProblem p;
  p.u_hat = {Vec2(0.3, -0.2), Vec2(-0.5, 0.4)};
  p.alpha = {1.0, 1.0};
  p.rows.push_back(single_row(0, Vec2(1.0, 0.0), 2.0));                   // slack 1.7
  p.rows.push_back(pair_row(0, Vec2(0.0, 1.0), 1, Vec2(1.0, 1.0), 1.0));  // slack 1.3
  IpoptQpSolver solver;
  const QpResult r = solver.solve(p);
  ASSERT_TRUE(r.success) << r.status;
  ASSERT_EQ(r.u.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_NEAR(r.u[k].x(), p.u_hat[k].x(), 1e-6);
    EXPECT_NEAR(r.u[k].y(), p.u_hat[k].y(), 1e-6);
  }
  EXPECT_EQ(r.status, "Solve_Succeeded");
  EXPECT_GT(r.iterations, 0);
  EXPECT_LE(r.max_violation, kFeasTol);
}

TEST(IpoptQpSolverTest, SingleRowProjectsOntoHalfPlane) {
  // u_x + u_y <= 1 from (2, 1): excess 2, |a|^2 = 2, so u = (2,1) - (1,1) = (1, 0).
  QpProblem p;
  p.u_hat = {Vec2(2.0, 1.0)};
  p.alpha = {10.0};
  p.rows.push_back(single_row(0, Vec2(1.0, 1.0), 1.0));
  IpoptQpSolver solver;
  const QpResult r = solver.solve(p);
  ASSERT_TRUE(r.success) << r.status;
  EXPECT_NEAR(r.u[0].x(), 1.0, 1e-6);
  EXPECT_NEAR(r.u[0].y(), 0.0, 1e-6);
  EXPECT_LE(r.max_violation, kFeasTol);
}

TEST(IpoptQpSolverTest, NormBoundScalesOntoDisc) {
  QpProblem p;
  p.u_hat = {Vec2(3.0, 4.0)};
  p.alpha = {1.0};
  IpoptQpSolver solver;
  const QpResult r = solver.solve(p);
  ASSERT_TRUE(r.success) << r.status;
  EXPECT_NEAR(r.u[0].x(), 0.6, 1e-6);
  EXPECT_NEAR(r.u[0].y(), 0.8, 1e-6);
}

TEST(IpoptQpSolverTest, PairRowSharesCorrectionEqually) {
  // -n.(u_0 - u_1) <= b with n = (0.6, 0.8). At u_hat: -n.(u_0 - u_1) =
  // -n.(-1.4, -1.2) = 0.84 + 0.96 = 1.8, b = 0.8, violation 1.0. The row's
  // gradient (-n, n) has squared norm 2, so u_0 += 0.5 n and u_1 -= 0.5 n.
  const Vec2 n(0.6, 0.8);
  QpProblem p;
  p.u_hat = {Vec2(-0.7, -0.5), Vec2(0.7, 0.7)};
  p.alpha = {5.0, 5.0};
  p.rows.push_back(pair_row(0, -n, 1, n, 0.8));
  IpoptQpSolver solver;
  const QpResult r = solver.solve(p);
  ASSERT_TRUE(r.success) << r.status;
  EXPECT_NEAR(r.u[0].x(), -0.7 + 0.3, 1e-6);
  EXPECT_NEAR(r.u[0].y(), -0.5 + 0.4, 1e-6);
  EXPECT_NEAR(r.u[1].x(), 0.7 - 0.3, 1e-6);
  EXPECT_NEAR(r.u[1].y(), 0.7 - 0.4, 1e-6);
  EXPECT_NEAR(r.u[0].x() + r.u[1].x(), 0.0, 1e-6);  // equal and opposite corrections
}

TEST(IpoptQpSolverTest, RowNamingTheSameAgentTwiceIsFolded) {
  // (1,0).u + (0,1).u <= 1 is the half-plane of SingleRowProjectsOntoHalfPlane.
  QpProblem p;
  p.u_hat = {Vec2(2.0, 1.0)};
  p.alpha = {10.0};
  p.rows.push_back(pair_row(0, Vec2(1.0, 0.0), 0, Vec2(0.0, 1.0), 1.0));
  IpoptQpSolver solver;
  const QpResult r = solver.solve(p);
  ASSERT_TRUE(r.success) << r.status;
  EXPECT_NEAR(r.u[0].x(), 1.0, 1e-6);
  EXPECT_NEAR(r.u[0].y(), 0.0, 1e-6);
}

TEST(IpoptQpSolverTest, RandomInstancesSatisfyKkt) {
  std::mt19937 rng(20240611);
  IpoptQpSolver solver;
  for (int trial = 0; trial < 5; ++trial) {
    SCOPED_TRACE(trial);
    const QpProblem p = random_problem(rng, 30, 60);
    const QpResult r = solver.solve(p);
    ASSERT_TRUE(r.success) << r.status;
    ASSERT_EQ(r.u.size(), p.u_hat.size());
    EXPECT_LE(violation(p, r.u), kFeasTol);
    EXPECT_NEAR(r.max_violation, violation(p, r.u), 1e-12);
    expect_kkt(p, r.u);

    // Probe: no small random step that stays feasible lowers the objective.
    std::normal_distribution<double> gauss(0.0, 1.0);
    const double f0 = objective(p, r.u);
    const double v0 = violation(p, r.u);
    for (int probe = 0; probe < 200; ++probe) {
      std::vector<Vec2> v = r.u;
      for (Vec2& w : v) w += 1e-3 * Vec2(gauss(rng), gauss(rng));
      if (violation(p, v) > std::max(v0, 1e-9)) continue;
      EXPECT_GE(objective(p, v), f0 - 1e-9);
    }
  }
}

TEST(IpoptQpSolverTest, MatchesDykstraOnSmallInstances) {
  std::mt19937 rng(7);
  IpoptQpSolver solver;
  for (int trial = 0; trial < 6; ++trial) {
    SCOPED_TRACE(trial);
    const QpProblem p = random_problem(rng, 3, 4);
    const QpResult r = solver.solve(p);
    ASSERT_TRUE(r.success) << r.status;
    const std::vector<Vec2> reference = dykstra(p);
    ASSERT_LE(violation(p, reference), 1e-9);
    for (std::size_t k = 0; k < 3; ++k) {
      EXPECT_NEAR(r.u[k].x(), reference[k].x(), 1e-5);
      EXPECT_NEAR(r.u[k].y(), reference[k].y(), 1e-5);
    }
    EXPECT_NEAR(objective(p, r.u), objective(p, reference), 1e-6);
  }
}

TEST(IpoptQpSolverTest, LargeRandomInstanceSatisfiesKkt) {
  std::mt19937 rng(99);
  const QpProblem p = random_problem(rng, 200, 400);
  IpoptQpSolver solver;
  const QpResult r = solver.solve(p);
  ASSERT_TRUE(r.success) << r.status;
  EXPECT_LE(violation(p, r.u), kFeasTol);
  expect_kkt(p, r.u);
  RecordProperty("iterations", r.iterations);
}

TEST(IpoptQpSolverTest, SolverIsReusableAcrossProblems) {
  IpoptQpSolver solver;
  QpProblem disc;
  disc.u_hat = {Vec2(3.0, 4.0)};
  disc.alpha = {1.0};
  QpProblem plane;
  plane.u_hat = {Vec2(2.0, 1.0), Vec2(0.0, 0.0)};
  plane.alpha = {10.0, 1.0};
  plane.rows.push_back(single_row(0, Vec2(1.0, 1.0), 1.0));
  for (int round = 0; round < 3; ++round) {
    const QpResult a = solver.solve(disc);
    ASSERT_TRUE(a.success) << a.status;
    EXPECT_NEAR(a.u[0].x(), 0.6, 1e-6);
    const QpResult b = solver.solve(plane);
    ASSERT_TRUE(b.success) << b.status;
    EXPECT_NEAR(b.u[0].x(), 1.0, 1e-6);
    EXPECT_NEAR(b.u[1].norm(), 0.0, 1e-6);
  }
}

TEST(IpoptQpSolverTest, ConcurrentSolvesAreSerialisedAndCorrect) {
  IpoptQpSolver shared;
  QpProblem p;
  p.u_hat = {Vec2(3.0, 4.0), Vec2(2.0, 1.0)};
  p.alpha = {1.0, 10.0};
  p.rows.push_back(single_row(1, Vec2(1.0, 1.0), 1.0));
  std::vector<int> ok(8, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&, t] {
      IpoptQpSolver own;  // half the threads use their own application
      IpoptQpSolver& solver = (t % 2 == 0) ? shared : own;
      int good = 0;
      for (int k = 0; k < 5; ++k) {
        const QpResult r = solver.solve(p);
        if (r.success && std::abs(r.u[0].x() - 0.6) < 1e-6 && std::abs(r.u[1].x() - 1.0) < 1e-6 &&
            std::abs(r.u[1].y()) < 1e-6) {
          ++good;
        }
      }
      ok[static_cast<std::size_t>(t)] = good;
    });
  }
  for (std::thread& th : threads) th.join();
  for (int good : ok) EXPECT_EQ(good, 5);
}

TEST(IpoptQpSolverTest, InfeasibleRowsReportFailure) {
  // u_x >= 2 written as -u_x <= -2, with ||u|| <= 1.
  QpProblem p;
  p.u_hat = {Vec2(0.0, 0.0)};
  p.alpha = {1.0};
  p.rows.push_back(single_row(0, Vec2(-1.0, 0.0), -2.0));
  IpoptQpSolver solver;
  const QpResult r = solver.solve(p);
  expect_failure_shape(r);
  EXPECT_NE(r.status, "Solve_Succeeded");
  EXPECT_GT(r.max_violation, 0.5);

  // The application is still usable afterwards.
  QpProblem disc;
  disc.u_hat = {Vec2(3.0, 4.0)};
  disc.alpha = {1.0};
  const QpResult after = solver.solve(disc);
  ASSERT_TRUE(after.success) << after.status;
  EXPECT_NEAR(after.u[0].y(), 0.8, 1e-6);
}

TEST(IpoptQpSolverTest, NonFiniteInputIsRejected) {
  IpoptQpSolver solver;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();

  QpProblem p;
  p.u_hat = {Vec2(nan, 0.0)};
  p.alpha = {1.0};
  expect_failure_shape(solver.solve(p));

  p.u_hat = {Vec2(0.0, 0.0)};
  p.alpha = {nan};
  expect_failure_shape(solver.solve(p));

  p.alpha = {1.0};
  p.rows.push_back(single_row(0, Vec2(1.0, 0.0), inf));
  expect_failure_shape(solver.solve(p));

  p.rows = {single_row(0, Vec2(nan, 0.0), 1.0)};
  expect_failure_shape(solver.solve(p));
}

TEST(IpoptQpSolverTest, MalformedProblemIsRejected) {
  IpoptQpSolver solver;
  QpProblem p;
  p.u_hat = {Vec2(0.0, 0.0), Vec2(1.0, 0.0)};
  p.alpha = {1.0};  // size mismatch
  expect_failure_shape(solver.solve(p));

  p.alpha = {1.0, -1.0};  // negative bound
  expect_failure_shape(solver.solve(p));

  p.alpha = {1.0, 1.0};
  p.rows = {pair_row(0, Vec2(1.0, 0.0), 2, Vec2(1.0, 0.0), 1.0)};  // j out of range
  expect_failure_shape(solver.solve(p));

  p.rows = {single_row(-1, Vec2(1.0, 0.0), 1.0)};  // i out of range
  expect_failure_shape(solver.solve(p));
}

}  // namespace
}  // namespace fleet
