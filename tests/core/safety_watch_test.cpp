// The coordinator's safety alarms (fleet/coordination/safety_watch): overlaps in the
// states it receives begin, are counted once, and end.
#include <gtest/gtest.h>

#include "fleet/coordination/safety_watch.hpp"

namespace fleet {
namespace {

/// Two robots of radius 0.2 m.
SafetyWatch two_robots(const WallMap& walls) {
  SafetyWatch w(walls);
  w.add(0.2);
  w.add(0.2);
  return w;
}

TEST(SafetyWatch, APairOverlappingInStatesOfOneTickIsOneViolationUntilItEnds) {
  const WallMap walls(std::vector<Polygon>{});
  SafetyWatch w = two_robots(walls);
  std::vector<SafetyViolation> out;
  w.observe(0, 10, Vec2(0.0, 0.0), out);
  w.observe(1, 10, Vec2(0.5, 0.0), out);
  EXPECT_TRUE(out.empty());
  w.observe(0, 11, Vec2(0.0, 0.0), out);
  w.observe(1, 11, Vec2(0.35, 0.0), out);  // 0.05 m inside
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(out[0].begins);
  EXPECT_EQ(out[0].kind, SafetyViolation::Kind::Pair);
  EXPECT_NEAR(out[0].gap, -0.05, 1e-12);
  EXPECT_EQ(out[0].tick, 11u);
  out.clear();
  w.observe(0, 12, Vec2(0.0, 0.0), out);
  w.observe(1, 12, Vec2(0.3, 0.0), out);  // deeper: the same violation
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(w.count(), 1u);
  EXPECT_EQ(w.active(), 1u);
  w.observe(0, 13, Vec2(0.0, 0.0), out);
  w.observe(1, 13, Vec2(0.45, 0.0), out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_FALSE(out[0].begins);
  EXPECT_EQ(out[0].since, 11u);
  EXPECT_NEAR(out[0].gap, -0.1, 1e-12) << "the deepest";
  EXPECT_EQ(w.active(), 0u);
}

TEST(SafetyWatch, StatesOfDifferentTicksAreNoPairButAStaleRobotIsWhereItWasLastSeen) {
  const WallMap walls(std::vector<Polygon>{});
  SafetyWatch w = two_robots(walls);
  std::vector<SafetyViolation> out;
  w.observe(0, 10, Vec2(0.0, 0.0), out);
  w.observe(1, 11, Vec2(0.1, 0.0), out);  // another tick: it may have moved since
  EXPECT_TRUE(out.empty());
  w.set_stale(0, true);  // kept as an obstacle where it was last seen
  w.observe(1, 12, Vec2(0.1, 0.0), out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].a, 0u);
  EXPECT_EQ(out[0].b, 1u);
}

TEST(SafetyWatch, ARobotInAWallBeginsAndEnds) {
  const WallMap walls({Polygon({{1.0, -1.0}, {2.0, -1.0}, {2.0, 1.0}, {1.0, 1.0}})});
  SafetyWatch w(walls);
  w.add(0.2);
  std::vector<SafetyViolation> out;
  w.observe(0, 1, Vec2(0.75, 0.0), out);
  EXPECT_TRUE(out.empty());
  w.observe(0, 2, Vec2(0.9, 0.0), out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].kind, SafetyViolation::Kind::Wall);
  EXPECT_NEAR(out[0].gap, -0.1, 1e-12);
  w.observe(0, 3, Vec2(0.5, 0.0), out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_FALSE(out[1].begins);
  EXPECT_EQ(w.count(), 1u);
}

}  // namespace
}  // namespace fleet
