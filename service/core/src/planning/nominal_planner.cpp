#include "fleet/planning/nominal_planner.hpp"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>
#include <sstream>

#include "fleet/geometry/segment.hpp"
#include "fleet/random/derive_seed.hpp"

namespace fleet {

namespace ob = ompl::base;
namespace og = ompl::geometric;

const char* to_string(PlanStatus s) {
  switch (s) {
    case PlanStatus::Ok: return "ok";
    case PlanStatus::StartInvalid: return "start_invalid";
    case PlanStatus::GoalInvalid: return "goal_invalid";
    case PlanStatus::Unreachable: return "unreachable";
  }
  return "unknown";
}

namespace {

double path_length(const std::vector<Vec2>& path) {
  double l = 0.0;
  for (std::size_t k = 1; k < path.size(); ++k) l += (path[k] - path[k - 1]).norm();
  return l;
}

// OMPL seeds every RNG it creates from one process-wide generator, so a
// reproducible plan needs that generator reseeded and no concurrent planning.
std::mutex& ompl_mutex() {
  static std::mutex m;
  return m;
}

Vec2 to_vec(const ob::State* s) {
  const auto* r = s->as<ob::RealVectorStateSpace::StateType>();
  return {r->values[0], r->values[1]};
}

// Exact continuous check: a motion is valid when the whole segment keeps the
// inflation from every wall (no discretisation, so no corner is ever cut).
class SegmentValidator : public ob::MotionValidator {
 public:
  SegmentValidator(const ob::SpaceInformationPtr& si, const NominalPlanner& planner,
                   double inflation)
      : ob::MotionValidator(si), planner_(planner), inflation_(inflation) {}

  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    return planner_.segment_clear(to_vec(s1), to_vec(s2), inflation_);
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    if (checkMotion(s1, s2)) return true;
    // Bisect for the last valid fraction; callers only use it as a hint.
    double lo = 0.0, hi = 1.0;
    const Vec2 a = to_vec(s1), b = to_vec(s2);
    for (int i = 0; i < 20; ++i) {
      const double mid = 0.5 * (lo + hi);
      (planner_.segment_clear(a, a + mid * (b - a), inflation_) ? lo : hi) = mid;
    }
    last_valid.second = lo;
    if (last_valid.first) si_->getStateSpace()->interpolate(s1, s2, lo, last_valid.first);
    return false;
  }

 private:
  const NominalPlanner& planner_;
  double inflation_;
};

}  // namespace

NominalPlanner::NominalPlanner(const WallMap& walls, const Aabb& bounds, PlannerOptions options)
    : walls_(walls), bounds_(bounds), options_(options) {}

double NominalPlanner::clearance(const Vec2& p, double range) const {
  const double to_bounds = bounds_.contains(p) ? bounds_.inner_clearance(p) : -1.0;
  return std::min(walls_.clearance(p, range), std::min(range, to_bounds));
}

bool NominalPlanner::segment_clear(const Vec2& a, const Vec2& b, double inflation) const {
  const Aabb inner = bounds_.expanded(-inflation);
  if (!inner.contains(a) || !inner.contains(b)) return false;  // the box is convex
  return walls_.segment_clearance(a, b, inflation + 1.0) >= inflation;
}

namespace {

// Greedy line of sight: from each kept waypoint jump to the furthest visible one.
template <typename Clear>
std::vector<Vec2> line_of_sight(const std::vector<Vec2>& path, const Clear& clear) {
  std::vector<Vec2> out{path.front()};
  std::size_t i = 0;
  while (i + 1 < path.size()) {
    std::size_t j = path.size() - 1;
    while (j > i + 1 && !clear(path[i], path[j])) --j;
    out.push_back(path[j]);
    i = j;
  }
  return out;
}

// Slides each interior waypoint towards its neighbours (and the segment joining
// them) as far as the walls allow. Every accepted move shortens the path, so it
// converges to a taut path that wraps the inflated corners, whatever tree nodes
// RRT-Connect happened to return.
template <typename Clear>
void tighten(std::vector<Vec2>& path, const Clear& clear) {
  for (int sweep = 0; sweep < 100; ++sweep) {
    double gained = 0.0;
    for (std::size_t k = 1; k + 1 < path.size(); ++k) {
      const Vec2 a = path[k - 1], b = path[k + 1];
      for (const Vec2& target : {closest_point_on_segment(path[k], a, b), a, b}) {
        const Vec2 q = path[k];
        auto ok = [&](double t) {
          const Vec2 p = q + t * (target - q);
          return clear(a, p) && clear(p, b);
        };
        double lo = 0.0, hi = 1.0;
        if (ok(1.0)) {
          lo = 1.0;
        } else {
          for (int i = 0; i < 30; ++i) (ok(0.5 * (lo + hi)) ? lo : hi) = 0.5 * (lo + hi);
        }
        const Vec2 p = q + lo * (target - q);
        const double gain = (a - q).norm() + (q - b).norm() - (a - p).norm() - (p - b).norm();
        if (gain > 0.0) {
          path[k] = p;
          gained += gain;
        }
      }
    }
    if (gained < 1e-7) break;
  }
}

}  // namespace

std::vector<Vec2> NominalPlanner::shorten(const std::vector<Vec2>& path, double inflation) const {
  const auto clear = [&](const Vec2& a, const Vec2& b) { return segment_clear(a, b, inflation); };
  std::vector<Vec2> out = line_of_sight(path, clear);
  tighten(out, clear);
  return line_of_sight(out, clear);
}

