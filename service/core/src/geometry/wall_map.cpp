#include "fleet/geometry/wall_map.hpp"

#include <algorithm>

namespace fleet {

namespace {
Aabb extent_of(const std::vector<Polygon>& walls) {
  if (walls.empty()) return {};
  Aabb e = walls.front().bounds();
  for (const Polygon& w : walls) e = e.merged(w.bounds());
  return e;
}
}  // namespace

WallMap::WallMap(std::vector<Polygon> walls, double cell_size)
    // Cells in proportion to the walls: a few huge walls (a World from the wire) must
    // not cost a million cells each.
    : walls_(std::move(walls)), index_(extent_of(walls_), cell_size, 4 * walls_.size() + 4096) {
  for (std::uint32_t i = 0; i < walls_.size(); ++i) index_.insert(i, walls_[i].bounds());
}

void WallMap::contacts(const Vec2& p, double range, std::vector<WallContact>& out) const {
  out.clear();
  thread_local std::vector<std::uint32_t> candidates;
  index_.query(Aabb::around(p, range), candidates);
  for (std::uint32_t id : candidates) {
    const Polygon& w = walls_[id];
    if (!w.bounds().expanded(range).contains(p)) continue;
    const BoundaryDistance d = w.distance(p);
    if (d.signed_distance <= range) out.push_back({id, d.signed_distance, d.closest});
  }
}

double WallMap::clearance(const Vec2& p, double range) const {
  thread_local std::vector<WallContact> found;
  contacts(p, range, found);
  double best = range;
  for (const WallContact& c : found) best = std::min(best, c.signed_distance);
  return best;
}

void WallMap::near(const Aabb& box, std::vector<std::uint32_t>& out) const {
  index_.query(box, out);
  out.erase(std::remove_if(out.begin(), out.end(), [&](std::uint32_t id) { return !walls_[id].bounds().overlaps(box); }),
            out.end());
}

double WallMap::segment_clearance(const Vec2& a, const Vec2& b, double range) const {
  thread_local std::vector<std::uint32_t> candidates;
  const Aabb box = Aabb::of_segment(a, b).expanded(range);
  index_.query(box, candidates);
  double best = range;
  for (std::uint32_t id : candidates) {
    if (!walls_[id].bounds().overlaps(box)) continue;
    best = std::min(best, walls_[id].segment_distance(a, b));
    if (best <= 0.0) return 0.0;
  }
  return best;
}

}  // namespace fleet
