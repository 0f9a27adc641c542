// Accepted goals outlive the coordinator (issue 22): a goal is recorded in the journal
// before it is taken, refused when it cannot be recorded, and a coordinator given a
// previous one's goals gives each agent its own with the agent's first state.
#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "fleet/coordination/coordinator.hpp"
#include "fleet/scenario/scenario_loader.hpp"

namespace fleet {
namespace {

/// A journal in memory; `fail` makes every record fail with that reason.
struct MemoryJournal : GoalJournal {
  std::vector<JournaledGoal> goals;
  std::string fail;
  std::function<void(const JournaledGoal&)> on_record;
  bool record(const JournaledGoal& g, std::string* error) override {
    if (on_record) on_record(g);
    if (!fail.empty()) {
      *error = fail;
      return false;
    }
    goals.push_back(g);
    return true;
  }
};

struct JournaledGoals : ::testing::Test {
  Scenario scenario = load_scenario(std::string(FLEET_SCENARIO_DIR) + "/hallway.yaml");
  std::vector<std::string> lines;
  Coordinator core{scenario, CoordinatorOptions{},
                   [this](LogLevel, const std::string& line) { lines.push_back(line); }};
  MemoryJournal journal;

  void SetUp() override { core.set_goal_journal(&journal); }
  Coordinator::Intake state(const std::string& id, Vec2 p, std::uint64_t tick, double now) {
    StateReport m;
    m.agent_id = id;
    m.position = p;
    m.tick = tick;
    m.sender = SenderId{{id == "a" ? std::uint8_t{1} : std::uint8_t{2}}};
    return core.receive_state(m, now);
  }
  const Vec2& goal_of(std::size_t i) const { return core.controller().spec(i).goal; }
  bool logged(const std::string& fragment) const {
    for (const std::string& l : lines)
      if (l.find(fragment) != std::string::npos) return true;
    return false;
  }
};

TEST_F(JournaledGoals, AnAcceptedGoalIsRecordedBeforeItIsTaken) {
  ASSERT_EQ(state("a", Vec2(-4, 0), 0, 0.0), Coordinator::Intake::Accepted);
  bool taken_before_record = true;
  journal.on_record = [&](const JournaledGoal&) { taken_before_record = goal_of(0) == Vec2(2, 0.5); };
  const GoalDecision d = core.decide_goal("a", "goal request 7", Vec2(2, 0.5));
  EXPECT_EQ(d.kind, GoalDecision::Kind::Accepted) << d.reason;
  EXPECT_FALSE(taken_before_record) << "the goal was taken before the journal had it";
  ASSERT_EQ(journal.goals.size(), 1u);
  EXPECT_EQ(journal.goals[0].agent_id, "a");
  EXPECT_EQ(journal.goals[0].goal, Vec2(2, 0.5));
  EXPECT_EQ(journal.goals[0].request, "goal request 7");
  EXPECT_EQ(goal_of(0), Vec2(2, 0.5));
}

TEST_F(JournaledGoals, AGoalTheJournalCannotRecordIsRefusedAndNothingChanges) {
  ASSERT_EQ(state("a", Vec2(-4, 0), 0, 0.0), Coordinator::Intake::Accepted);
  const std::vector<Vec2> path = core.controller().path(0);
  journal.fail = "disk I/O error";
  const GoalDecision d = core.decide_goal("a", "goal request 8", Vec2(2, 0.5));
  EXPECT_EQ(d.kind, GoalDecision::Kind::Rejected);
  EXPECT_EQ(d.reason, "goal request 8 rejected: the goal journal could not record it: disk I/O error");
  EXPECT_EQ(goal_of(0), Vec2(4, 0)) << "the scenario's goal is kept";
  EXPECT_EQ(core.controller().path(0), path);
  EXPECT_EQ(core.reason(0), d.reason);
}

TEST_F(JournaledGoals, ARefusedGoalIsNotRecorded) {
  ASSERT_EQ(state("a", Vec2(-4, 0), 0, 0.0), Coordinator::Intake::Accepted);
  EXPECT_EQ(core.decide_goal("a", "goal request 9", Vec2(0, 1.0)).kind, GoalDecision::Kind::Rejected);  // a wall
  EXPECT_EQ(core.decide_goal("a", "goal request 10", Vec2(std::nan(""), 0)).kind, GoalDecision::Kind::Rejected);
  EXPECT_EQ(core.decide_goal("zed", "goal request 11", Vec2(1, 0)).kind, GoalDecision::Kind::UnknownAgent);
  EXPECT_TRUE(journal.goals.empty());
}

TEST_F(JournaledGoals, ARestoredGoalIsTakenWithTheAgentsFirstStateFromWhereItIs) {
  core.restore_goals({{"a", Vec2(-1, 0.5), "goal request 7"}});
  EXPECT_EQ(goal_of(0), Vec2(4, 0)) << "no state yet: the scenario's goal stands";
  // A restarted daemon finds the agent on its way, away from its start.
  ASSERT_EQ(state("a", Vec2(-3, 0), 40, 0.0), Coordinator::Intake::Accepted);
  EXPECT_EQ(goal_of(0), Vec2(-1, 0.5));
  EXPECT_TRUE(core.controller().has_goal(0));
  EXPECT_EQ(core.controller().path(0).front(), Vec2(-3, 0)) << "planned from where the agent is";
  EXPECT_EQ(core.reason(0), "goal request 7 restored from the goal journal: goal (-1, 0.5)");
  EXPECT_TRUE(journal.goals.empty()) << "restoring is not a new record";
  // Once only: a later state changes nothing.
  ASSERT_EQ(state("a", Vec2(-3, 0), 41, 0.05), Coordinator::Intake::Accepted);
  EXPECT_EQ(goal_of(0), Vec2(-1, 0.5));
}

TEST_F(JournaledGoals, ARestoredGoalThatCannotBePlannedAnyMoreIsDroppedWithAWarning) {
  core.restore_goals({{"a", Vec2(0, 1.0), "goal request 7"}, {"b", Vec2(std::nan(""), 0), "web goal 2"}});
  ASSERT_EQ(state("a", Vec2(-4, 0), 0, 0.0), Coordinator::Intake::Accepted);
  ASSERT_EQ(state("b", Vec2(4, 0), 0, 0.0), Coordinator::Intake::Accepted);
  EXPECT_EQ(goal_of(0), Vec2(4, 0));
  EXPECT_EQ(goal_of(1), Vec2(-4, 0));
  EXPECT_TRUE(logged("agent 'a': journaled goal request 7 (goal (0, 1)) not restored: "));
  EXPECT_TRUE(logged("agent 'b': journaled web goal 2 (goal (nan, 0)) not restored: goal is not finite"));
}

TEST_F(JournaledGoals, AGoalDecidedBeforeTheFirstStateSupersedesTheRestoredOne) {
  core.restore_goals({{"a", Vec2(-1, 0.5), "goal request 7"}});
  EXPECT_EQ(core.decide_goal("a", "goal request 12", Vec2(1, -0.5)).kind, GoalDecision::Kind::Accepted);
  ASSERT_EQ(state("a", Vec2(-4, 0), 0, 0.0), Coordinator::Intake::Accepted);
  EXPECT_EQ(goal_of(0), Vec2(1, -0.5));
}

TEST_F(JournaledGoals, AJoinerTakesItsRestoredGoalWithItsFirstState) {
  core.restore_goals({{"j", Vec2(3, -0.5), "goal request 3"}});
  Announcement a;
  a.agent_id = "j";
  a.radius = 0.2;
  a.max_accel = 1.0;
  a.max_speed = 0.5;
  a.sender = SenderId{{2}};
  ASSERT_FALSE(core.announce(a, 0.0).refused);
  ASSERT_EQ(state("j", Vec2(0, 0), 5, 0.1), Coordinator::Intake::Accepted);
  ASSERT_TRUE(core.serves("j"));
  EXPECT_EQ(goal_of(2), Vec2(3, -0.5));
  EXPECT_TRUE(core.controller().has_goal(2));
}

}  // namespace
}  // namespace fleet
