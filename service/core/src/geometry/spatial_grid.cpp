#include "fleet/geometry/spatial_grid.hpp"

#include <algorithm>
#include <cmath>

#include "grid_index.hpp"

namespace fleet {

SpatialGrid::SpatialGrid(const Aabb& extent, double cell_size, std::size_t max_cells)
    : extent_(extent), cell_size_(cell_size) {
  // A huge extent (walls 1e300 m apart, from the wire) gets coarser cells, not an int
  // overflow and an allocation beyond memory. Queries return the same ids whatever
  // the cell size (callers test candidates exactly), only more of them.
  const double cap = static_cast<double>(std::max<std::size_t>(max_cells, 1));
  const Vec2 size = extent.size();
  if (!is_finite(size) || !(cell_size_ > 0.0) || !std::isfinite(cell_size_)) {
    nx_ = ny_ = 1;  // everything in one cell: still correct
  } else {
    while ((size.x() / cell_size_ + 1.0) * (size.y() / cell_size_ + 1.0) > cap) cell_size_ *= 2.0;
    nx_ = std::max(1, static_cast<int>(std::ceil(size.x() / cell_size_)));
    ny_ = std::max(1, static_cast<int>(std::ceil(size.y() / cell_size_)));
  }
  cells_.resize(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_));
}

SpatialGrid::CellRange SpatialGrid::cells_of(const Aabb& box) const {
  auto cx = [&](double x, int if_nan) {
    return detail::clamped_cell((x - extent_.min.x()) / cell_size_, nx_, if_nan);
  };
  auto cy = [&](double y, int if_nan) {
    return detail::clamped_cell((y - extent_.min.y()) / cell_size_, ny_, if_nan);
  };
  return {cx(box.min.x(), 0), cy(box.min.y(), 0), cx(box.max.x(), nx_ - 1), cy(box.max.y(), ny_ - 1)};
}

void SpatialGrid::insert(std::uint32_t id, const Aabb& box) {
  const CellRange r = cells_of(box);
  for (int y = r.y0; y <= r.y1; ++y)
    for (int x = r.x0; x <= r.x1; ++x) cells_[static_cast<std::size_t>(y * nx_ + x)].push_back(id);
}

void SpatialGrid::query(const Aabb& box, std::vector<std::uint32_t>& out) const {
  out.clear();
  if (cells_.empty()) return;
  const CellRange r = cells_of(box);
  for (int y = r.y0; y <= r.y1; ++y)
    for (int x = r.x0; x <= r.x1; ++x) {
      const auto& cell = cells_[static_cast<std::size_t>(y * nx_ + x)];
      out.insert(out.end(), cell.begin(), cell.end());
    }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
}

}  // namespace fleet
