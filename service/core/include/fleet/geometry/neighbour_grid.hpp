#pragma once
// Fixed-radius neighbour queries over moving points (agents), rebuilt each tick:
// O(N) build, O(k) per query, so a tick costs O(N k) rather than O(N^2).
#include <cstdint>
#include <vector>

#include "fleet/geometry/vec2.hpp"

namespace fleet {

class NeighbourGrid {
 public:
  /// Buckets `points` into square cells of about `cell_size` metres (grown when
  /// needed so that the grid never has more than ~4 cells per point).
  void build(const std::vector<Vec2>& points, double cell_size);

  /// Indices j != `self` with ||points[j] - p|| <= radius, ascending. Pass
  /// self = SIZE_MAX to keep every point.
  void query(const Vec2& p, double radius, std::size_t self, std::vector<std::size_t>& out) const;

 private:
  const std::vector<Vec2>* points_ = nullptr;
  Vec2 origin_{0.0, 0.0};
  double cell_ = 1.0;
  int nx_ = 0, ny_ = 0;
  std::vector<std::uint32_t> cell_start_;  ///< prefix sums, size nx*ny+1
  std::vector<std::uint32_t> sorted_;      ///< point indices grouped by cell
  std::vector<std::uint32_t> cell_of_, fill_;  ///< build scratch, kept to avoid reallocation
};

}  // namespace fleet
