#pragma once
// Nominal waypoint paths around static walls, planned with OMPL (RRT-Connect on
// R^2 with exact segment-vs-wall motion checks) and shortened by line of sight.
#include <cstdint>
#include <string>
#include <vector>

#include "fleet/geometry/aabb.hpp"
#include "fleet/geometry/wall_map.hpp"

namespace fleet {

struct PlannerOptions {
  double margin = 0.05;      ///< clearance kept beyond the agent radius, metres
  double time_limit = 1.0;   ///< OMPL budget per query, seconds (a safety net: see max_iterations)
  /// RRT-Connect iterations per query at most: the budget that decides, so that a query
  /// gives the same answer however loaded the machine (the time limit alone made an
  /// unreachable goal's answer depend on the CPU; a real-time run replans around stale
  /// agents, and the fault simulator must replay bit for bit).
  std::uint64_t max_iterations = 200000;
  /// RRT-Connect runs per sampled query (each with its own seed and iteration budget),
  /// the shortest path after shortening kept: more finds the short way round a row of
  /// shelves more often, at that many times the planning cost. 1: the paper's setting.
  std::uint32_t tries = 1;
};

enum class PlanStatus { Ok, StartInvalid, GoalInvalid, Unreachable };

const char* to_string(PlanStatus s);

struct PlanResult {
  PlanStatus status = PlanStatus::Unreachable;
  std::vector<Vec2> waypoints;  ///< start first, goal last (world frame, metres)
  double inflation = 0.0;       ///< clearance every segment keeps from every wall, metres
  double planning_time = 0.0;   ///< wall-clock seconds spent in this call
  bool used_sampling = false;   ///< false when the straight line was already clear
  std::string message;          ///< why it failed, for logs and status topics

  bool ok() const { return status == PlanStatus::Ok; }
};

/// A query whose RRT-Connect tries run a few at a time (real time: one path's tries
/// spread over ticks, so that no tick holds them all). NominalPlanner::plan is
/// begin_plan, then every try, then `result`: the same path for the same seed.
struct PlanSteps {
  PlanResult result;        ///< the checks' outcome; while sampling, the shortest path so far
  Vec2 start{0.0, 0.0}, goal{0.0, 0.0};
  double radius = 0.0;
  std::uint64_t seed = 0;
  std::uint32_t next_try = 0, tries = 0;  ///< tries run, and due
  bool done() const { return next_try >= tries; }
};

class NominalPlanner {
 public:
  /// `walls` must outlive the planner.
  NominalPlanner(const WallMap& walls, const Aabb& bounds, PlannerOptions options = {});

  /// A path for a disc of `radius` metres from `start` to `goal`. Every segment keeps
  /// `radius + margin` from the walls and the bounds; when the start or goal sits
  /// closer than that (but not inside), the margin shrinks to what they allow, so
  /// replanning from anywhere an agent can be works. Same inputs and seed, same path.
  PlanResult plan(const Vec2& start, const Vec2& goal, double radius, std::uint64_t seed) const;
  /// The checks of plan() (and the straight line): done at once unless it must sample.
  PlanSteps begin_plan(const Vec2& start, const Vec2& goal, double radius, std::uint64_t seed) const;
  /// Runs up to `tries` more of the query's tries (about 1.2 ms each in a generated
  /// warehouse of 200 robots on this machine).
  void step_plan(PlanSteps& p, std::uint32_t tries) const;

  /// Clearance of point p from walls and bounds, capped at `range` (negative inside).
  double clearance(const Vec2& p, double range) const;
  /// True when segment [a, b] keeps at least `inflation` from walls and bounds.
  bool segment_clear(const Vec2& a, const Vec2& b, double inflation) const;

 private:
  std::vector<Vec2> shorten(const std::vector<Vec2>& path, double inflation) const;
  /// One RRT-Connect query: the raw path, empty when none was found in the budget.
  std::vector<Vec2> rrt_connect(const Vec2& start, const Vec2& goal, double inflation, std::uint64_t seed,
                                std::uint64_t& iterations, bool& timed_out) const;

  const WallMap& walls_;
  Aabb bounds_;
  PlannerOptions options_;
};

}  // namespace fleet
