// Issue 23: tasks in the daemon's core. The Coordinator refuses a bad task by name and
// changes nothing, runs an accepted one stop by stop over its ticks (the robots
// integrated here, lockstep), journals each step, sends the robot home at the end or
// when the task is cancelled, refuses an operator's goal for a robot doing a task, and
// takes back from a journal the tasks that had not ended, each at its stop.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "fleet/coordination/coordinator.hpp"
#include "fleet/dynamics/double_integrator.hpp"
#include "fleet/lifelong/lifelong_run.hpp"
#include "fleet/scenario/scenario_loader.hpp"

namespace fleet {
namespace {

struct MemoryTaskJournal : TaskJournal {
  std::vector<JournaledTask> rows;
  std::string fail;
  bool record_task(const JournaledTask& t, std::string* error) override {
    if (!fail.empty()) {
      *error = fail;
      return false;
    }
    rows.push_back(t);
    return true;
  }
};

CoordinatorOptions lockstep() {
  CoordinatorOptions o;
  o.lockstep = true;
  return o;
}

/// A lockstep coordinator over a small generated warehouse, its robots integrated
/// from the commands it sends.
struct Tasks : ::testing::Test {
  LifelongWorld w = make_lifelong_warehouse(4, 1);
  Coordinator core{w.scenario, lockstep()};
  MemoryTaskJournal journal;
  std::vector<AgentState> states;
  std::uint64_t k = 0;
  double now = 0.0;

