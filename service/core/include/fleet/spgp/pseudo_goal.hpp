#pragma once
// Pseudo-goal selection (paper eq. 10): candidates pg = p + delta [cos 2 pi x,
// sin 2 pi y] with x, y uniform in [0, 1); keep those inside the disc of radius
// delta, clear of walls and bounds by the agent's radius plus margin, reachable in
// a straight line and not overlapping another agent; choose the one farthest from
// the surrounding agents. A variant that gives way chooses, of the same candidates,
// the nearest one clear of the other agent's path.
#include <optional>
#include <random>
#include <vector>

#include "fleet/geometry/aabb.hpp"
#include "fleet/geometry/wall_map.hpp"

namespace fleet {

struct PseudoGoalParams {
  double delta = 1.0;      ///< perturbation radius, m
  int candidates = 64;     ///< draws of eq. 10 per selection
  double margin = 0.05;    ///< extra wall clearance, m
};

struct Neighbour {
  Vec2 position{0.0, 0.0};  ///< m
  double radius = 0.0;      ///< m
};

/// Returns nothing when no candidate is admissible (the caller retries later).
std::optional<Vec2> choose_pseudo_goal(const Vec2& position, double radius,
                                       const std::vector<Neighbour>& neighbours,
                                       const WallMap& walls, const Aabb& bounds,
                                       const PseudoGoalParams& params, std::mt19937_64& rng);

/// The yielding variant (ControllerKind::SpgpYield): of the same admissible candidates,
/// those at least `clearance` (m) from the polyline `keep_clear` (the remaining path of
/// the agent given way to), the one nearest `position`: the smallest detour that clears
/// the other's way. Nothing when no candidate clears it.
std::optional<Vec2> choose_yield_goal(const Vec2& position, double radius, const std::vector<Neighbour>& neighbours,
                                      const WallMap& walls, const Aabb& bounds, const PseudoGoalParams& params,
                                      const std::vector<Vec2>& keep_clear, double clearance, std::mt19937_64& rng);

/// Distance (m) from p to a polyline (a single point is a polyline; empty: infinite).
double polyline_distance(const Vec2& p, const std::vector<Vec2>& path);
/// Smallest distance (m) between two polylines (0 where they cross; empty: infinite).
double polylines_distance(const std::vector<Vec2>& a, const std::vector<Vec2>& b);

}  // namespace fleet
