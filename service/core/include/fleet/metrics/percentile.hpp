#pragma once
// The q-quantile of a sample by the nearest rank (q in [0, 1]; 0 for an empty sample).
#include <algorithm>
#include <vector>

namespace fleet {

inline double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5))];
}

}  // namespace fleet
