// Pseudo-goal choice (paper eq. 10) and the variant that gives way (spgp_yield).
#include "fleet/spgp/pseudo_goal.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace fleet {
namespace {

const WallMap kNoWalls(std::vector<Polygon>{});
const Aabb kBounds{Vec2(-10, -10), Vec2(10, 10)};

TEST(PseudoGoal, PolylineDistances) {
  const std::vector<Vec2> line{Vec2(0, 0), Vec2(4, 0)};
  EXPECT_DOUBLE_EQ(polyline_distance(Vec2(2, 1.5), line), 1.5);
  EXPECT_DOUBLE_EQ(polyline_distance(Vec2(-3, 4), line), 5.0);
  EXPECT_DOUBLE_EQ(polylines_distance(line, {Vec2(2, -1), Vec2(2, 1)}), 0.0);  // they cross
  EXPECT_DOUBLE_EQ(polylines_distance(line, {Vec2(5, 2), Vec2(9, 2)}), std::hypot(1.0, 2.0));
  EXPECT_DOUBLE_EQ(polylines_distance({Vec2(1, 3)}, line), 3.0);  // a point is a polyline
  EXPECT_TRUE(std::isinf(polyline_distance(Vec2(0, 0), {})));
}

TEST(PseudoGoal, GivingWayTakesTheNearestCandidateClearOfTheOthersPath) {
  // The other agent drives along y = 0 through where this one stands.
  const Vec2 p(0, 0.1);
  const std::vector<Vec2> theirs{Vec2(-3, 0), Vec2(3, 0)};
  const std::vector<Neighbour> around{{Vec2(-1, 0), 0.2}};
  PseudoGoalParams pp;
  pp.candidates = 256;
  std::mt19937_64 a(7), b(7);
  const auto yield = choose_yield_goal(p, 0.2, around, kNoWalls, kBounds, pp, theirs, 0.5, a);
  const auto paper = choose_pseudo_goal(p, 0.2, around, kNoWalls, kBounds, pp, b);
  ASSERT_TRUE(yield && paper);
  EXPECT_GE(polyline_distance(*yield, theirs), 0.5);
  EXPECT_LE((*yield - p).norm(), pp.delta);
  // Clear of the path by 0.5 m from 0.1 m off it: a move of about 0.4 m, not delta's rim.
  EXPECT_LT((*yield - p).norm(), 0.6);
  EXPECT_LT((*yield - p).norm(), (*paper - p).norm());
  // Both draw the same numbers: the generators end in the same state.
  EXPECT_EQ(a(), b());
}

TEST(PseudoGoal, NoCandidateClearOfThePathIsNothing) {
  // A path round the agent at 0.3 m and again at 1 m (= delta): every point within delta
  // is nearer than 0.5 m to one of the two squares.
  const std::vector<Vec2> ring{Vec2(-0.3, -0.3), Vec2(0.3, -0.3), Vec2(0.3, 0.3), Vec2(-0.3, 0.3), Vec2(-0.3, -0.3),
                               Vec2(-1.0, -1.0), Vec2(1.0, -1.0), Vec2(1.0, 1.0), Vec2(-1.0, 1.0), Vec2(-1.0, -1.0)};
  std::mt19937_64 rng(3);
  EXPECT_FALSE(choose_yield_goal(Vec2(0, 0), 0.2, {}, kNoWalls, kBounds, PseudoGoalParams{}, ring, 0.5, rng));
}

}  // namespace
}  // namespace fleet
