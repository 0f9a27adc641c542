#pragma once
// Axis-aligned boxes in the world frame (metres).
#include <algorithm>

#include "fleet/geometry/vec2.hpp"

namespace fleet {

struct Aabb {
  Vec2 min{0.0, 0.0};
  Vec2 max{0.0, 0.0};

  static Aabb around(const Vec2& p, double r) { return {p - Vec2(r, r), p + Vec2(r, r)}; }
  static Aabb of_segment(const Vec2& a, const Vec2& b) { return {a.cwiseMin(b), a.cwiseMax(b)}; }

  bool contains(const Vec2& p) const {
    return p.x() >= min.x() && p.x() <= max.x() && p.y() >= min.y() && p.y() <= max.y();
  }
  bool overlaps(const Aabb& o) const {
    return min.x() <= o.max.x() && o.min.x() <= max.x() && min.y() <= o.max.y() &&
           o.min.y() <= max.y();
  }
  Aabb expanded(double r) const { return {min - Vec2(r, r), max + Vec2(r, r)}; }
  Aabb merged(const Aabb& o) const { return {min.cwiseMin(o.min), max.cwiseMax(o.max)}; }
  Vec2 size() const { return max - min; }
  /// The least distance between a point of this box and a point of `o` (0 when they
  /// overlap), m.
  double distance(const Aabb& o) const {
    const Vec2 gap = (o.min - max).cwiseMax(min - o.max).cwiseMax(Vec2::Zero());
    return gap.norm();
  }
  /// Distance from p to the box boundary when p is inside (0 when outside).
  double inner_clearance(const Vec2& p) const {
    if (!contains(p)) return 0.0;
    return std::min({p.x() - min.x(), max.x() - p.x(), p.y() - min.y(), max.y() - p.y()});
  }
};

}  // namespace fleet
