#pragma once
// Lifelong operation in process: a warehouse whose tasks keep arriving (a Poisson
// stream of "pick at a shelf, then drop at a station"), a Dispatcher that gives them to
// free robots, and the fleet controller running until a simulated duration. Idle robots
// drive back to their homes (their start positions), out of the aisles' way. Unlike the
// Simulator it keeps no per-tick record (an hour of a thousand robots would not fit): the
// verdict is measured on the robots' states at every tick as the run goes. Deterministic:
// the same world, options and seeds give the same run. World frame, metres, seconds.
#include <cstdint>
#include <string>
#include <vector>

#include "fleet/control/fleet_controller.hpp"
#include "fleet/lifelong/task.hpp"
#include "fleet/lifelong/task_runner.hpp"
#include "fleet/scenario/scenario.hpp"

namespace fleet {

/// A generated warehouse (scenario_generator's: 1 m x 6 m shelves, 2 m aisles, 2.5 m
/// cross aisles) inside 0.1 m perimeter walls, with the places tasks name.
struct LifelongWorld {
  Scenario scenario;            ///< agents at their homes (goal = start)
  std::vector<Vec2> picks;      ///< in the aisles, 0.45 m from a shelf's long face
  std::vector<Vec2> stations;   ///< along the bottom and top edges, one per aisle on each
};

/// `agents` robots on `area_per_agent` m^2 of free floor each; throws
/// std::invalid_argument as generate_scenario does.
LifelongWorld make_lifelong_warehouse(std::size_t agents, std::uint64_t seed, double area_per_agent = 6.0);

/// The task stream of a lifelong run: Poisson arrivals at `rate` per s over
/// `duration_s`, each "pick at a shelf, then drop at a station" (both drawn uniformly,
/// `dwell_s` at each), ids t1, t2, ... with the simulated s each arrives at. The same
/// seed gives the same stream (run_lifelong's, and fleet_lifelong's over DDS).
std::vector<std::pair<double, Task>> lifelong_tasks(const LifelongWorld& world, double rate, double duration_s,
                                                    std::uint64_t seed, double dwell_s);

struct LifelongOptions {
  /// planner_tries below 2 is raised to 24: one RRT-Connect path in a warehouse often
  /// goes round the far end of a shelf row (a detour of tens of metres).
  FleetControllerOptions controller;
  double duration_s = 600.0;      ///< simulated s
  double arrival_rate = 0.1;      ///< tasks per simulated s (Poisson)
  std::uint64_t task_seed = 1;    ///< the task stream's draws
  double dwell_s = 2.0;           ///< at the pick and at the station, s
  /// A robot with somewhere to go that has not come `progress_step` m nearer to it
  /// (straight-line distance) for this long is reported (once per episode).
  double stall_report_s = 60.0;
  double progress_step = 0.1;     ///< m
  /// m from a stop at which a robot takes it for itself, or waits while another holds it
  /// (0: stops are not held).
  double hold_stops_from = 2.0;
  /// Without progress this long (and again after each further such interval), a robot
  /// plans its way anew from where it is (0: never).
  double replan_after_s = 30.0;
  /// RRT-Connect tries per tick for the legs and replans (TaskRunnerOptions; 0: each
  /// plan whole, as this run has always done; the daemon in real time: 6).
  std::uint32_t plan_tries_per_tick = 0;
  /// Tasks given besides the stream (arrival_rate 0: these only), with the simulated s
  /// each arrives at.
  std::vector<std::pair<double, Task>> tasks;
};

struct LifelongResult {
  double simulated_s = 0.0, wall_s = 0.0;
  std::uint64_t ticks = 0;
  std::uint64_t tasks_arrived = 0, tasks_completed = 0, tasks_open = 0;  ///< open: queued or active at the end
  std::uint64_t tasks_refused = 0, tasks_abandoned = 0;                  ///< at acceptance; unreachable when assigned
  double throughput_per_hour = 0.0;  ///< tasks completed per simulated hour
  /// From acceptance to the end of the last dwell, completed tasks, s (-1: none).
  double latency_median = -1.0, latency_p95 = -1.0, latency_max = -1.0;
  double wait_median = -1.0;         ///< from acceptance to assignment, s
  double idle_share = 0.0;           ///< of robot-seconds, those with no task
  std::uint64_t deadlocks = 0, perturbations = 0;
  /// Pairs of robots (and robots and walls) that came to overlap, counted once per
  /// episode, on the measured states of every tick; beyond 1e-6 m.
  std::uint64_t collisions = 0, wall_collisions = 0;
  double min_separation = 1e9, min_wall_clearance = 1e9;  ///< m
  double longest_without_progress_s = 0.0;
  std::string longest_without_progress;  ///< who, and when
  std::vector<StallReport> stalls;
  std::uint64_t stall_replans = 0;   ///< new plans for lack of progress (replan_after_s)
  /// Per tick, CPU ms: the safety filter (or ORCA's step), and the whole controller tick.
  double filter_ms_median = 0.0, filter_ms_p99 = 0.0, filter_ms_max = 0.0;
  double tick_ms_median = 0.0, tick_ms_p99 = 0.0;
  int largest_component = 0;
};

LifelongResult run_lifelong(const LifelongWorld& world, const LifelongOptions& options);

}  // namespace fleet
