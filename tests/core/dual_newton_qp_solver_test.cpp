#include "fleet/qp/dual_newton_qp_solver.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "fleet/qp/ipopt_qp_solver.hpp"
#include "fleet/qp/kkt_certificate.hpp"
#include "qp_test_support.hpp"

namespace fleet {
namespace {

using test::dykstra;
using test::pair_row;
using test::random_problem;
using test::single_row;
using test::violation;

/// The fast path's acceptance test (SafetyFilterParams::certificate).
const KktTolerances kCertified{1e-9, 1e-12, 1e-6};

struct Solved {
  DualNewtonStatus status;
  std::vector<Vec2> u;
  std::vector<double> lambda;
  KktReport kkt;
  int iterations;
};

Solved solve(const QpProblem& p, std::vector<double> lambda = {}) {
  DualNewtonQpSolver solver;
  Solved s;
  s.lambda = std::move(lambda);
  s.status = solver.solve(p, s.u, s.lambda);
  s.iterations = solver.iterations();
  if (s.status != DualNewtonStatus::Invalid) s.kkt = check_kkt(p, s.u, s.lambda);
  return s;
}

double max_difference(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  double d = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) d = std::max(d, (a[k] - b[k]).norm());
  return d;
}

TEST(DualNewtonQpSolver, SingleRowProjectsOntoTheHalfPlane) {
  // u_x + u_y <= 1 from (2, 1): excess 2, |a|^2 = 2, so u = (1, 0) and lambda = 1
  // (objective 1/2 |u - u_hat|^2: u = u_hat - lambda a).
  QpProblem p;
  p.u_hat = {Vec2(2.0, 1.0)};
  p.alpha = {10.0};
  p.rows = {single_row(0, Vec2(1.0, 1.0), 1.0)};
  const Solved s = solve(p);
  ASSERT_EQ(s.status, DualNewtonStatus::Converged);
  EXPECT_NEAR(s.u[0].x(), 1.0, 1e-12);
  EXPECT_NEAR(s.u[0].y(), 0.0, 1e-12);
  EXPECT_NEAR(s.lambda[0], 1.0, 1e-12);
  EXPECT_TRUE(s.kkt.certified(kCertified));
}

TEST(DualNewtonQpSolver, PairRowSharesTheCorrectionEqually) {
  // As IpoptQpSolverTest.PairRowSharesCorrectionEqually: violation 1, |grad|^2 = 2.
  const Vec2 n(0.6, 0.8);
  QpProblem p;
  p.u_hat = {Vec2(-0.7, -0.5), Vec2(0.7, 0.7)};
  p.alpha = {5.0, 5.0};
  p.rows = {pair_row(0, -n, 1, n, 0.8)};
  const Solved s = solve(p);
  ASSERT_EQ(s.status, DualNewtonStatus::Converged);
  EXPECT_NEAR((s.u[0] - Vec2(-0.4, -0.1)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((s.u[1] - Vec2(0.4, 0.3)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(s.lambda[0], 0.5, 1e-12);
}

TEST(DualNewtonQpSolver, DiscAndRowActiveTogetherMeetAtTheCorner) {
  // min |u - (2, 2)| with u_x <= 0.5 and |u| <= 1: the projection onto the circle
  // (0.71, 0.71) breaks the row and the foot on the line (0.5, 2) leaves the disc,
  // so the optimum is their corner (0.5, sqrt(0.75)).
  QpProblem p;
  p.u_hat = {Vec2(2.0, 2.0)};
  p.alpha = {1.0};
  p.rows = {single_row(0, Vec2(1.0, 0.0), 0.5)};
  const Solved s = solve(p);
  ASSERT_EQ(s.status, DualNewtonStatus::Converged);
  EXPECT_NEAR(s.u[0].x(), 0.5, 1e-12);
  EXPECT_NEAR(s.u[0].y(), std::sqrt(0.75), 1e-12);
  EXPECT_GT(s.lambda[0], 0.0);
  EXPECT_TRUE(s.kkt.certified(kCertified));
}

TEST(DualNewtonQpSolver, RowParallelToTheActiveDiscHasNonUniqueMultipliers) {
  // u_hat = (3, 0), |u| <= 1, u_x <= 1: both constraints hold u at (1, 0) with the
  // same normal, so any split of the correction between them is optimal.
  QpProblem p;
  p.u_hat = {Vec2(3.0, 0.0)};
  p.alpha = {1.0};
  p.rows = {single_row(0, Vec2(1.0, 0.0), 1.0), single_row(0, Vec2(2.0, 0.0), 2.0)};
  const Solved s = solve(p);
  ASSERT_EQ(s.status, DualNewtonStatus::Converged);
  EXPECT_NEAR((s.u[0] - Vec2(1.0, 0.0)).norm(), 0.0, 1e-12);
  EXPECT_TRUE(s.kkt.certified(kCertified));
}

TEST(DualNewtonQpSolver, DuplicateRowsAreSolved) {
  QpProblem p;
  p.u_hat = {Vec2(2.0, 1.0), Vec2(-1.0, 0.5)};
  p.alpha = {3.0, 3.0};
  const LinearRow r = pair_row(0, Vec2(1.0, 0.0), 1, Vec2(-1.0, 0.0), 0.5);
  p.rows = {r, r, r};
  const Solved s = solve(p);
  ASSERT_EQ(s.status, DualNewtonStatus::Converged);
  EXPECT_NEAR(s.u[0].x() - s.u[1].x(), 0.5, 1e-12);
  EXPECT_NEAR(s.u[0].x() + s.u[1].x(), 1.0, 1e-12);  // equal shares of the 2.5 excess
  EXPECT_TRUE(s.kkt.certified(kCertified));
}

TEST(DualNewtonQpSolver, RandomProblemsAreCertifiedAndEqualIpoptAndDykstra) {
  std::mt19937 rng(31);
  IpoptQpSolver ipopt;
  const int sizes[][2] = {{1, 2}, {2, 3}, {3, 5}, {5, 10}, {10, 20}, {30, 60}};
  int compared = 0;
  for (const auto& size : sizes) {
    for (int trial = 0; trial < 12; ++trial) {
      SCOPED_TRACE(testing::Message() << size[0] << " agents, trial " << trial);
      const QpProblem p = random_problem(rng, size[0], size[1]);
      const Solved s = solve(p);
      ASSERT_EQ(s.status, DualNewtonStatus::Converged);
      EXPECT_TRUE(s.kkt.certified(kCertified)) << "bound " << s.kkt.distance_bound;
      const QpResult r = ipopt.solve(p);
      ASSERT_TRUE(r.success) << r.status;
      EXPECT_LE(max_difference(s.u, r.u), 1e-6);
      if (size[0] <= 3) {
        EXPECT_LE(max_difference(s.u, dykstra(p)), 1e-7);
      }
      ++compared;
    }
  }
  EXPECT_EQ(compared, 72);
}

TEST(DualNewtonQpSolver, PairRowsThatNoDiscsCanMeetAreProvedInfeasible) {
  // Two agents closing with too little authority (as SafetyFilter.Infeasible...): the
  // row -n.(u_0 - u_1) <= -0.5 asks for 0.5 m/s^2 of separation from 2 x 0.05.
  QpProblem p;
  p.u_hat = {Vec2(0.05, 0.0), Vec2(-0.05, 0.0)};
  p.alpha = {0.05, 0.05};
  p.rows = {pair_row(0, Vec2(1.0, 0.0), 1, Vec2(-1.0, 0.0), -0.5)};
  EXPECT_EQ(solve(p).status, DualNewtonStatus::Infeasible);
  // Feasible problems are never called infeasible: their certificate is <= 0.
  std::mt19937 rng(9);
  for (int k = 0; k < 50; ++k) {
    const QpProblem q = random_problem(rng, 5, 10);
    const Solved s = solve(q);
    ASSERT_EQ(s.status, DualNewtonStatus::Converged);
    EXPECT_LE(DualNewtonQpSolver::infeasibility_certificate(q, s.lambda), 1e-12);
  }
}

TEST(DualNewtonQpSolver, WarmStartAtTheOptimumNeedsNoIteration) {
  std::mt19937 rng(5);
  const QpProblem p = random_problem(rng, 10, 20);
  const Solved cold = solve(p);
  ASSERT_EQ(cold.status, DualNewtonStatus::Converged);
  ASSERT_GT(cold.iterations, 0);
  const Solved warm = solve(p, cold.lambda);
  ASSERT_EQ(warm.status, DualNewtonStatus::Converged);
  EXPECT_EQ(warm.iterations, 0);
  EXPECT_LE(max_difference(cold.u, warm.u), 1e-15);
}

TEST(DualNewtonQpSolver, InfeasibleRowsAreProvedInfeasibleAndNeverCertified) {
  // u_x >= 2 written as -u_x <= -2, with |u| <= 1: the dual is unbounded, and its
  // ray nu = 1 gives min over the disc of nu (-u_x + 2) = 2 - 1 > 0.
  QpProblem p;
  p.u_hat = {Vec2(0.0, 0.0)};
  p.alpha = {1.0};
  p.rows = {single_row(0, Vec2(-1.0, 0.0), -2.0)};
  const Solved s = solve(p);
  EXPECT_EQ(s.status, DualNewtonStatus::Infeasible);
  EXPECT_NEAR(DualNewtonQpSolver::infeasibility_certificate(p, {3.0}), 1.0, 1e-12);
  EXPECT_FALSE(s.kkt.certified(kCertified));
  for (const Vec2& u : s.u) EXPECT_TRUE(is_finite(u));
}

TEST(DualNewtonQpSolver, MalformedOrNonFiniteProblemsAreInvalid) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  QpProblem p;
  p.u_hat = {Vec2(0.0, 0.0), Vec2(1.0, 0.0)};
  p.alpha = {1.0};
  EXPECT_EQ(solve(p).status, DualNewtonStatus::Invalid);  // sizes
  p.alpha = {1.0, -1.0};
  EXPECT_EQ(solve(p).status, DualNewtonStatus::Invalid);  // negative bound
  p.alpha = {1.0, 1.0};
  p.rows = {pair_row(0, Vec2(1.0, 0.0), 2, Vec2(1.0, 0.0), 1.0)};
  EXPECT_EQ(solve(p).status, DualNewtonStatus::Invalid);  // j out of range
  p.rows = {single_row(0, Vec2(nan, 0.0), 1.0)};
  EXPECT_EQ(solve(p).status, DualNewtonStatus::Invalid);
  p.rows.clear();
  p.u_hat[1] = Vec2(nan, 0.0);
  EXPECT_EQ(solve(p).status, DualNewtonStatus::Invalid);
}

TEST(KktCertificate, RefusesAWrongAnswerOrANegativeMultiplier) {
  QpProblem p;
  p.u_hat = {Vec2(2.0, 1.0)};
  p.alpha = {10.0};
  p.rows = {single_row(0, Vec2(1.0, 1.0), 1.0)};
  const std::vector<Vec2> optimum{Vec2(1.0, 0.0)};
  EXPECT_TRUE(check_kkt(p, optimum, {1.0}).certified(kCertified));
  // 1e-5 along the row: feasible, but stationarity fails by that much.
  const KktReport off = check_kkt(p, {Vec2(1.0 - 1e-5, 1e-5)}, {1.0});
  EXPECT_FALSE(off.certified(kCertified));
  EXPECT_GE(off.distance_bound, 1e-5);
  // Infeasible by 1e-3.
  EXPECT_FALSE(check_kkt(p, {Vec2(1.001, 0.0)}, {1.0}).certified(kCertified));
  // A negative multiplier.
  EXPECT_FALSE(check_kkt(p, {Vec2(3.0, 2.0)}, {-1.0}).certified(kCertified));
  // Outside the disc.
  QpProblem disc;
  disc.u_hat = {Vec2(3.0, 4.0)};
  disc.alpha = {1.0};
  EXPECT_TRUE(check_kkt(disc, {Vec2(0.6, 0.8)}, {}).certified(kCertified));
  EXPECT_FALSE(check_kkt(disc, {Vec2(0.6, 0.8) * (1.0 + 1e-9)}, {}).certified(kCertified));
}

TEST(KktCertificate, BoundHoldsOnRandomPerturbationsOfTheOptimum) {
  // The bound |u - u*| <= stationarity + sqrt(complementarity + infeasibility) of
  // docs/math.md, checked where u* is known: around certified optima.
  std::mt19937 rng(77);
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (int trial = 0; trial < 30; ++trial) {
    const QpProblem p = random_problem(rng, 4, 8);
    const Solved s = solve(p);
    ASSERT_TRUE(s.kkt.certified(kCertified));
    for (double scale : {1e-6, 1e-4, 1e-2}) {
      std::vector<Vec2> u = s.u;
      for (std::size_t k = 0; k < u.size(); ++k) {
        u[k] += scale * Vec2(gauss(rng), gauss(rng));
        if (u[k].norm() > p.alpha[k]) u[k] *= p.alpha[k] / u[k].norm();  // the bound assumes u in the discs
      }
      const KktReport rep = check_kkt(p, u, s.lambda);
      const double d = std::sqrt([&] {
        double sum = 0.0;
        for (std::size_t k = 0; k < u.size(); ++k) sum += (u[k] - s.u[k]).squaredNorm();
        return sum;
      }());
      // Up to the approximation of lambda* by lambda in the infeasibility term.
      EXPECT_LE(d, rep.distance_bound * (1.0 + 1e-6) + 1e-9) << "scale " << scale;
    }
  }
}

/// A ring of n agents, neighbours joined by pair rows that allow them to close by
/// at most `slack` m/s^2 (a negative slack: they must part), every nominal pointing to
/// the centre at `strength` (1: full): the compressed ring of a circle swap, every row
/// active, multipliers of order n.
QpProblem compressed_ring(int n, double slack = 0.001, double strength = 1.0) {
  QpProblem p;
  const double step = 2.0 * M_PI / n;
  for (int k = 0; k < n; ++k) {
    p.u_hat.push_back(-strength * Vec2(std::cos(k * step), std::sin(k * step)));
    p.alpha.push_back(1.0);
  }
  for (int k = 0; k < n; ++k) {
    const int j = (k + 1) % n;
    const Vec2 d = Vec2(std::cos(k * step), std::sin(k * step)) - Vec2(std::cos(j * step), std::sin(j * step));
    const Vec2 e = d / d.norm();
    p.rows.push_back(pair_row(k, -e, j, e, slack));  // -e.(u_k - u_j) <= slack
  }
  return p;
}

TEST(DualNewtonQpSolver, SparseAndDenseNewtonSystemsGiveTheSameAnswer) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 10; ++trial) {
    const QpProblem p = random_problem(rng, 60, 200);
    DualNewtonOptions dense, sparse;
    dense.dense_rows = 1 << 20;
    sparse.dense_rows = 0;
    std::vector<Vec2> ud, us;
    std::vector<double> ld, ls;
    DualNewtonQpSolver a(dense), b(sparse);
    ASSERT_EQ(a.solve(p, ud, ld), DualNewtonStatus::Converged);
    ASSERT_EQ(b.solve(p, us, ls), DualNewtonStatus::Converged);
    EXPECT_LT(max_difference(ud, us), 1e-9) << "trial " << trial;
    EXPECT_TRUE(check_kkt(p, us, ls).certified(kCertified));
  }
}

TEST(DualNewtonQpSolver, AWarmStartReachesTheSameOptimum) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> jitter(0.5, 1.5);
  for (int trial = 0; trial < 20; ++trial) {
    const QpProblem p = random_problem(rng, 30, 90);
    const Solved cold = solve(p);
    ASSERT_EQ(cold.status, DualNewtonStatus::Converged);
    std::vector<double> start = cold.lambda;  // last tick's multipliers, roughly
    for (double& l : start) l *= jitter(rng);
    const Solved warm = solve(p, start);
    ASSERT_EQ(warm.status, DualNewtonStatus::Converged);
    EXPECT_LT(max_difference(cold.u, warm.u), 1e-9);
    EXPECT_TRUE(warm.kkt.certified(kCertified));
  }
}

TEST(DualNewtonQpSolver, ExtendedPrecisionCertifiesACompressedRingThatDoubleRoundingCannot) {
  // 200 agents pressed into a ring: every row active, multipliers summing to
  // thousands, so double's rounding of the rows alone (1e-16 x |b|) puts the
  // certificate's bound above 1e-6 although the answer agrees with Ipopt.
  const QpProblem p = compressed_ring(200);
  const Solved s = solve(p);
  ASSERT_EQ(s.status, DualNewtonStatus::Converged);
  EXPECT_GT(s.kkt.distance_bound, 1e-6) << "the double certificate is no longer limited by rounding: "
                                           "this test no longer shows the refinement's need";
  DualNewtonQpSolver solver;
  std::vector<Vec2> u;
  std::vector<double> lambda;
  ASSERT_EQ(solver.solve(p, u, lambda), DualNewtonStatus::Converged);
  std::vector<Vec2x> ux;
  std::vector<long double> lx;
  ASSERT_TRUE(solver.refine(p, lambda, ux, lx));
  const KktReport refined = check_kkt_extended(p, ux, lx);
  EXPECT_TRUE(refined.certified(kCertified)) << "bound " << refined.distance_bound;
  EXPECT_LT(refined.distance_bound, 1e-7);
  const QpResult ipopt = IpoptQpSolver().solve(p);
  ASSERT_TRUE(ipopt.success);
  std::vector<Vec2> rounded;
  for (const Vec2x& v : ux) rounded.push_back(v.cast<double>());
  EXPECT_LT(max_difference(rounded, ipopt.u), 1e-6);
}

TEST(DualNewtonQpSolver, ADualStuckAtItsRoundingFloorStopsAndTheCertificateDecides) {
  // The ring of the 200-agent circle swap as fleet_bench_filter recorded it on its first
  // contact (rows that make neighbours part by 2.6 mm/s^2, nominals at 0.928 m/s^2):
  // multipliers near 32 on all 200 rows keep the projected gradient at 1.4e-14, above
  // the dual tolerance of 1e-14, for ever. It ran 200 iterations to its limit, and
  // each such tick went to Ipopt (8 calls in that run). Now it stops as Stalled, and
  // the certificate (refined in extended precision) decides.
  const QpProblem p = compressed_ring(200, -0.0026, 0.928);
  DualNewtonQpSolver solver;
  std::vector<Vec2> u;
  std::vector<double> lambda;
  ASSERT_EQ(solver.solve(p, u, lambda), DualNewtonStatus::Stalled);
  EXPECT_LT(solver.iterations(), 60);
  std::vector<Vec2x> ux;
  std::vector<long double> lx;
  ASSERT_TRUE(solver.refine(p, lambda, ux, lx));
  EXPECT_TRUE(check_kkt_extended(p, ux, lx).certified(kCertified));
  const QpResult ipopt = IpoptQpSolver().solve(p);
  ASSERT_TRUE(ipopt.success);
  std::vector<Vec2> rounded;
  for (const Vec2x& v : ux) rounded.push_back(v.cast<double>());
  EXPECT_LT(max_difference(rounded, ipopt.u), 1e-6);
  // Without the rule it is the old behaviour: the limit, and nothing for the certificate.
  DualNewtonOptions no_stall;
  no_stall.stall_floor = 0.0;
  DualNewtonQpSolver old(no_stall);
  lambda.clear();
  EXPECT_EQ(old.solve(p, u, lambda), DualNewtonStatus::IterationLimit);
  // A solve that is merely slow is not stalled: the same ring with room to close converges.
  EXPECT_EQ(solve(compressed_ring(200)).status, DualNewtonStatus::Converged);
}

TEST(KktCertificate, ExtendedPrecisionCheckAgreesWithTheDoubleOneOnSmallProblems) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const QpProblem p = random_problem(rng, 5, 10);
    const Solved s = solve(p);
    ASSERT_TRUE(s.kkt.certified(kCertified));
    std::vector<Vec2x> ux;
    for (const Vec2& v : s.u) ux.push_back(v.cast<long double>());
    const std::vector<long double> lx(s.lambda.begin(), s.lambda.end());
    const KktReport x = check_kkt_extended(p, ux, lx);
    EXPECT_TRUE(x.certified(kCertified));
    EXPECT_NEAR(x.stationarity, s.kkt.stationarity, 1e-12);
    EXPECT_NEAR(x.max_violation, s.kkt.max_violation, 1e-12);
    // A wrong answer stays wrong in extended precision.
    ux[0] += Vec2x(1e-4L, 0.0L);
    EXPECT_FALSE(check_kkt_extended(p, ux, lx).certified(kCertified));
  }
}

}  // namespace
}  // namespace fleet
