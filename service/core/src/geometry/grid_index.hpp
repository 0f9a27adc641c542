#pragma once
// Cell indices of the bucket grids (SpatialGrid, NeighbourGrid), safe for any double.
#include <algorithm>
#include <cmath>

namespace fleet::detail {

/// The cell of offset `cells` (a coordinate minus the grid origin, over the cell size)
/// in a row of `n` cells, clamped before the conversion to int: a far, infinite or
/// NaN coordinate (a state from the wire, a wall at 1e300) would overflow it, which is
/// undefined behaviour. NaN gives `if_nan`: 0 for a box's low end, n - 1 for its high
/// end, so a NaN box covers every cell and loses no candidate.
inline int clamped_cell(double cells, int n, int if_nan) {
  const double c = std::floor(cells);
  if (std::isnan(c)) return if_nan;
  return static_cast<int>(std::clamp(c, 0.0, static_cast<double>(n - 1)));
}

}  // namespace fleet::detail
