#include "fleet/realtime/plan_verifier.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

namespace fleet {

namespace {
std::uint64_t cell_key(long x, long y) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(x)) << 32) | static_cast<std::uint32_t>(y);
}
}  // namespace

void PlanVerifier::begin(const std::vector<const PossibleFutures*>& robots) {
  entries_.clear();
  visited_.clear();
  cells_.clear();
  accepted_.clear();
  for (std::size_t i = 0; i < robots.size(); ++i)
    if (robots[i])
      for (const Future& f : robots[i]->futures()) insert(i, &f);
}

void PlanVerifier::insert(std::size_t robot, const Future* f) {
  const std::size_t e = entries_.size();
  entries_.push_back({robot, f});
  visited_.push_back(0);
  const Aabb& b = f->bounds();
  const long x0 = static_cast<long>(std::floor(b.min.x() / cell_)), x1 = static_cast<long>(std::floor(b.max.x() / cell_));
  const long y0 = static_cast<long>(std::floor(b.min.y() / cell_)), y1 = static_cast<long>(std::floor(b.max.y() / cell_));
  for (long x = x0; x <= x1; ++x)
    for (long y = y0; y <= y1; ++y) cells_[cell_key(x, y)].push_back(e);
}

template <typename Visit>
void PlanVerifier::for_each_near(const Aabb& box, Visit visit) const {
  ++stamp_;
  const long x0 = static_cast<long>(std::floor(box.min.x() / cell_)), x1 = static_cast<long>(std::floor(box.max.x() / cell_));
  const long y0 = static_cast<long>(std::floor(box.min.y() / cell_)), y1 = static_cast<long>(std::floor(box.max.y() / cell_));
  for (long x = x0; x <= x1; ++x)
    for (long y = y0; y <= y1; ++y) {
      const auto it = cells_.find(cell_key(x, y));
      if (it == cells_.end()) continue;
      for (const std::size_t e : it->second) {
        if (visited_[e] == stamp_) continue;
        visited_[e] = stamp_;
        if (entries_[e].future->bounds().overlaps(box) && !visit(entries_[e])) return;
      }
    }
}

bool PlanVerifier::admissible(std::size_t i, const Future& f, const Future& current) const {
  // Clear: admissible. Already too close while on its current plan (outside the
  // invariant: a joiner, a frozen robot): no worse than that plan, up to what the bound
  // between ticks adds to a moving future (|w| dt^2 / 8 for the relative acceleration).
  if (const double wall = least_wall_gap(f, walls_, dt_); wall < 0.0 && !no_deeper(wall, least_wall_gap(current, walls_, dt_), dt_))
    return false;
  bool ok = true;
  for_each_near(f.bounds(), [&](const Entry& e) {
    if (e.robot == i) return true;
    const double gap = least_gap(f, *e.future, dt_);
    if (gap < 0.0) ok = no_deeper(gap, least_gap(current, *e.future, dt_), dt_);
    return ok;
  });
  return ok;
}

void PlanVerifier::accept(std::size_t i, const Future& f) {
  accepted_.push_back(std::make_unique<Future>(f));
  insert(i, accepted_.back().get());
}

}  // namespace fleet
