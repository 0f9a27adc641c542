#include "fleet/coordination/safety_watch.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace fleet {

namespace {
constexpr std::uint64_t kTicksKept = 4;  ///< states of one tick arrive within a few ticks

std::int64_t cell_key(long x, long y) {
  return static_cast<std::int64_t>((static_cast<std::uint64_t>(static_cast<std::uint32_t>(x)) << 32) |
                                   static_cast<std::uint32_t>(y));
}
}  // namespace

std::size_t SafetyWatch::add(double radius) {
  radii_.push_back(radius);
  reach_ = std::max(reach_, 2.0 * radius);
  last_.push_back(Vec2::Zero());
  stale_.push_back(false);
  return radii_.size() - 1;
}

void SafetyWatch::set_stale(std::size_t i, bool stale) {
  if (i < stale_.size()) stale_[i] = stale;
}

void SafetyWatch::observe(std::size_t i, std::uint64_t tick, const Vec2& p, std::vector<SafetyViolation>& out) {
  if (i >= radii_.size() || !std::isfinite(p.x()) || !std::isfinite(p.y())) return;
  last_[i] = p;
  wall(i, tick, walls_.clearance(p, radii_[i] + 1.0) - radii_[i], out);
  // Against the others' states of the same tick, and where the stale ones were last seen.
  const std::uint64_t newest = ticks_.empty() ? tick : std::max(tick, ticks_.rbegin()->first);
  if (tick + kTicksKept < newest) return;  // too old to pair
  while (!ticks_.empty() && ticks_.begin()->first + kTicksKept < newest) ticks_.erase(ticks_.begin());
  auto& cells = ticks_[tick];
  const long cx = static_cast<long>(std::floor(p.x() / reach_)), cy = static_cast<long>(std::floor(p.y() / reach_));
  for (long x = cx - 1; x <= cx + 1; ++x)
    for (long y = cy - 1; y <= cy + 1; ++y) {
      const auto range = cells.equal_range(cell_key(x, y));
      for (auto it = range.first; it != range.second; ++it)
        if (it->second.first != i)
          check(i, it->second.first, tick, (p - it->second.second).norm() - radii_[i] - radii_[it->second.first], out);
    }
  for (std::size_t j = 0; j < stale_.size(); ++j)
    if (stale_[j] && j != i) check(i, j, tick, (p - last_[j]).norm() - radii_[i] - radii_[j], out);
  cells.emplace(cell_key(cx, cy), std::make_pair(i, p));
  // The pairs of i that are on and were not seen this time are far apart now: ended.
  for (auto it = active_.begin(); it != active_.end();) {
    const auto [a, b] = it->first;
    const bool mine = b != SIZE_MAX && (a == i || b == i);
    const std::size_t other = a == i ? b : a;
    if (mine && !stale_[other] && (p - last_[other]).norm() - radii_[i] - radii_[other] >= 2.0 * reach_) {
      out.push_back({SafetyViolation::Kind::Pair, a, b, false, it->second.since, tick, it->second.deepest});
      it = active_.erase(it);
    } else {
      ++it;
    }
  }
}

void SafetyWatch::check(std::size_t i, std::size_t j, std::uint64_t tick, double gap, std::vector<SafetyViolation>& out) {
  const auto key = std::make_pair(std::min(i, j), std::max(i, j));
  const auto it = active_.find(key);
  if (gap < -tolerance_) {
    if (it == active_.end()) {
      active_[key] = {tick, gap};
      ++count_;
      out.push_back({SafetyViolation::Kind::Pair, key.first, key.second, true, tick, tick, gap});
    } else {
      it->second.deepest = std::min(it->second.deepest, gap);
    }
  } else if (it != active_.end()) {
    out.push_back({SafetyViolation::Kind::Pair, key.first, key.second, false, it->second.since, tick, it->second.deepest});
    active_.erase(it);
  }
}

void SafetyWatch::wall(std::size_t i, std::uint64_t tick, double gap, std::vector<SafetyViolation>& out) {
  const auto key = std::make_pair(i, SIZE_MAX);
  const auto it = active_.find(key);
  if (gap < -tolerance_) {
    if (it == active_.end()) {
      active_[key] = {tick, gap};
      ++count_;
      out.push_back({SafetyViolation::Kind::Wall, i, i, true, tick, tick, gap});
    } else {
      it->second.deepest = std::min(it->second.deepest, gap);
    }
  } else if (it != active_.end()) {
    out.push_back({SafetyViolation::Kind::Wall, i, i, false, it->second.since, tick, it->second.deepest});
    active_.erase(it);
  }
}

}  // namespace fleet
