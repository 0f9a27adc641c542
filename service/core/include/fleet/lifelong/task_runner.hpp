#pragma once
// Carries out a Dispatcher's tasks with a FleetController: sends each robot to its
// task's stops in turn, dwells there, sends it home when the task ends, and watches
// its progress. Used alike by run_lifelong (in process) and the daemon's Coordinator.
// The rules, each from a run that stalled without it (docs/operations.md, "Tasks"):
//   * a stop is a place one robot holds at a time, from `hold_stops_from` m away; the
//     next robot waits where it is until the place is free;
//   * a robot without progress for `replan_after_s` plans its way anew round the
//     robots at rest near it;
//   * one without progress for `stall_report_s` is reported (once per episode).
// The caller gives the robots' measured states and a clock (s) at each call; world
// frame, metres, seconds.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "fleet/control/fleet_controller.hpp"
#include "fleet/lifelong/dispatcher.hpp"

namespace fleet {

struct TaskRunnerOptions {
  /// A robot with somewhere to go that has not come `progress_step` m nearer to it
  /// (straight-line distance) for this long is reported (once per episode).
  double stall_report_s = 60.0;
  double progress_step = 0.1;  ///< m
  /// m from a stop at which a robot takes it for itself, or waits while another holds
  /// it (0: stops are not held).
  double hold_stops_from = 2.0;
  /// Without progress this long (and again after each further such interval), a robot
  /// plans its way anew from where it is (0: never).
  double replan_after_s = 30.0;
  /// RRT-Connect tries run per call of advance() (a tick), over every robot's pending
  /// plan in turn; a robot whose plan is pending keeps its current path meanwhile. 0:
  /// each plan whole when it is asked for (in process, where a tick has no deadline;
  /// in real time a shortest-of-24 plan, about 30 ms, held up the tick it fell in).
  std::uint32_t plan_tries_per_tick = 0;
};

/// One robot that went too long without progress.
struct StallReport {
  std::string agent, task;  ///< task "" : on its way home
  double since = 0.0;       ///< s, its last progress
  double at = 0.0;          ///< s, when reported
  Vec2 position{0.0, 0.0}, target{0.0, 0.0};  ///< m
};

class TaskRunner {
 public:
  explicit TaskRunner(TaskRunnerOptions options = {}) : o_(options) {}

  /// Where robot i parks when it has no task (its start, m).
  void set_home(std::size_t i, const Vec2& home);
  /// Accepts a task (Dispatcher::add); a task restored from a journal resumes at stop
  /// `resume_stop` with `laps` rounds done. Returns "" or the refusal.
  std::string add(Task task, double now, const std::vector<std::string>& known_agents,
                  std::size_t resume_stop = 0, std::uint64_t laps = 0);
  /// Cancels a task; its robot, if it had one, drives home. "" or why not.
  std::string cancel(const std::string& id, double now, FleetController& c, const std::vector<AgentState>& states);
  /// After a tick, with the states it led to: stops reached, dwells over, progress,
  /// replans and stall reports.
  void advance(double now, FleetController& c, const std::vector<AgentState>& states);
  /// Gives queued tasks to free robots (Dispatcher::assign) and sends them off. Robot i
  /// may take a task only if `available` is empty or available[i] (the daemon: it is
  /// heard from and not driving to an operator's goal). Runs when something changed,
  /// and once a second while tasks wait (availability changes outside this class).
  void dispatch(double now, FleetController& c, const std::vector<AgentState>& states,
                const std::vector<char>& available = {});
  /// Robot i was given a goal by someone else (an operator): it stops driving home.
  void forget_trip(std::size_t i);

  const Dispatcher& board() const { return board_; }
  /// Dispatcher::forget_ended.
  std::vector<std::string> forget_ended(std::size_t keep) { return board_.forget_ended(keep); }
  bool busy(std::size_t i) const { return board_.task_of(i) != nullptr; }
  /// Robot i has no task and drives home or is there.
  bool idle(std::size_t i) const;
  /// Robot i has been reported for going without progress, and has made none since.
  bool stalled(std::size_t i) const { return i < robots_.size() && robots_[i].reported; }
  /// Ids of the tasks whose status changed since the last call, in order.
  std::vector<std::string> take_changed();
  /// Reports not yet taken (take_stalls), and the total.
  std::vector<StallReport> take_stalls();

  struct Totals {
    std::uint64_t completed = 0, abandoned = 0, stall_replans = 0, stall_reports = 0;
    double longest_without_progress_s = 0.0;
    std::string longest_without_progress;  ///< who, and when
  };
  const Totals& totals() const { return totals_; }

 private:
  /// What one robot is doing.
  struct Robot {
    Vec2 target{0.0, 0.0};
    bool travelling = false;     ///< has somewhere to go (a stop, or home)
    bool to_stop = false;        ///< that place is its task's stop
    double dwell_until = -1.0;   ///< dwelling at a stop until then (s)
    double best = 0.0;           ///< nearest it came to target, m
    double progress_at = 0.0;    ///< s, when it last came progress_step nearer
    bool reported = false;
    bool waiting = false;        ///< its next stop is another robot's: it stays put until freed
    int replans = 0;             ///< new plans for lack of progress, this episode
    // A plan being made a few tries a tick (plan_tries_per_tick), and what it is for.
    bool planning = false;
    GoalPlan plan;
    Vec2 plan_target{0.0, 0.0};
    bool plan_to_stop = false, plan_replan = false, plan_around = false;
  };
  using Place = std::pair<double, double>;  ///< a stop, by its position

  Robot& robot(std::size_t i);
  /// Robot i drives to `to`: a stop of its task, or home. It gives up the place it held.
  void go(std::size_t i, const Vec2& to, bool to_stop, double now, FleetController& c,
          const std::vector<AgentState>& states);
  void go_home(std::size_t i, double now, FleetController& c, const std::vector<AgentState>& states);
  void release(std::size_t i);
  void advance_one(std::size_t i, double now, FleetController& c, const std::vector<AgentState>& states);
  void replan_past_parked(std::size_t i, const Vec2& target, double now, FleetController& c,
                          const std::vector<AgentState>& states);
  /// plan_tries_per_tick: plan `p` for robot i pends (or, done at once, is taken).
  void start_plan(std::size_t i, GoalPlan p, double now, FleetController& c, const std::vector<AgentState>& states);
  /// Runs this call's tries over the pending plans; takes the ones that finish.
  void step_plans(double now, FleetController& c, const std::vector<AgentState>& states);
  void finish_plan(std::size_t i, double now, FleetController& c, const std::vector<AgentState>& states);
  /// The leg to `to` could not be planned: a stop's task is abandoned.
  void leg_failed(std::size_t i, const std::string& error, bool to_stop, double now, FleetController& c);
  void changed(const std::string& id);

  TaskRunnerOptions o_;
  Dispatcher board_;
  std::vector<Robot> robots_;
  std::vector<std::optional<Vec2>> homes_;
  std::map<Place, std::size_t> holder_;  ///< place -> the robot driving to it or at it
  std::map<std::size_t, Place> held_;    ///< robot -> the place it holds
  std::vector<std::size_t> plan_queue_;  ///< robots with a pending plan, oldest first
  bool reassign_ = false;
  double last_dispatch_ = -1e18;
  std::vector<std::string> changed_;
  std::vector<StallReport> stalls_;
  Totals totals_;
};

}  // namespace fleet