std::vector<Vec2> NominalPlanner::rrt_connect(const Vec2& start, const Vec2& goal, double inflation,
                                             std::uint64_t seed, std::uint64_t& iterations, bool& timed_out) const {
  std::vector<Vec2> raw;
  {
    std::lock_guard<std::mutex> lock(ompl_mutex());
    const auto level = ompl::msg::getLogLevel();
    ompl::msg::setLogLevel(ompl::msg::LOG_NONE);  // reseeding logs a spurious error
    ompl::RNG::setSeed(static_cast<std::uint_fast32_t>(seed % 4294967291ULL) + 1U);

    auto space = std::make_shared<ob::RealVectorStateSpace>(2);
    ob::RealVectorBounds b(2);
    b.setLow(0, bounds_.min.x());
    b.setLow(1, bounds_.min.y());
    b.setHigh(0, bounds_.max.x());
    b.setHigh(1, bounds_.max.y());
    space->setBounds(b);
    og::SimpleSetup ss(space);
    const auto si = ss.getSpaceInformation();
    ss.setStateValidityChecker(
        [this, inflation](const ob::State* s) { return clearance(to_vec(s), inflation) >= inflation; });
    si->setMotionValidator(std::make_shared<SegmentValidator>(si, *this, inflation));
    ss.setPlanner(std::make_shared<og::RRTConnect>(si));
    ob::ScopedState<> s(space), g(space);
    s[0] = start.x();
    s[1] = start.y();
    g[0] = goal.x();
    g[1] = goal.y();
    ss.setStartAndGoalStates(s, g);
    // Deterministic first: RRT-Connect asks once per iteration.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(options_.time_limit);
    ss.solve(ob::PlannerTerminationCondition([&] {
      if (++iterations > options_.max_iterations) return true;
      timed_out = std::chrono::steady_clock::now() > deadline;
      return timed_out;
    }));
    const bool found = ss.haveExactSolutionPath();
    if (found)
      for (const ob::State* st : ss.getSolutionPath().getStates()) raw.push_back(to_vec(st));
    ompl::msg::setLogLevel(level);
  }
  return raw;
}

namespace {
std::string where(const Vec2& p) {
  std::ostringstream os;
  os << "(" << p.x() << ", " << p.y() << ")";
  return os.str();
}
}  // namespace

PlanSteps NominalPlanner::begin_plan(const Vec2& start, const Vec2& goal, double radius, std::uint64_t seed) const {
  const auto t0 = std::chrono::steady_clock::now();
  PlanSteps p;
  p.start = start;
  p.goal = goal;
  p.radius = radius;
  p.seed = seed;
  PlanResult& result = p.result;
  auto finish = [&](PlanStatus status, std::string message) {
    result.status = status;
    result.message = std::move(message);
    result.planning_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return p;
  };
  if (!is_finite(start)) return finish(PlanStatus::StartInvalid, "start is not finite");
  if (!is_finite(goal)) return finish(PlanStatus::GoalInvalid, "goal is not finite");
  const double range = radius + options_.margin;
  const double start_clear = clearance(start, range);
  const double goal_clear = clearance(goal, range);
  if (start_clear < radius)
    return finish(PlanStatus::StartInvalid, "start " + where(start) + " is inside a wall or out of bounds");
  if (goal_clear < radius)
    return finish(PlanStatus::GoalInvalid, "goal " + where(goal) + " is inside a wall or out of bounds");
  result.inflation = std::min({range, start_clear, goal_clear});
  if (segment_clear(start, goal, result.inflation)) {
    result.waypoints = {start, goal};
    return finish(PlanStatus::Ok, {});
  }
  result.used_sampling = true;
  p.tries = std::max<std::uint32_t>(1, options_.tries);
  result.status = PlanStatus::Unreachable;  // until a try finds a way
  result.planning_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return p;
}

void NominalPlanner::step_plan(PlanSteps& p, std::uint32_t tries) const {
  const auto t0 = std::chrono::steady_clock::now();
  PlanResult& result = p.result;
  const double inflation = result.inflation;
  for (std::uint32_t n = 0; n < tries && !p.done(); ++n) {
    const std::uint32_t k = p.next_try++;
    std::uint64_t iterations = 0;
    bool timed_out = false;
    const std::vector<Vec2> raw =
        rrt_connect(p.start, p.goal, inflation, k == 0 ? p.seed : derive_seed(p.seed, k), iterations, timed_out);
    if (k == 0 && raw.size() < 2) {
      // The first try decides reachability: no further tries.
      std::ostringstream os;
      os << "goal " << where(p.goal) << " is unreachable from " << where(p.start) << " for radius " << p.radius
         << " m (no path within "
         << (timed_out ? std::to_string(iterations) + " iterations, the " + std::to_string(options_.time_limit) +
                             " s time limit"
                       : std::to_string(options_.max_iterations) + " iterations")
         << ")";
      result.message = os.str();
      p.next_try = p.tries;
      break;
    }
    if (raw.size() < 2) continue;
    // RRT-Connect finds a way, not the short way: round the wrong side of a shelf row,
    // and line of sight cannot undo that. Further tries with their own seeds, keeping
    // the shortest after shortening.
    std::vector<Vec2> shorter = shorten(raw, inflation);
    if (k == 0 || path_length(shorter) < path_length(result.waypoints)) result.waypoints = std::move(shorter);
    result.status = PlanStatus::Ok;
  }
  result.planning_time += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

PlanResult NominalPlanner::plan(const Vec2& start, const Vec2& goal, double radius, std::uint64_t seed) const {
  PlanSteps p = begin_plan(start, goal, radius, seed);
  step_plan(p, p.tries);
  return std::move(p.result);
}

}  // namespace fleet