  void SetUp() override {
    core.set_task_journal(&journal);
    for (const AgentSpec& a : w.scenario.agents) states.push_back({a.start, Vec2::Zero()});
    step();  // every robot heard from
  }
  /// One lockstep tick: the states of tick k in, the commands integrated.
  void step() {
    const double dt = w.scenario.controller.dt;
    for (std::size_t i = 0; i < states.size(); ++i) {
      StateReport m;
      m.agent_id = w.scenario.agents[i].id;
      m.position = states[i].position;
      m.velocity = states[i].velocity;
      m.tick = k;
      m.sender = SenderId{{static_cast<std::uint8_t>(i + 1)}};
      ASSERT_EQ(core.receive_state(m, now), Coordinator::Intake::Accepted);
    }
    ASSERT_TRUE(core.poll(now).run_tick);
    const CoordinatorTick& t = core.begin_tick(now);
    for (const AgentCommandOut& c : t.commands) {
      const AgentSpec& spec = w.scenario.agents[c.agent];
      states[c.agent] = integrate(
          states[c.agent], within_limits(states[c.agent].velocity, c.acceleration, spec.max_accel, spec.max_speed, dt),
          dt);
    }
    core.end_tick(now);
    ++k;
    now += dt;
  }
  const TaskStatus* status(const std::string& id) const { return core.tasks().board().status(id); }
  /// Ticks until task `id` is in `state` (at most `seconds` simulated).
  bool run_until(const std::string& id, TaskState state, double seconds) {
    for (const double end = now + seconds; now < end;) {
      step();
      if (status(id) && status(id)->state == state) return true;
    }
    return false;
  }
  std::size_t index_of(const std::string& agent) const { return core.index_of(agent); }
};

TEST_F(Tasks, ARefusedTaskNamesWhatIsWrongAndChangesNothing) {
  const Aabb& shelf = w.scenario.world.walls[0].shape.bounds();
  const Vec2 in_shelf = 0.5 * (shelf.min + shelf.max);
  auto refusal = [&](Task t) {
    const TaskDecision d = core.add_task(std::move(t), "task request 1");
    EXPECT_FALSE(d.accepted);
    return d.reason;
  };
  EXPECT_NE(refusal({"in-shelf", {{w.picks[0], 1.0}, {in_shelf, 0.0}}, false, 0, ""})
                .find("task request 1 rejected: task 'in-shelf', stop 2"),
            std::string::npos);
  EXPECT_EQ(refusal({"x", {{w.picks[0], 0.0}}, false, 0, "nobody"}),
            "task request 1 rejected: agent 'nobody' is not in the fleet");
  EXPECT_NE(refusal({"nan", {{Vec2(std::nan(""), 1.0), 0.0}}, false, 0, ""}).find("not finite"), std::string::npos);
  EXPECT_NE(refusal({"far", {{Vec2(1e300, 1.0), 0.0}}, false, 0, ""}).find("outside the world"), std::string::npos);
  EXPECT_NE(refusal({"long-dwell", {{w.picks[0], 1e9}}, false, 0, ""}).find("dwell"), std::string::npos);
  EXPECT_TRUE(core.tasks().board().list().empty());
  EXPECT_TRUE(journal.rows.empty()) << "a refused task is not journaled";
  ASSERT_TRUE(core.add_task({"ok", {{w.picks[0], 0.0}}, false, 0, ""}, "task request 2").accepted);
  EXPECT_EQ(refusal({"ok", {{w.picks[1], 0.0}}, false, 0, ""}), "task request 1 rejected: task 'ok' exists already");
  journal.fail = "disk I/O error";
  EXPECT_EQ(refusal({"unjournaled", {{w.picks[1], 0.0}}, false, 0, ""}),
            "task request 1 rejected: the task journal could not record it: disk I/O error");
  EXPECT_EQ(core.tasks().board().list().size(), 1u);
}

TEST_F(Tasks, AnUnreachableStopIsRefused) {
  // A walled-in box in the middle of an open world: a stop inside cannot be reached.
  const Scenario s = parse_scenario(R"(
name: box
world:
  bounds: {min: [-6, -6], max: [6, 6]}
  walls:
    - {name: s, polygon: [[1, 1], [4, 1], [4, 1.2], [1, 1.2]]}
    - {name: n, polygon: [[1, 3.8], [4, 3.8], [4, 4], [1, 4]]}
    - {name: w, polygon: [[1, 1], [1.2, 1], [1.2, 4], [1, 4]]}
    - {name: e, polygon: [[3.8, 1], [4, 1], [4, 4], [3.8, 4]]}
agents:
  - {id: a, start: [-4, -4], goal: [-4, -4]}
)",
                                    "box");
  Coordinator c(s, lockstep());
  StateReport m;
  m.agent_id = "a";
  m.position = Vec2(-4, -4);
  ASSERT_EQ(c.receive_state(m, 0.0), Coordinator::Intake::Accepted);
  const TaskDecision d = c.add_task({"boxed", {{Vec2(-2, -2), 0.0}, {Vec2(2.5, 2.5), 0.0}}, false, 0, ""}, "task request 3");
  EXPECT_FALSE(d.accepted);
  EXPECT_NE(d.reason.find("stop 2 (2.5, 2.5) is unreachable from stop 1"), std::string::npos) << d.reason;
}

TEST_F(Tasks, ATaskRunsStopByStopIsJournaledAtEachAndItsRobotGoesHome) {
  const Task t{"t1", {{w.picks[0], 1.0}, {w.stations[0], 1.0}}, false, 0, ""};
  ASSERT_TRUE(core.add_task(t, "task request 4").accepted);
  ASSERT_EQ(journal.rows.size(), 1u) << "recorded before it was accepted";
  EXPECT_EQ(journal.rows[0].state, TaskState::Queued);
  EXPECT_EQ(core.take_task_changes(), std::vector<std::string>{"t1"});
  ASSERT_TRUE(run_until("t1", TaskState::Active, 1.0)) << "a free robot takes it at the next tick";
  const std::string agent = status("t1")->agent;
  ASSERT_TRUE(run_until("t1", TaskState::Done, 120.0)) << "not done in 120 s";
  const std::size_t i = index_of(agent);
  EXPECT_LT((states[i].position - w.stations[0]).norm(), 0.2) << "it ended at the station";
  EXPECT_EQ(core.take_task_changes().back(), "t1");
  // Journaled: queued, active at stop 0, at stop 1, done.
  std::vector<std::pair<TaskState, std::size_t>> steps;
  for (const JournaledTask& r : journal.rows) steps.push_back({r.state, r.stop});
  EXPECT_EQ(steps, (std::vector<std::pair<TaskState, std::size_t>>{
                       {TaskState::Queued, 0}, {TaskState::Active, 0}, {TaskState::Active, 1}, {TaskState::Done, 1}}));
  EXPECT_EQ(journal.rows.back().agent, agent);
  for (int n = 0; n < 1200 && (states[i].position - w.scenario.agents[i].start).norm() > 0.2; ++n) step();
  EXPECT_LT((states[i].position - w.scenario.agents[i].start).norm(), 0.2) << "it drove home";
}

TEST_F(Tasks, AGoalForARobotDoingATaskIsRefusedAndCancellingSendsItHome) {
  ASSERT_TRUE(core.add_task({"patrol", {{w.picks[0], 0.5}, {w.picks[1], 0.5}}, true, 0, "r0"}, "task request 5").accepted);
  ASSERT_TRUE(run_until("patrol", TaskState::Active, 1.0));
  EXPECT_EQ(status("patrol")->agent, "r0");
  const std::size_t i = index_of("r0");
  for (int n = 0; n < 40; ++n) step();
  const GoalDecision g = core.decide_goal("r0", "goal request 9", w.picks[2]);
  EXPECT_EQ(g.kind, GoalDecision::Kind::Rejected);
  EXPECT_EQ(g.reason, "goal request 9 rejected: agent 'r0' is doing task 'patrol' (cancel the task first)");
  EXPECT_EQ(core.reason(i), g.reason) << "the status says it (fleet_ctl goal reads the answer there)";
  EXPECT_EQ(core.controller().spec(i).goal, w.picks[0]);
  const TaskDecision c = core.cancel_task("patrol", "task request 6");
  EXPECT_TRUE(c.accepted) << c.reason;
  EXPECT_EQ(status("patrol")->state, TaskState::Cancelled);
  EXPECT_EQ(core.task_reason("patrol"), "cancelled by task request 6");
  EXPECT_EQ(core.controller().spec(i).goal, w.scenario.agents[i].start) << "it drives home";
  EXPECT_EQ(journal.rows.back().state, TaskState::Cancelled);
  EXPECT_FALSE(core.cancel_task("patrol", "task request 7").accepted);
  EXPECT_EQ(core.cancel_task("nope", "task request 8").reason, "task request 8 rejected: no task 'nope'");
  EXPECT_EQ(core.decide_goal("r0", "goal request 10", w.picks[2]).kind, GoalDecision::Kind::Accepted);
}

TEST_F(Tasks, TasksTheJournalHeldResumeAtTheirStopAndEndedOnesStayEnded) {
  Coordinator next(w.scenario, lockstep());
  const Task patrol{"patrol", {{w.picks[0], 0.0}, {w.picks[1], 0.0}, {w.picks[2], 0.0}}, true, 0, ""};
  const Task done{"done", {{w.picks[3], 0.0}}, false, 0, ""};
  EXPECT_EQ(next.restore_tasks({{patrol, TaskState::Active, 2, 5, "r1", ""}, {done, TaskState::Done, 0, 0, "r2", ""}}),
            1u);
  EXPECT_EQ(next.tasks().board().list().size(), 1u);
  const TaskStatus* s = next.tasks().board().status("patrol");
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->state, TaskState::Queued);
  EXPECT_EQ(s->laps, 5u);
  // Its first assignment sends the robot to stop 3, where it was.
  std::vector<AgentState> st;
  for (const AgentSpec& a : w.scenario.agents) st.push_back({a.start, Vec2::Zero()});
  for (std::size_t i = 0; i < st.size(); ++i) {
    StateReport m;
    m.agent_id = w.scenario.agents[i].id;
    m.position = st[i].position;
    m.sender = SenderId{{static_cast<std::uint8_t>(i + 1)}};
    ASSERT_EQ(next.receive_state(m, 0.0), Coordinator::Intake::Accepted);
  }
  ASSERT_TRUE(next.poll(0.0).run_tick);
  next.begin_tick(0.0);
  next.end_tick(0.0);
  ASSERT_EQ(s->state, TaskState::Active);
  EXPECT_EQ(s->agent, "r1") << "an active task resumes with the robot that had it";
  EXPECT_EQ(s->stop, 2u);
  EXPECT_EQ(next.controller().spec(next.index_of(s->agent)).goal, w.picks[2]);
}

}  // namespace
}  // namespace fleet
