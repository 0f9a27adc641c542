#include "fleet/scenario/scenario_validation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "fleet/geometry/neighbour_grid.hpp"
#include "fleet/planning/nominal_planner.hpp"
#include "fleet/random/derive_seed.hpp"
#include "fleet/scenario/scenario_limits.hpp"

namespace fleet {

namespace {

std::string agent_path(const Scenario& s, std::size_t i) {
  return "agents[" + std::to_string(i) + "] (id '" + s.agents[i].id + "')";
}

// Name of the wall the point overlaps, or empty when it keeps `radius` from all.
std::string overlapped_wall(const WorldSpec& w, const WallMap& walls, const Vec2& p, double radius) {
  std::vector<WallContact> contacts;
  walls.contacts(p, radius, contacts);
  for (const WallContact& c : contacts)
    if (c.signed_distance < radius) return w.walls[c.wall].name;
  return {};
}

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// " at line L:C" of another node, for messages that name two.
std::string at_line(const std::vector<SourceMark>& marks, std::size_t i) {
  if (i >= marks.size() || marks[i].line <= 0) return {};
  return " at line " + std::to_string(marks[i].line) + ":" + std::to_string(marks[i].column);
}

struct Pair {
  std::size_t i, j;  ///< i < j
  bool operator<(const Pair& o) const { return i != o.i ? i < o.i : j < o.j; }
};

// Pairs of discs (points[i], radius[i]) closer than the sum of their radii, sorted,
// at most `cap` (the pass stops there: an input where every disc overlaps every
// other has N^2 pairs). Each pair is found from its larger disc, whose query of
// twice its radius covers r_i + r_j; discs that do not overlap each other cover
// any point only a bounded number of times, so the pass is O(N) expected.
std::vector<Pair> overlapping(const std::vector<Vec2>& points, const std::vector<double>& radius,
                              std::size_t cap, bool* truncated) {
  std::vector<Pair> out;
  *truncated = false;
  if (points.size() < 2) return out;
  double mean = 0.0;
  for (double r : radius) mean += r / static_cast<double>(radius.size());
  NeighbourGrid grid;
  grid.build(points, 2.0 * mean);
  std::vector<std::size_t> near;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double ri = radius[i];
    grid.query(points[i], 2.0 * ri, i, near);
    for (std::size_t j : near) {
      const double rj = radius[j];
      if (!(rj < ri || (rj == ri && j > i))) continue;  // found from the other disc
      if ((points[i] - points[j]).norm() >= ri + rj) continue;
      if (out.size() == cap) {
        *truncated = true;
        std::sort(out.begin(), out.end());
        return out;
      }
      out.push_back({std::min(i, j), std::max(i, j)});
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

std::vector<ScenarioProblem> find_limit_problems(const Scenario& s) {
  namespace L = limits;
  std::vector<ScenarioProblem> out;
  auto add = [&](const std::string& where, const std::string& path, const std::string& what) {
    out.push_back({where, path, what});
  };
  // v in [lo, hi] (lo excluded when lo_open), finite.
  auto in_range = [&](double v, double lo, bool lo_open, double hi, const char* unit,
                      const std::string& where, const std::string& path) {
    if (!std::isfinite(v))
      add(where, path, "not finite, got " + fmt(v) + " (numbers must be finite)");
    else if (lo_open ? !(v > lo) : v < lo)
      add(where, path, std::string("must be ") + (lo_open ? "> " : ">= ") + fmt(lo) + ", got " + fmt(v));
    else if (v > hi)
      add(where, path, "out of range, got " + fmt(v) + " (at most " + fmt(hi) + unit + ")");
  };
  auto coordinates = [&](const Vec2& p, const std::string& where, const std::string& path) {
    for (int k = 0; k < 2; ++k)
      if (!std::isfinite(p[k]) || std::abs(p[k]) > L::kMaxCoordinate) {
        add(where, path + "[" + std::to_string(k) + "]",
            "out of range, got " + fmt(p[k]) + " (coordinates are finite, within +-" + fmt(L::kMaxCoordinate) + " m)");
        return false;
      }
    return true;
  };

  // Counts first: a scenario over them is not worth looking into further.
  if (s.agents.empty()) add(s.source, "agents", "must be a non-empty list");
  if (s.agents.size() > L::kMaxAgents)
    add(s.source, "agents", "out of range: at most " + std::to_string(L::kMaxAgents) + " agents, got " +
                                std::to_string(s.agents.size()));
  if (s.world.walls.size() > L::kMaxWalls)
    add(s.source, "world.walls", "out of range: at most " + std::to_string(L::kMaxWalls) + " walls, got " +
                                     std::to_string(s.world.walls.size()));
  if (!out.empty()) return out;

  if (!L::valid_name(s.name)) add(s.source, "name", std::string(L::kNameRule) + ", at most " +
                                                        std::to_string(L::kMaxNameLength) + " characters");

  const Aabb& b = s.world.bounds;
  const std::string bounds_at = s.where(s.marks.bounds);
  bool bounds_ok = coordinates(b.min, bounds_at, "world.bounds.min") &&
                   coordinates(b.max, bounds_at, "world.bounds.max");
  if (bounds_ok && !(b.min.x() < b.max.x() && b.min.y() < b.max.y())) {
    add(bounds_at, "world.bounds", "min must be below max on both axes");
    bounds_ok = false;
  }
  // The wall index and the planner cover the box around the bounds and the walls.
  const auto too_big = [](const Aabb& box) {
    const Vec2 size = box.size();
    return size.x() > L::kMaxWorldSide || size.y() > L::kMaxWorldSide || size.x() * size.y() > L::kMaxWorldArea;
  };
  const auto extent_rule = [](const Aabb& box) {
    return " spans " + fmt(box.size().x()) + " m x " + fmt(box.size().y()) + " m (each side at most " +
           fmt(L::kMaxWorldSide) + " m, the area at most " + fmt(L::kMaxWorldArea) + " m^2)";
  };
  if (bounds_ok && too_big(b)) {
    add(bounds_at, "world.bounds", "out of range: the world" + extent_rule(b));
    bounds_ok = false;
  }
  Aabb box = b;
  std::size_t vertices = 0;
  for (std::size_t w = 0; w < s.world.walls.size(); ++w) {
    const WallSpec& wall = s.world.walls[w];
    const std::string path = "world.walls[" + std::to_string(w) + "] ('" + wall.name + "')";
    const std::string at = s.where(s.marks.walls, w);
    const auto& v = wall.shape.vertices();
    vertices += v.size();
    if (v.size() > L::kMaxPolygonVertices) {
      add(at, path, "out of range: at most " + std::to_string(L::kMaxPolygonVertices) + " points, got " +
                        std::to_string(v.size()));
      continue;
    }
    bool ok = true;
    for (std::size_t k = 0; k < v.size() && ok; ++k)
      ok = coordinates(v[k], at, path + ".polygon[" + std::to_string(k) + "]");
    if (ok && bounds_ok && too_big(box.merged(wall.shape.bounds()))) {
      add(at, path, "out of range: with this wall, world.bounds and the walls" +
                        extent_rule(box.merged(wall.shape.bounds())));
      bounds_ok = false;  // one such message is enough
    }
    if (ok) box = box.merged(wall.shape.bounds());
  }
  if (vertices > L::kMaxTotalVertices)
    add(s.source, "world.walls", "out of range: the walls have " + std::to_string(vertices) +
                                     " points in all (at most " + std::to_string(L::kMaxTotalVertices) + ")");

  for (std::size_t i = 0; i < s.agents.size(); ++i) {
    const AgentSpec& a = s.agents[i];
    const std::string at = s.where(s.marks.agents, i);
    if (!L::valid_id(a.id)) {
      add(at, "agents[" + std::to_string(i) + "].id",
          std::string(L::kIdRule) + ", 1-" + std::to_string(L::kMaxIdLength) + " characters");
      continue;
    }
    const std::string path = agent_path(s, i);
    coordinates(a.start, s.where(s.marks.starts, i), path + ".start");
    coordinates(a.goal, s.where(s.marks.goals, i), path + ".goal");
    in_range(a.radius, 0.0, true, L::kMaxRadius, " m", at, path + ".radius");
    in_range(a.max_accel, 0.0, true, L::kMaxAccel, " m/s^2", at, path + ".max_accel");
    in_range(a.max_speed, 0.0, true, L::kMaxSpeed, " m/s", at, path + ".max_speed");
  }

  const ControllerParams& c = s.controller;
  const std::string& src = s.source;
  in_range(c.dt, L::kMinDt, false, L::kMaxDt, " s", s.where(s.marks.dt), "controller.dt");
  in_range(c.barrier_gain, 0.0, true, L::kMaxBarrierGain, "", src, "controller.barrier_gain");
  in_range(c.perturbation_radius, 0.0, true, L::kMaxWorldSide, " m", src, "controller.perturbation_radius");
  in_range(c.pseudo_goal_timeout, 0.0, true, L::kMaxDuration, " s", src, "controller.pseudo_goal_timeout");
  in_range(c.goal_tolerance, 0.0, true, L::kMaxWorldSide, " m", src, "controller.goal_tolerance");
  in_range(c.planner_margin, 0.0, false, L::kMaxWorldSide, " m", src, "controller.planner_margin");
  in_range(c.planner_time_limit, 0.0, true, L::kMaxPlannerTime, " s", src, "controller.planner_time_limit");
  in_range(c.deadlock.control_threshold, 0.0, true, L::kMaxAccel, " m/s^2", src,
           "controller.deadlock.control_threshold");
  in_range(c.deadlock.speed_threshold, 0.0, true, L::kMaxSpeed, " m/s", src, "controller.deadlock.speed_threshold");
  in_range(c.deadlock.hold_time, 0.0, false, L::kMaxDuration, " s", src, "controller.deadlock.hold_time");
  const std::size_t before = out.size();
  in_range(s.run.time_limit, 0.0, true, L::kMaxDuration, " s", s.where(s.marks.time_limit), "run.time_limit");
  // The simulator records every agent at every tick.
  if (out.size() == before && std::isfinite(c.dt) && c.dt >= L::kMinDt &&
      s.run.time_limit / c.dt > L::kMaxTicks)
    add(s.where(s.marks.time_limit.line > 0 ? s.marks.time_limit : s.marks.dt), "run.time_limit",
        "out of range: " + fmt(s.run.time_limit) + " s at controller.dt " + fmt(c.dt) + " s is " +
            fmt(s.run.time_limit / c.dt) + " ticks (at most " + fmt(L::kMaxTicks) + ")");
  return out;
}

std::vector<ScenarioProblem> find_scenario_problems(const Scenario& s,
                                                    const ValidationOptions& options) {
  std::vector<ScenarioProblem> out = find_limit_problems(s);
  if (!out.empty()) return out;  // no grids over a world beyond the limits

  const WallMap walls = s.world.wall_map();
  const Aabb& bounds = s.world.bounds;
  const std::size_t n = s.agents.size();

  for (std::size_t i = 0; i < n; ++i) {
    const AgentSpec& a = s.agents[i];
    const std::string path = agent_path(s, i);
    for (const bool start : {true, false}) {
      const Vec2& p = start ? a.start : a.goal;
      const std::string where = s.where(start ? s.marks.starts : s.marks.goals, i);
      const std::string field = path + (start ? ".start" : ".goal");
      if (bounds.inner_clearance(p) < a.radius)
        out.push_back({where, field, "must lie inside world.bounds by at least the radius " + fmt(a.radius) + " m"});
      const std::string wall = overlapped_wall(s.world, walls, p, a.radius);
      if (!wall.empty())
        out.push_back({where, field, std::string(start ? "starts" : "goal is") + " inside or touching wall '" +
                                         wall + "'"});
    }
  }

  std::vector<Vec2> starts(n), goals(n);
  std::vector<double> radius(n);
  for (std::size_t i = 0; i < n; ++i) {
    starts[i] = s.agents[i].start;
    goals[i] = s.agents[i].goal;
    radius[i] = s.agents[i].radius;
  }
  for (const bool start : {true, false}) {
    bool truncated = false;
    const std::vector<Pair> pairs = overlapping(start ? starts : goals, radius, limits::kMaxPairProblems, &truncated);
    const std::vector<SourceMark>& marks = start ? s.marks.starts : s.marks.goals;
    for (const Pair& p : pairs) {
      const std::string sep = fmt(radius[p.i] + radius[p.j]);
      const std::string other = agent_path(s, p.j) + at_line(marks, p.j);
      if (start)
        out.push_back({s.where(marks, p.i), agent_path(s, p.i) + ".start",
                       "overlaps the start of " + other + " (closer than " + sep + " m)"});
      else
        out.push_back({s.where(marks, p.i), agent_path(s, p.i) + ".goal",
                       "shares its goal with " + other + " (goals closer than " + sep + " m)"});
    }
    if (truncated)
      out.push_back({s.source, "agents", std::string("more ") + (start ? "overlapping starts" : "shared goals") +
                                             " not listed (listing stops after " +
                                             std::to_string(limits::kMaxPairProblems) + " pairs)"});
  }
  if (!out.empty() || !options.check_reachability) return out;

  const NominalPlanner planner(walls, bounds,
                               {s.controller.planner_margin, s.controller.planner_time_limit});
  for (std::size_t i = 0; i < n; ++i) {
    const AgentSpec& a = s.agents[i];
    const PlanResult r = planner.plan(a.start, a.goal, a.radius, derive_seed(s.run.seed, i));
    if (!r.ok()) out.push_back({s.where(s.marks.goals, i), agent_path(s, i) + ".goal", r.message});
  }
  return out;
}

void validate_scenario(const Scenario& s, const ValidationOptions& options) {
  auto problems = find_scenario_problems(s, options);
  if (!problems.empty()) throw ScenarioError(std::move(problems));
}

}  // namespace fleet
