#include "fleet/geometry/neighbour_grid.hpp"

#include <algorithm>
#include <cmath>

namespace fleet {

void NeighbourGrid::build(const std::vector<Vec2>& points, double cell_size) {
  points_ = &points;
  if (points.empty()) {
    nx_ = ny_ = 0;
    cell_start_.assign(1, 0);
    sorted_.clear();
    return;
  }
  Vec2 lo = points.front(), hi = points.front();
  for (const Vec2& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  origin_ = lo;
  cell_ = std::max(cell_size, 1e-6);
  const double max_cells = 4.0 * static_cast<double>(points.size()) + 16.0;
  const Vec2 span = hi - lo;
  while ((span.x() / cell_ + 1.0) * (span.y() / cell_ + 1.0) > max_cells) cell_ *= 2.0;
  nx_ = static_cast<int>(span.x() / cell_) + 1;
  ny_ = static_cast<int>(span.y() / cell_) + 1;

  // Counting sort by cell keeps the build O(N) and the order deterministic.
  const std::size_t ncells = static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_);
  cell_start_.assign(ncells + 1, 0);
  cell_of_.resize(points.size());
  std::vector<std::uint32_t>& cell_of = cell_of_;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const int cx = std::min(nx_ - 1, static_cast<int>((points[i].x() - lo.x()) / cell_));
    const int cy = std::min(ny_ - 1, static_cast<int>((points[i].y() - lo.y()) / cell_));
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
  const auto clampx = [&](double x) {
    return std::clamp(static_cast<int>(std::floor((x - origin_.x()) / cell_)), 0, nx_ - 1);
  };
  const auto clampy = [&](double y) {
    return std::clamp(static_cast<int>(std::floor((y - origin_.y()) / cell_)), 0, ny_ - 1);
  };
  const int x0 = clampx(p.x() - radius), x1 = clampx(p.x() + radius);
  const int y0 = clampy(p.y() - radius), y1 = clampy(p.y() + radius);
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
