#include "fleet/geometry/wall_map.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>

using fleet::Polygon;
using fleet::Vec2;
using fleet::WallMap;

namespace {
std::vector<Polygon> shelves() {
  std::vector<Polygon> out;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 5; ++c) {
      const Vec2 lo(2.0 + 3.0 * c, 2.0 + 8.0 * r);
      out.push_back(Polygon({lo, lo + Vec2(1, 0), lo + Vec2(1, 6), lo + Vec2(0, 6)}));
    }
  out.push_back(Polygon::thick_segment(Vec2(0, 0), Vec2(17, 34), 0.3));  // a long diagonal
  return out;
}
}  // namespace

TEST(WallMap, ContactsMatchBruteForce) {
  const std::vector<Polygon> walls = shelves();
  const WallMap map(walls, 1.0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(-2, 20), uy(-2, 36), ur(0.1, 3.0);
  std::vector<fleet::WallContact> got;
  for (int q = 0; q < 2000; ++q) {
    const Vec2 p(ux(rng), uy(rng));
    const double range = ur(rng);
    map.contacts(p, range, got);
    std::vector<std::uint32_t> expected;
    for (std::uint32_t i = 0; i < walls.size(); ++i)
      if (walls[i].distance(p).signed_distance <= range) expected.push_back(i);
    ASSERT_EQ(got.size(), expected.size()) << "query " << q;
    for (std::size_t k = 0; k < got.size(); ++k) {
      EXPECT_EQ(got[k].wall, expected[k]);
      const auto d = walls[expected[k]].distance(p);
      EXPECT_DOUBLE_EQ(got[k].signed_distance, d.signed_distance);
      EXPECT_TRUE(got[k].closest.isApprox(d.closest));
    }
  }
}

TEST(WallMap, ClearanceAndSegmentClearance) {
  const WallMap map({Polygon({Vec2(0, 0), Vec2(1, 0), Vec2(1, 1), Vec2(0, 1)})});
  EXPECT_DOUBLE_EQ(map.clearance(Vec2(3, 0.5), 10.0), 2.0);
  EXPECT_DOUBLE_EQ(map.clearance(Vec2(3, 0.5), 1.5), 1.5);  // capped at the range
  EXPECT_NEAR(map.clearance(Vec2(0.5, 0.9), 1.0), -0.1, 1e-12);
  EXPECT_DOUBLE_EQ(map.segment_clearance(Vec2(1.5, -3), Vec2(1.5, 3), 5.0), 0.5);
  EXPECT_DOUBLE_EQ(map.segment_clearance(Vec2(-1, 0.5), Vec2(2, 0.5), 5.0), 0.0);
}

TEST(WallMap, SegmentClearanceMatchesBruteForce) {
  const std::vector<Polygon> walls = shelves();
  const WallMap map(walls, 2.0);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ux(-2, 20), uy(-2, 36), ul(-4, 4);
  for (int q = 0; q < 1000; ++q) {
    const Vec2 a(ux(rng), uy(rng));
    const Vec2 b = a + Vec2(ul(rng), ul(rng));
    double expected = 1.0;
    for (const Polygon& w : walls) expected = std::min(expected, w.segment_distance(a, b));
    EXPECT_DOUBLE_EQ(map.segment_clearance(a, b, 1.0), expected) << "query " << q;
  }
}

TEST(WallMap, EmptyMapHasFullClearance) {
  const WallMap map(std::vector<Polygon>{});
  EXPECT_DOUBLE_EQ(map.clearance(Vec2(0, 0), 2.0), 2.0);
  EXPECT_DOUBLE_EQ(map.segment_clearance(Vec2(0, 0), Vec2(5, 5), 2.0), 2.0);
}

// Walls 1e300 m apart (a World from the wire, tests/fuzz/regressions/wire/) get a grid
// of coarse cells instead of an int overflow and a 1e600-cell allocation; queries at
// far, infinite or NaN points stay answerable.
TEST(WallMap, HugeExtentsAndFarQueries) {
  const WallMap map({Polygon({{0.0, 0.0}, {1.0, 0.0}, {0.0, 1.0}}), Polygon({{1e300, 1e300}, {1.1e300, 1e300}, {1e300, 1.1e300}})});
  EXPECT_NEAR(map.clearance(Vec2(-1.0, 0.5), 5.0), 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(map.clearance(Vec2(-1e300, 0.0), 5.0), 5.0);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  std::vector<fleet::WallContact> contacts;
  map.contacts(Vec2(nan, 0.0), 1.0, contacts);
  EXPECT_TRUE(contacts.empty());
  map.contacts(Vec2(inf, inf), 1.0, contacts);
  EXPECT_TRUE(contacts.empty());
  EXPECT_DOUBLE_EQ(map.segment_clearance(Vec2(-2.0, 0.0), Vec2(-1e300, 0.0), 1.0), 1.0);
}
