#pragma once
// Pseudo-goal selection (paper eq. 10): candidates pg = p + delta [cos 2 pi x,
// sin 2 pi y] with x, y uniform in [0, 1); keep those inside the disc of radius
// delta, clear of walls and bounds by the agent's radius plus margin, reachable in
// a straight line and not overlapping another agent; choose the one farthest from
// the surrounding agents. A variant that gives way chooses, of the same candidates and
// points on the way the agent came, the cheapest detour clear of the other agent's path.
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

/// What an agent that gives way must clear, and what it would rather not leave (m).
struct YieldWay {
  std::vector<Vec2> keep_clear;  ///< the remaining path of the agent given way to
  double clearance = 0.0;        ///< m, the least distance from keep_clear
  std::vector<Vec2> came_by;     ///< the way back: its position, then the waypoints it passed, nearest first
  std::vector<Vec2> own_path;    ///< the path it follows; its detour is the distance from it
  Neighbour first;               ///< the agent given way to, where it is now
};

/// The yielding variant (ControllerKind::SpgpYield): of the admissible candidates of
/// eq. 10 and of the points on `came_by` within delta of arc (backing up the way it
/// came), those at least `clearance` from `keep_clear` and reached without touching
/// `first`'s disc on the way (a point behind it may be clear of its path), the one with
/// the smallest move plus distance from `own_path`: the smallest detour that clears
/// the other's way.
/// Nothing when no candidate clears it. Draws the same numbers as choose_pseudo_goal.
std::optional<Vec2> choose_yield_goal(const Vec2& position, double radius, const std::vector<Neighbour>& neighbours,
                                      const WallMap& walls, const Aabb& bounds, const PseudoGoalParams& params,
                                      const YieldWay& way, std::mt19937_64& rng);

/// Distance (m) from p to a polyline (a single point is a polyline; empty: infinite).
double polyline_distance(const Vec2& p, const std::vector<Vec2>& path);
/// Smallest distance (m) between two polylines (0 where they cross; empty: infinite).
double polylines_distance(const std::vector<Vec2>& a, const std::vector<Vec2>& b);

}  // namespace fleet
