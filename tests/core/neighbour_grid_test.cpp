#include "fleet/geometry/neighbour_grid.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <random>

using fleet::NeighbourGrid;
using fleet::Vec2;

TEST(NeighbourGrid, MatchesBruteForce) {
  std::mt19937 rng(3);
  for (const double spread : {1.0, 30.0, 300.0}) {
    std::uniform_real_distribution<double> u(-spread, spread);
    std::vector<Vec2> pts(800);
    for (Vec2& p : pts) p = Vec2(u(rng), u(rng));
    NeighbourGrid grid;
    grid.build(pts, 1.5);
    std::vector<std::size_t> got;
    for (std::size_t i = 0; i < pts.size(); i += 7) {
      for (const double radius : {0.5, 1.5, 4.0}) {
        grid.query(pts[i], radius, i, got);
        std::vector<std::size_t> expected;
        for (std::size_t j = 0; j < pts.size(); ++j)
          if (j != i && (pts[j] - pts[i]).norm() <= radius) expected.push_back(j);
        ASSERT_EQ(got, expected) << "spread " << spread << " point " << i << " radius " << radius;
      }
    }
  }
}

TEST(NeighbourGrid, CoincidentPointsAndEmpty) {
  NeighbourGrid grid;
  std::vector<Vec2> none;
  grid.build(none, 1.0);
  std::vector<std::size_t> out{1, 2};
  grid.query(Vec2(0, 0), 1.0, SIZE_MAX, out);
  EXPECT_TRUE(out.empty());

  std::vector<Vec2> same(5, Vec2(2, 2));
  grid.build(same, 1.0);
  grid.query(Vec2(2, 2), 0.1, 2, out);
  EXPECT_EQ(out, (std::vector<std::size_t>{0, 1, 3, 4}));
}

TEST(NeighbourGrid, TinyCellsDoNotExplodeMemory) {
  std::vector<Vec2> pts{Vec2(0, 0), Vec2(1e6, 1e6)};
  NeighbourGrid grid;
  grid.build(pts, 1e-3);  // would be 1e18 cells without the cap
  std::vector<std::size_t> out;
  grid.query(Vec2(1e6, 1e6), 1.0, SIZE_MAX, out);
  EXPECT_EQ(out, (std::vector<std::size_t>{1}));
}

// States from the wire may be anything (tests/fuzz/regressions/controller/): non-finite
// points are never neighbours, and far or infinite coordinates neither overflow the
// cell arithmetic nor hide the finite points.
TEST(NeighbourGrid, NonFiniteAndFarPointsAreSafe) {
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Vec2> pts{{0.0, 0.0}, {nan, 0.0}, {0.5, 0.0}, {inf, -inf}, {1e300, 1e300}, {-1.7e308, 0.0}};
  NeighbourGrid grid;
  grid.build(pts, 1.0);
  std::vector<std::size_t> out;
  grid.query(Vec2(0.0, 0.0), 1.0, 0, out);
  EXPECT_EQ(out, (std::vector<std::size_t>{2}));
  grid.query(Vec2(1e300, 1e300), 1.0, SIZE_MAX, out);
  EXPECT_EQ(out, (std::vector<std::size_t>{4}));
  grid.query(Vec2(nan, nan), 1.0, SIZE_MAX, out);
  EXPECT_TRUE(out.empty());
  grid.query(Vec2(inf, 0.0), 1.0, SIZE_MAX, out);
  EXPECT_TRUE(out.empty());
}
