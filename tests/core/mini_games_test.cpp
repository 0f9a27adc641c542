// The generated social mini-games of the scalability study (fleet/scenario/mini_games).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

#include "fleet/scenario/mini_games.hpp"
#include "fleet/scenario/scenario_validation.hpp"

using namespace fleet;

namespace {

const MiniGame kGames[] = {MiniGame::Doorway, MiniGame::Intersection, MiniGame::Hallway,
                           MiniGame::LCorner};

TEST(MiniGames, NamesRoundTripAndUnknownNamesAreRejected) {
  for (MiniGame g : kGames) EXPECT_EQ(parse_mini_game(mini_game_name(g)), g);
  EXPECT_THROW(parse_mini_game("roundabout"), std::invalid_argument);
}

TEST(MiniGames, EverySizeIsAValidScenarioWithReachableGoals) {
  for (MiniGame g : kGames)
    for (int n : {1, 2, 3, 5, 8, 13, 24, 40}) {
      const Scenario s = make_mini_game(g, n);
      SCOPED_TRACE(s.name);
      EXPECT_EQ(static_cast<int>(s.agents.size()), n);
      EXPECT_EQ(s.name, mini_game_name(g) + "_n" + std::to_string(n));
      EXPECT_DOUBLE_EQ(s.run.time_limit, mini_game_time_limit(n));
      std::set<std::string> ids;
      for (const AgentSpec& a : s.agents) ids.insert(a.id);
      EXPECT_EQ(ids.size(), s.agents.size()) << "ids must be unique";
      const auto problems = find_scenario_problems(s);
      for (const ScenarioProblem& p : problems) ADD_FAILURE() << p.to_string();
    }
}

TEST(MiniGames, EveryAgentMustPassTheChokePoint) {
  for (int n : {2, 7, 12}) {
    // Doorway: everyone from west of the wall x = 0 to east of it.
    for (const AgentSpec& a : make_mini_game(MiniGame::Doorway, n).agents) {
      EXPECT_LT(a.start.x(), 0.0);
      EXPECT_GT(a.goal.x(), 0.0);
    }
    // Hallway: from one side of x = 0 to the other.
    for (const AgentSpec& a : make_mini_game(MiniGame::Hallway, n).agents)
      EXPECT_LT(a.start.x() * a.goal.x(), 0.0) << a.id;
    // Intersection: west leg -> east leg, or south leg -> north leg.
    for (const AgentSpec& a : make_mini_game(MiniGame::Intersection, n).agents) {
      const bool west = a.start.x() < -0.8 && a.goal.x() > 0.8 && std::abs(a.start.y()) < 0.8;
      const bool south = a.start.y() < -0.8 && a.goal.y() > 0.8 && std::abs(a.start.x()) < 0.8;
      EXPECT_TRUE(west != south) << a.id;
    }
    // L-corner: west leg (x < -1) -> south leg (y < -1), or the reverse.
    for (const AgentSpec& a : make_mini_game(MiniGame::LCorner, n).agents) {
      const bool west_to_south = a.start.x() < -1.0 && a.goal.y() < -1.0;
      const bool south_to_west = a.start.y() < -1.0 && a.goal.x() < -1.0;
      EXPECT_TRUE(west_to_south != south_to_west) << a.id;
    }
  }
}

TEST(MiniGames, IntersectionStreamsAreMirrorImagesAboutTheDiagonal) {
  // The symmetric arrival that deadlocks plain SBC: agent sK is wK with x and y swapped.
  for (int n : {2, 6, 10}) {
    const Scenario s = make_mini_game(MiniGame::Intersection, n);
    const std::size_t half = s.agents.size() / 2;
    for (std::size_t k = 0; k < half; ++k) {
      const AgentSpec& w = s.agents[k];
      const AgentSpec& south = s.agents[half + k];
      EXPECT_DOUBLE_EQ(w.start.x(), south.start.y());
      EXPECT_DOUBLE_EQ(w.start.y(), south.start.x());
      EXPECT_DOUBLE_EQ(w.goal.x(), south.goal.y());
      EXPECT_DOUBLE_EQ(w.goal.y(), south.goal.x());
    }
  }
}

TEST(MiniGames, TheFrontOfTheQueueParksFarthest) {
  // Row 0 (nearest the choke point) gets the farthest goal, so nobody passes a
  // parked agent. Agents 0, 2, 4 are the first lane's rows 0, 1, 2.
  for (MiniGame g : kGames) {
    const Scenario s = make_mini_game(g, 12);
    auto travel = [&](int k) { return (s.agents[k].goal - s.agents[k].start).norm(); };
    auto to_goal_from_origin = [&](int k) { return s.agents[k].goal.norm(); };
    EXPECT_GT(to_goal_from_origin(0), to_goal_from_origin(2)) << s.name;
    EXPECT_GT(to_goal_from_origin(2), to_goal_from_origin(4)) << s.name;
    EXPECT_NEAR(travel(0), travel(4), 1e-9) << s.name << ": every row travels as far";
  }
}

TEST(MiniGames, LayoutNamesRoundTripAndUnknownNamesAreRejected) {
  for (QueueLayout l : {QueueLayout::TwoLanes, QueueLayout::Dense}) EXPECT_EQ(parse_queue_layout(queue_layout_name(l)), l);
  EXPECT_THROW(parse_queue_layout("three_lanes"), std::invalid_argument);
}

TEST(MiniGames, TheTwoLaneLayoutStandsAsDocumented) {
  // docs/scenarios.md: the doorway's lanes at y = +-0.5, the corridors' at +-0.4, rows
  // 0.8 m apart, a lone last agent on the centre line.
  const Scenario d = make_mini_game(MiniGame::Doorway, 3);
  EXPECT_EQ(d.agents[0].start, Vec2(-1.2, 0.5));
  EXPECT_EQ(d.agents[1].start, Vec2(-1.2, -0.5));
  EXPECT_EQ(d.agents[2].start, Vec2(-2.0, 0.0));
  EXPECT_EQ(d.agents[0].goal, Vec2(2.0, 0.5));
  const Scenario h = make_mini_game(MiniGame::Hallway, 4);
  EXPECT_EQ(h.agents[0].start, Vec2(-1.4, 0.4));
  EXPECT_EQ(h.agents[1].start, Vec2(-1.4, -0.4));
}

TEST(MiniGames, TheDenseLayoutIsValidAndStandsInThreeLanesHalfAMetreApart) {
  for (MiniGame g : kGames)
    for (int n : {1, 2, 3, 5, 8, 13, 24, 40}) {
      const Scenario s = make_mini_game(g, n, QueueLayout::Dense);
      SCOPED_TRACE(s.name);
      EXPECT_EQ(s.name, mini_game_name(g) + "_dense_n" + std::to_string(n));
      EXPECT_EQ(static_cast<int>(s.agents.size()), n);
      for (const ScenarioProblem& p : find_scenario_problems(s)) ADD_FAILURE() << p.to_string();
      double closest = 1e9;
      std::set<double> lanes;  // lateral offsets of the first queue's full rows
      for (std::size_t a = 0; a < s.agents.size(); ++a) {
        for (std::size_t b = a + 1; b < s.agents.size(); ++b)
          closest = std::min(closest, (s.agents[a].start - s.agents[b].start).norm());
      }
      if (n >= 4) EXPECT_NEAR(closest, 0.5, 1e-9);  // each queue of two or more
      if (g == MiniGame::Doorway && n >= 3) {
        for (int k = 0; k < 3; ++k) lanes.insert(s.agents[static_cast<std::size_t>(k)].start.y());
        EXPECT_EQ(lanes, (std::set<double>{-0.5, 0.0, 0.5}));
      }
    }
  // 2.4x the agents per metre of leg: the same fleet's world is shorter.
  for (MiniGame g : kGames) {
    const Scenario two = make_mini_game(g, 40), dense = make_mini_game(g, 40, QueueLayout::Dense);
    EXPECT_LT(dense.world.bounds.max.x() - dense.world.bounds.min.x(), two.world.bounds.max.x() - two.world.bounds.min.x())
        << mini_game_name(g);
  }
}

TEST(MiniGames, TheDenseQueuesFrontRowParksFarthestAndTheIntersectionStaysSymmetric) {
  for (MiniGame g : kGames) {
    const Scenario s = make_mini_game(g, 18, QueueLayout::Dense);  // agents 0, 3, 6: lane 0, rows 0-2
    EXPECT_GT(s.agents[0].goal.norm(), s.agents[3].goal.norm()) << s.name;
    EXPECT_GT(s.agents[3].goal.norm(), s.agents[6].goal.norm()) << s.name;
  }
  const Scenario s = make_mini_game(MiniGame::Intersection, 12, QueueLayout::Dense);
  for (std::size_t k = 0; k < 6; ++k) {
    EXPECT_DOUBLE_EQ(s.agents[k].start.x(), s.agents[6 + k].start.y());
    EXPECT_DOUBLE_EQ(s.agents[k].start.y(), s.agents[6 + k].start.x());
  }
}

TEST(MiniGames, AtLeastOneAgentIsRequired) {
  EXPECT_THROW(make_mini_game(MiniGame::Hallway, 0), std::invalid_argument);
}

}  // namespace
