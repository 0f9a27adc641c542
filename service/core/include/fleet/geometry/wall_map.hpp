#pragma once
// Static walls with a spatial index, for per-agent queries in O(walls nearby).
#include <cstdint>
#include <vector>

#include "fleet/geometry/polygon.hpp"
#include "fleet/geometry/spatial_grid.hpp"

namespace fleet {

/// The closest point of one wall to a query point.
struct WallContact {
  std::uint32_t wall = 0;        ///< index into WallMap::walls()
  double signed_distance = 0.0;  ///< metres from the query point to the wall; < 0 inside
  Vec2 closest{0.0, 0.0};        ///< closest point on the wall boundary, world frame
};

class WallMap {
 public:
  WallMap() = default;
  /// `cell_size` (metres) trades index memory for candidates per query.
  explicit WallMap(std::vector<Polygon> walls, double cell_size = 1.0);

  const std::vector<Polygon>& walls() const { return walls_; }

  /// Every wall whose boundary lies within `range` metres of p (or that contains p),
  /// ascending by wall index.
  void contacts(const Vec2& p, double range, std::vector<WallContact>& out) const;

  /// Signed distance from p to the nearest wall, or `range` when none is closer.
  double clearance(const Vec2& p, double range) const;

  /// Distance from segment [a, b] to the nearest wall, or `range` when none is closer
  /// (0 when the segment touches or crosses a wall).
  double segment_clearance(const Vec2& a, const Vec2& b, double range) const;

  /// Every wall whose bounding box overlaps `box`, ascending by index (for many queries
  /// within one region: one index lookup, then the walls themselves).
  void near(const Aabb& box, std::vector<std::uint32_t>& out) const;

 private:
  std::vector<Polygon> walls_;
  SpatialGrid index_;
};

}  // namespace fleet
