#include "fleet/geometry/neighbour_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "grid_index.hpp"

namespace fleet {

void NeighbourGrid::build(const std::vector<Vec2>& points, double cell_size) {
  points_ = &points;
  if (points.empty()) {
    nx_ = ny_ = 0;
    cell_start_.assign(1, 0);
    sorted_.clear();
    return;
  }
  // The box of the finite points only: a NaN or infinite one (a state from the wire)
  // is within no finite radius of anything, so it may share any cell.
  Vec2 lo(0.0, 0.0), hi(0.0, 0.0);
  bool any = false;
  for (const Vec2& p : points) {
    if (!is_finite(p)) continue;
    lo = any ? lo.cwiseMin(p) : p;
    hi = any ? hi.cwiseMax(p) : p;
    any = true;
  }
  origin_ = lo;
  cell_ = std::max(cell_size, 1e-6);
  const double max_cells = 4.0 * static_cast<double>(points.size()) + 16.0;
  const Vec2 span = hi - lo;
  if (!is_finite(span)) {  // finite points farther apart than a double can say: one cell
    cell_ = std::numeric_limits<double>::infinity();
    nx_ = ny_ = 1;
  } else {
    while ((span.x() / cell_ + 1.0) * (span.y() / cell_ + 1.0) > max_cells) cell_ *= 2.0;
    nx_ = static_cast<int>(span.x() / cell_) + 1;
    ny_ = static_cast<int>(span.y() / cell_) + 1;
  }

  // Counting sort by cell keeps the build O(N) and the order deterministic.
  const std::size_t ncells = static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_);
  cell_start_.assign(ncells + 1, 0);
  cell_of_.resize(points.size());
  std::vector<std::uint32_t>& cell_of = cell_of_;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const int cx = detail::clamped_cell((points[i].x() - lo.x()) / cell_, nx_, 0);
    const int cy = detail::clamped_cell((points[i].y() - lo.y()) / cell_, ny_, 0);
    cell_of[i] = static_cast<std::uint32_t>(cy * nx_ + cx);
    ++cell_start_[cell_of[i] + 1];
  }
  for (std::size_t c = 0; c < ncells; ++c) cell_start_[c + 1] += cell_start_[c];
  sorted_.resize(points.size());
  fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
  std::vector<std::uint32_t>& fill = fill_;
  for (std::size_t i = 0; i < points.size(); ++i)
    sorted_[fill[cell_of[i]]++] = static_cast<std::uint32_t>(i);
}

void NeighbourGrid::query(const Vec2& p, double radius, std::size_t self,
                          std::vector<std::size_t>& out) const {
  out.clear();
  if (!points_ || nx_ == 0) return;
  const auto clampx = [&](double x, int if_nan) {
    return detail::clamped_cell((x - origin_.x()) / cell_, nx_, if_nan);
  };
  const auto clampy = [&](double y, int if_nan) {
    return detail::clamped_cell((y - origin_.y()) / cell_, ny_, if_nan);
  };
  const int x0 = clampx(p.x() - radius, 0), x1 = clampx(p.x() + radius, nx_ - 1);
  const int y0 = clampy(p.y() - radius, 0), y1 = clampy(p.y() + radius, ny_ - 1);
  const double r2 = radius * radius;
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const std::size_t c = static_cast<std::size_t>(y * nx_ + x);
      for (std::uint32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
        const std::size_t j = sorted_[k];
        if (j != self && ((*points_)[j] - p).squaredNorm() <= r2) out.push_back(j);
      }
    }
  std::sort(out.begin(), out.end());
}

}  // namespace fleet
