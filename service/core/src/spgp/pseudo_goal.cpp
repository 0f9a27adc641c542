#include "fleet/spgp/pseudo_goal.hpp"

#include <cmath>
#include <limits>

#include "fleet/geometry/segment.hpp"

namespace fleet {

namespace {

/// Nearest-neighbour distance (gap to its disc, m) of an admissible pseudo-goal pg:
/// within delta, clear of walls and bounds, reachable in a straight line, overlapping
/// nobody. Nothing when pg is not admissible.
std::optional<double> admissible(const Vec2& pg, const Vec2& position, double radius,
                                 const std::vector<Neighbour>& neighbours, const WallMap& walls,
                                 const Aabb& bounds, const PseudoGoalParams& params) {
  const double inflation = radius + params.margin;
  if ((pg - position).norm() > params.delta) return std::nullopt;
  if (bounds.inner_clearance(pg) < inflation) return std::nullopt;
  if (walls.clearance(pg, inflation) < inflation) return std::nullopt;
  if (walls.segment_clearance(position, pg, radius) < radius) return std::nullopt;
  double nearest = std::numeric_limits<double>::infinity();
  for (const Neighbour& n : neighbours) {
    const double d = (pg - n.position).norm();
    if (d < radius + n.radius) return std::nullopt;
    nearest = std::min(nearest, d - n.radius);
  }
  return nearest;
}

/// Calls f(pg, nearest) for each admissible candidate of eq. 10, in draw order. Both
/// numbers are drawn every time, so the stream does not depend on rejections.
template <class F>
void for_each_candidate(const Vec2& position, double radius, const std::vector<Neighbour>& neighbours,
                        const WallMap& walls, const Aabb& bounds, const PseudoGoalParams& params,
                        std::mt19937_64& rng, F&& f) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double two_pi = 2.0 * M_PI;
  for (int k = 0; k < params.candidates; ++k) {
    const double x = unit(rng), y = unit(rng);
    const Vec2 pg = position + params.delta * Vec2(std::cos(two_pi * x), std::sin(two_pi * y));
    if (const auto nearest = admissible(pg, position, radius, neighbours, walls, bounds, params)) f(pg, *nearest);
  }
}

/// Points of `polyline` every delta / kBackSteps of arc from its start, up to delta.
constexpr int kBackSteps = 16;
std::vector<Vec2> points_along(const std::vector<Vec2>& polyline, double delta) {
  std::vector<Vec2> out;
  const double step = delta / kBackSteps;
  double from_start = 0.0;  // arc length at the current segment's start
  double next = step;
  for (std::size_t k = 1; k < polyline.size() && next <= delta + 1e-12; ++k) {
    const Vec2 a = polyline[k - 1], d = polyline[k] - a;
    const double len = d.norm();
    for (; next <= from_start + len && next <= delta + 1e-12; next += step)
      out.push_back(a + d * ((next - from_start) / len));
    from_start += len;
  }
  return out;
}

}  // namespace

double polyline_distance(const Vec2& p, const std::vector<Vec2>& path) {
  if (path.empty()) return std::numeric_limits<double>::infinity();
  double d = (p - path.front()).norm();
  for (std::size_t k = 1; k < path.size(); ++k) d = std::min(d, point_segment_distance(p, path[k - 1], path[k]));
  return d;
}

double polylines_distance(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  if (a.empty() || b.empty()) return std::numeric_limits<double>::infinity();
  if (a.size() == 1) return polyline_distance(a.front(), b);
  if (b.size() == 1) return polyline_distance(b.front(), a);
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < a.size(); ++i)
    for (std::size_t j = 1; j < b.size(); ++j) d = std::min(d, segment_segment_distance(a[i - 1], a[i], b[j - 1], b[j]));
  return d;
}

std::optional<Vec2> choose_pseudo_goal(const Vec2& position, double radius,
                                       const std::vector<Neighbour>& neighbours,
                                       const WallMap& walls, const Aabb& bounds,
                                       const PseudoGoalParams& params, std::mt19937_64& rng) {
  std::optional<Vec2> best;
  double best_score = -std::numeric_limits<double>::infinity();
  for_each_candidate(position, radius, neighbours, walls, bounds, params, rng, [&](const Vec2& pg, double nearest) {
    if (nearest > best_score) {
      best_score = nearest;
      best = pg;
    }
  });
  return best;
}

std::optional<Vec2> choose_yield_goal(const Vec2& position, double radius, const std::vector<Neighbour>& neighbours,
                                      const WallMap& walls, const Aabb& bounds, const PseudoGoalParams& params,
                                      const YieldWay& way, std::mt19937_64& rng) {
  std::optional<Vec2> best;
  double best_cost = std::numeric_limits<double>::infinity();
  // Contact with `first` along the straight move: never closer than now, or than touching.
  const double contact = std::min((position - way.first.position).norm(), radius + way.first.radius);
  const auto consider = [&](const Vec2& pg) {
    if (polyline_distance(pg, way.keep_clear) < way.clearance) return;
    if (point_segment_distance(way.first.position, position, pg) < contact) return;
    const double off_path = way.own_path.empty() ? 0.0 : polyline_distance(pg, way.own_path);
    const double cost = (pg - position).norm() + off_path;
    if (cost < best_cost) {
      best_cost = cost;
      best = pg;
    }
  };
  for_each_candidate(position, radius, neighbours, walls, bounds, params, rng,
                     [&](const Vec2& pg, double) { consider(pg); });
  for (const Vec2& pg : points_along(way.came_by, params.delta))
    if (admissible(pg, position, radius, neighbours, walls, bounds, params)) consider(pg);
  return best;
}

}  // namespace fleet
