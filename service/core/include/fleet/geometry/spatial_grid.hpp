#pragma once
// A uniform bucket grid over static boxes (walls); queries return candidate ids.
#include <cstdint>
#include <vector>

#include "fleet/geometry/aabb.hpp"

namespace fleet {

class SpatialGrid {
 public:
  SpatialGrid() = default;
  /// Covers `extent` with square cells of `cell_size` metres, or larger ones when
  /// that would take more than `max_cells`; boxes outside the extent are clamped to
  /// the border cells, so nothing is ever lost.
  SpatialGrid(const Aabb& extent, double cell_size, std::size_t max_cells = std::size_t{1} << 20);

  void insert(std::uint32_t id, const Aabb& box);
  /// Ids of every box inserted into a cell that `box` overlaps, ascending, unique.
  void query(const Aabb& box, std::vector<std::uint32_t>& out) const;

 private:
  struct CellRange {
    int x0, y0, x1, y1;
  };
  CellRange cells_of(const Aabb& box) const;

  Aabb extent_;
  double cell_size_ = 1.0;
  int nx_ = 0, ny_ = 0;
  std::vector<std::vector<std::uint32_t>> cells_;
};

}  // namespace fleet
