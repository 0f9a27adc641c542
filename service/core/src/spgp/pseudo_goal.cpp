#include "fleet/spgp/pseudo_goal.hpp"

#include <cmath>
#include <limits>

#include "fleet/geometry/segment.hpp"

namespace fleet {

namespace {

/// Calls f(pg) for each admissible candidate of eq. 10, in draw order. Both numbers
/// are drawn every time, so the stream does not depend on rejections.
template <class F>
void for_each_candidate(const Vec2& position, double radius, const std::vector<Neighbour>& neighbours,
                        const WallMap& walls, const Aabb& bounds, const PseudoGoalParams& params,
                        std::mt19937_64& rng, F&& f) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double two_pi = 2.0 * M_PI;
  const double inflation = radius + params.margin;
  for (int k = 0; k < params.candidates; ++k) {
    const double x = unit(rng), y = unit(rng);
    const Vec2 pg = position + params.delta * Vec2(std::cos(two_pi * x), std::sin(two_pi * y));
    if ((pg - position).norm() > params.delta) continue;
    if (bounds.inner_clearance(pg) < inflation) continue;
    if (walls.clearance(pg, inflation) < inflation) continue;
    if (walls.segment_clearance(position, pg, radius) < radius) continue;
    double nearest = std::numeric_limits<double>::infinity();
    bool overlaps = false;
    for (const Neighbour& n : neighbours) {
      const double d = (pg - n.position).norm();
      overlaps |= d < radius + n.radius;
      nearest = std::min(nearest, d - n.radius);
    }
    if (!overlaps) f(pg, nearest);
  }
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
                                      const std::vector<Vec2>& keep_clear, double clearance, std::mt19937_64& rng) {
  std::optional<Vec2> best;
  double best_move = std::numeric_limits<double>::infinity();
  for_each_candidate(position, radius, neighbours, walls, bounds, params, rng, [&](const Vec2& pg, double) {
    if (polyline_distance(pg, keep_clear) < clearance) return;
    const double move = (pg - position).norm();
    if (move < best_move) {
      best_move = move;
      best = pg;
    }
  });
  return best;
}

}  // namespace fleet
