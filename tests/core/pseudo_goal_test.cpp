// Pseudo-goal choice (paper eq. 10) and the variant that gives way (spgp_yield).
#include "fleet/spgp/pseudo_goal.hpp"

#include "fleet/control/nominal_controller.hpp"
#include "fleet/geometry/segment.hpp"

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
  YieldWay way;
  way.keep_clear = theirs;
  way.clearance = 0.5;
  way.first = around.front();
  const auto yield = choose_yield_goal(p, 0.2, around, kNoWalls, kBounds, pp, way, a);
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
  YieldWay way;
  way.keep_clear = ring;
  way.clearance = 0.5;
  way.came_by = {Vec2(0, 0), Vec2(0, -3)};  // backing up does not clear it either
  EXPECT_FALSE(choose_yield_goal(Vec2(0, 0), 0.2, {}, kNoWalls, kBounds, PseudoGoalParams{}, way, rng));
}

TEST(PseudoGoal, GivingWayBacksUpTheWayItCameWhereThatClearsTheOthersPath) {
  // The doorway's meeting: this agent came along y = 0.25 x towards the gap at the
  // origin, the other goes on from (-0.3, 0.075) along y = -0.25 x. Backing up along its
  // own path clears the other's by 0.5 m after about 0.5 m of arc, off its path by
  // nothing; a step aside would leave its path by as much.
  const std::vector<Vec2> own{Vec2(-2, -0.5), Vec2(2, 0.5)};
  const Vec2 p(-0.3, -0.075);
  YieldWay way;
  way.keep_clear = {Vec2(-0.3, 0.075), Vec2(2, -0.5)};
  way.clearance = 0.5;
  way.came_by = {p, own.front()};
  way.own_path = own;
  const std::vector<Neighbour> around{{Vec2(-0.3, 0.075), 0.2}};
  way.first = around.front();
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    std::mt19937_64 rng(seed);
    const auto pg = choose_yield_goal(p, 0.2, around, kNoWalls, kBounds, PseudoGoalParams{}, way, rng);
    ASSERT_TRUE(pg) << "seed " << seed;
    EXPECT_GE(polyline_distance(*pg, way.keep_clear), 0.5) << "seed " << seed;
    EXPECT_LT(polyline_distance(*pg, own), 1e-9) << "seed " << seed;  // on its own path
    EXPECT_LT(pg->x(), p.x()) << "seed " << seed;                       // behind it
    EXPECT_LT((*pg - p).norm(), 0.65) << "seed " << seed;              // the first point that clears
  }
}

TEST(PseudoGoal, GivingWayHeadOnNeverDrivesThroughTheOtherToAPointBehindIt) {
  // A corridor's head-on meeting: this agent at (0.22, 0) drives along y = 0 to
  // (-4, 0), the other at (-0.22, 0) the opposite way. A point of its own path behind
  // the other, (-0.8, 0), is clear of the other's remaining path and on its own path,
  // so it would be the cheapest, but reaching it drives through the other's disc.
  const WallMap corridor(std::vector<Polygon>{
      Polygon{{Vec2(-5, 0.8), Vec2(5, 0.8), Vec2(5, 1.2), Vec2(-5, 1.2)}},
      Polygon{{Vec2(-5, -1.2), Vec2(5, -1.2), Vec2(5, -0.8), Vec2(-5, -0.8)}}});
  const Vec2 p(0.22, 0);
  YieldWay way;
  way.keep_clear = {Vec2(-0.22, 0), Vec2(4, 0)};
  way.clearance = 0.5;
  way.came_by = {p, Vec2(4, 0)};
  way.own_path = {Vec2(4, 0), Vec2(-4, 0)};
  way.first = {Vec2(-0.22, 0), 0.2};
  const std::vector<Neighbour> around{way.first};
  PseudoGoalParams pp;
  pp.candidates = 256;
  int found = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    std::mt19937_64 rng(seed);
    const auto pg = choose_yield_goal(p, 0.2, around, corridor, kBounds, pp, way, rng);
    if (!pg) continue;
    ++found;
    EXPECT_GE(point_segment_distance(way.first.position, p, *pg), 0.4) << "seed " << seed;
    EXPECT_GE(std::abs(pg->y()), 0.5) << "seed " << seed;  // aside, clear of the other's line
  }
  EXPECT_GT(found, 10);
}

TEST(PseudoGoal, TheWayBackIsThePassedWaypointsNearestFirst) {
  WaypointTracker t;
  t.set_path({Vec2(0, 0), Vec2(1, 0), Vec2(2, 0), Vec2(3, 0)});
  EXPECT_EQ(t.travelled(Vec2(0.5, 0.1)), (std::vector<Vec2>{Vec2(0.5, 0.1), Vec2(0, 0)}));
  t.update(Vec2(0.9, 0), 0.3);  // passes (1, 0): now driving to (2, 0)
  EXPECT_EQ(t.travelled(Vec2(1.2, 0)), (std::vector<Vec2>{Vec2(1.2, 0), Vec2(1, 0), Vec2(0, 0)}));
  EXPECT_EQ(WaypointTracker().travelled(Vec2(1, 1)), std::vector<Vec2>{Vec2(1, 1)});
}

}  // namespace
}  // namespace fleet
