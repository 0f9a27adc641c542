// Agents that join a running fleet (announced, not in the scenario): their start is
// where their first state puts them, so only a state that passes every check, from the
// process that announced them, may put it there (issue 25: one refused sample used to
// lock a joiner out for the rest of the run).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "fleet/coordination/coordinator.hpp"
#include "fleet/scenario/scenario_loader.hpp"

namespace fleet {
namespace {

struct Joining : ::testing::Test {
  Scenario scenario = load_scenario(std::string(FLEET_SCENARIO_DIR) + "/hallway.yaml");
  std::vector<std::string> lines;
  Coordinator core{scenario, CoordinatorOptions{},
                   [this](LogLevel, const std::string& line) { lines.push_back(line); }};
  SenderId joiner{{1}}, other{{2}};

  void SetUp() override {
    Announcement a;
    a.agent_id = "j";
    a.radius = 0.2;
    a.max_accel = 1.0;
    a.max_speed = 0.5;
    a.sender = joiner;
    bool announced = false;
    ASSERT_FALSE(core.announce(a, 0.0, &announced).refused);
    ASSERT_TRUE(announced);
  }
  Coordinator::Intake state(Vec2 p, std::uint64_t tick, double now, SenderId from, std::string* why = nullptr,
                            Vec2 v = Vec2::Zero()) {
    StateReport m;
    m.agent_id = "j";
    m.position = p;
    m.velocity = v;
    m.tick = tick;
    m.sender = from;
    return core.receive_state(m, now, why);
  }
  bool logged(const std::string& fragment) const {
    for (const std::string& l : lines)
      if (l.find(fragment) != std::string::npos) return true;
    return false;
  }
};

TEST_F(Joining, ARefusedFirstStateLeavesTheJoinerWaitingAndAGoodOneIsServed) {
  std::string why;
  EXPECT_EQ(state(Vec2(1e300, 1e300), 10, 0.5, joiner, &why), Coordinator::Intake::Unknown);
  EXPECT_NE(why.find("outside the world"), std::string::npos) << why;
  EXPECT_NE(why.find("joins with its first state that passes"), std::string::npos) << why;
  EXPECT_FALSE(core.serves("j"));
  EXPECT_TRUE(core.pending_join("j"));
  EXPECT_FALSE(logged("joined at")) << "the log claims a join for a refused state";
  EXPECT_EQ(why.rfind("first state rejected: ", 0), 0u) << why;
  // Each check of a first state applies: speed, tick, finiteness.
  EXPECT_EQ(state(Vec2(-3, 0), 10, 0.6, joiner, &why, Vec2(9, 0)), Coordinator::Intake::Unknown);
  EXPECT_NE(why.find("above the agent's limit"), std::string::npos) << why;
  EXPECT_EQ(state(Vec2(-3, 0), ~std::uint64_t{0}, 0.7, joiner, &why), Coordinator::Intake::Unknown);
  EXPECT_NE(why.find("implausible"), std::string::npos) << why;
  EXPECT_EQ(state(Vec2(-3, 0), 10, 0.8, joiner, &why, Vec2(std::nan(""), 0)), Coordinator::Intake::Unknown);
  EXPECT_NE(why.find("non-finite"), std::string::npos) << why;

  // The genuine states: the first fixes the start, the next ones are believed.
  ASSERT_EQ(state(Vec2(3, 0.5), 11, 1.0, joiner), Coordinator::Intake::Accepted);
  ASSERT_TRUE(core.serves("j"));
  EXPECT_TRUE(logged("joined at (3, 0.5)"));
  EXPECT_EQ(state(Vec2(3.01, 0.5), 12, 1.05, joiner), Coordinator::Intake::Accepted);
  EXPECT_EQ(state(Vec2(3.02, 0.5), 13, 1.10, joiner), Coordinator::Intake::Accepted);
}

TEST_F(Joining, AnotherProcessCannotPlaceTheJoiner) {
  EXPECT_EQ(state(Vec2(-3, 0), 1, 0.5, other), Coordinator::Intake::Ignored);
  EXPECT_FALSE(core.serves("j"));
  ASSERT_EQ(state(Vec2(3, 0.5), 2, 0.6, joiner), Coordinator::Intake::Accepted);
  EXPECT_TRUE(logged("joined at (3, 0.5)"));
  EXPECT_EQ(state(Vec2(3.01, 0.5), 3, 0.65, joiner), Coordinator::Intake::Accepted);
}

}  // namespace
}  // namespace fleet
