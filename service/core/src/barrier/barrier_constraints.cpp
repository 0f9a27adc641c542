#include "fleet/barrier/barrier_constraints.hpp"

#include <algorithm>
#include <cmath>

namespace fleet {

namespace {
double guarded_sqrt(double two_a_gap, double two_a_min) { return std::sqrt(std::max(two_a_gap, two_a_min)); }
}  // namespace

double delay_margin(const BarrierAgent& a) { return a.delay > 0.0 ? a.delay * std::max(a.max_speed, 0.0) : 0.0; }

double usable_margin(double gap, double closing, double a, double wanted, double held) {
  // Free space: the gap left once the pair (or the agent and the wall) has braked to
  // rest with authority a. Taking (free + held) / 2 keeps h >= 0 wherever it was with
  // the held margin, and keeps the held margin wherever the state still leaves it room
  // (docs/math.md, "Delayed commands").
  if (!(wanted > 0.0) || !(a > 0.0)) return 0.0;
  const double stop = closing < 0.0 ? closing * closing / (2.0 * a) : 0.0;
  return std::clamp(0.5 * (gap - stop + std::max(held, 0.0)), 0.0, wanted);
}

namespace {
/// What a pair row is computed from: its normal, closing speed and gap before margins.
struct PairGeometry {
  Vec2 n;
  double dist, closing, gap, a;
};
PairGeometry pair_geometry(const BarrierAgent& i, const BarrierAgent& j) {
  const Vec2 dp = i.state.position - j.state.position;
  const double dist = std::max(dp.norm(), 1e-9);
  const Vec2 n = dp / dist;
  return {n, dist, n.dot(i.state.velocity - j.state.velocity), dist - i.radius - j.radius,
          i.max_accel + j.max_accel};
}
struct WallGeometry {
  Vec2 n;
  double closing, gap;
};
WallGeometry wall_geometry(const BarrierAgent& a, const Vec2& closest, bool inside) {
  // A centre inside the wall (an overlap already) has its way out towards the closest
  // boundary point: the row must not take the wall's inside for free space.
  const Vec2 d = inside ? closest - a.state.position : a.state.position - closest;
  const double dist = d.norm();
  const Vec2 n = d / std::max(dist, 1e-9);
  return {n, n.dot(a.state.velocity), (inside ? -dist : dist) - a.radius};
}
}  // namespace

double pair_margin(const BarrierAgent& i, const BarrierAgent& j, double held) {
  const PairGeometry g = pair_geometry(i, j);
  return usable_margin(g.gap, g.closing, g.a, delay_margin(i) + delay_margin(j), held);
}

double wall_margin(const BarrierAgent& a, const Vec2& closest, double held, bool inside) {
  const WallGeometry g = wall_geometry(a, closest, inside);
  return usable_margin(g.gap, g.closing, a.max_accel, delay_margin(a), held);
}

double pair_barrier(const BarrierAgent& i, const BarrierAgent& j, const BarrierParams& p, double held) {
  const PairGeometry g = pair_geometry(i, j);
  const double gap = g.gap - usable_margin(g.gap, g.closing, g.a, delay_margin(i) + delay_margin(j), held);
  return guarded_sqrt(2.0 * g.a * gap, 2.0 * g.a * p.min_gap) + g.closing;
}

LinearRow pair_row(std::int32_t i, std::int32_t j, const BarrierAgent& ai, const BarrierAgent& aj,
                   const BarrierParams& p, double margin) {
  const PairGeometry g = pair_geometry(ai, aj);
  const double root = guarded_sqrt(2.0 * g.a * (g.gap - margin), 2.0 * g.a * p.min_gap);
  const double h = root + g.closing;  // closing > 0 when separating
  const Vec2 dv = ai.state.velocity - aj.state.velocity;
  const double tangential2 = std::max(0.0, dv.squaredNorm() - g.closing * g.closing);
  LinearRow row;
  row.i = i;
  row.ai = -g.n;
  row.j = j;
  row.aj = g.n;
  row.b = p.gamma * h * h * h + tangential2 / g.dist + g.a * g.closing / root;
  return row;
}

LinearRow pair_row(std::int32_t i, std::int32_t j, const BarrierAgent& ai, const BarrierAgent& aj,
                   const BarrierParams& p) {
  return pair_row(i, j, ai, aj, p, pair_margin(ai, aj));
}

double wall_barrier(const BarrierAgent& a, const Vec2& closest, const BarrierParams& p, double held, bool inside) {
  const WallGeometry g = wall_geometry(a, closest, inside);
  const double alpha = a.max_accel;
  const double gap = g.gap - usable_margin(g.gap, g.closing, alpha, delay_margin(a), held);
  return guarded_sqrt(2.0 * alpha * gap, 2.0 * alpha * p.min_gap) + g.closing;
}

LinearRow wall_row(std::int32_t i, const BarrierAgent& a, const Vec2& closest, const BarrierParams& p,
                   double margin, bool inside) {
  const WallGeometry g = wall_geometry(a, closest, inside);
  const double alpha = a.max_accel;
  const double root = guarded_sqrt(2.0 * alpha * (g.gap - margin), 2.0 * alpha * p.min_gap);
  const double h = root + g.closing;
  LinearRow row;
  row.i = i;
  row.ai = -g.n;
  row.b = p.gamma * h * h * h + alpha * g.closing / root;
  return row;
}

LinearRow wall_row(std::int32_t i, const BarrierAgent& a, const Vec2& closest, const BarrierParams& p) {
  return wall_row(i, a, closest, p, wall_margin(a, closest));
}

bool speed_row(std::int32_t i, const BarrierAgent& a, const BarrierParams& p, LinearRow& out) {
  // ||v + u dt||^2 = ||v||^2 + 2 dt v.u + dt^2 ||u||^2 <= v_max^2 holds for every
  // ||u|| <= alpha when 2 dt v.u <= v_max^2 - (alpha dt)^2 - ||v||^2.
  const double speed = a.state.velocity.norm();
  if (speed <= 1e-9) return false;
  const double budget = a.max_speed * a.max_speed - std::pow(a.max_accel * p.dt, 2) -
                        a.state.velocity.squaredNorm();
  out = LinearRow{};
  out.i = i;
  out.ai = a.state.velocity / speed;
  out.b = budget / (2.0 * p.dt * speed);
  return true;
}

double row_cutoff_gap(double a, double closing_speed, double gamma) {
  // Worst case (approaching at closing_speed, no tangential motion):
  //   b(s) = gamma (w - c)^3 - a c / w,  w = sqrt(2 a s),
  // is increasing in s; the row is implied by ||u_i||, ||u_j|| within their bounds
  // once b(s) >= a (normalised row: |n.(u_i - u_j)| <= a). With margins, s is the
  // gap left after them.
  if (!(a > 0.0)) return 0.0;  // nothing can brake: no row is ever built for it
  const double c = closing_speed;
  auto implied = [&](double s) {
    const double w = std::sqrt(2.0 * a * s);
    return w > c && gamma * std::pow(w - c, 3) - a * c / w >= a;
  };
  double hi = 1.0;
  while (!implied(hi)) hi *= 2.0;
  double lo = 0.0;
  for (int k = 0; k < 60; ++k) {
    const double mid = 0.5 * (lo + hi);
    (implied(mid) ? hi : lo) = mid;
  }
  return hi;
}

BarrierBuilder::BarrierBuilder(const WallMap& walls, BarrierParams params)
    : walls_(walls), params_(params) {}

double BarrierBuilder::cached_cutoff(double a, double closing_speed) {
  for (const auto& [key, value] : cutoffs_)
    if (key.first == a && key.second == closing_speed) return value;
  const double s = row_cutoff_gap(a, closing_speed, params_.gamma);
  cutoffs_.push_back({{a, closing_speed}, s});
  return s;
}

namespace {
constexpr std::uint64_t kNoKey = BarrierBuilder::kNoRowKey;
/// A row's key across ticks: the pair of ids, or an id and a wall (high bit set).
std::uint64_t pair_key(const BarrierAgent& a, const BarrierAgent& b) {
  if (a.id < 0 || b.id < 0) return kNoKey;
  const auto lo = static_cast<std::uint64_t>(std::min(a.id, b.id)), hi = static_cast<std::uint64_t>(std::max(a.id, b.id));
  return lo << 32 | hi;
}
std::uint64_t wall_key(const BarrierAgent& a, std::uint32_t wall) {
  if (a.id < 0) return kNoKey;
  return static_cast<std::uint64_t>(a.id) << 32 | 0x80000000ULL | (wall & 0x7fffffffU);
}
/// The low word of wall 2^31 - 1 (scenarios hold far fewer walls) names the speed row.
std::uint64_t speed_key(const BarrierAgent& a) {
  if (a.id < 0) return kNoKey;
  return static_cast<std::uint64_t>(a.id) << 32 | 0xffffffffULL;
}
}  // namespace

void BarrierBuilder::push(LinearRow row, std::uint64_t key, std::vector<LinearRow>& rows) {
  rows.push_back(row);
  keys_.push_back(key);
}

double BarrierBuilder::held(std::uint64_t key) const {
  if (key == kNoKey || held_.empty()) return 0.0;
  const auto it = held_.find(key);
  return it == held_.end() ? 0.0 : it->second;
}

void BarrierBuilder::hold(std::uint64_t key, double margin) {
  if (key != kNoKey && margin > 0.0) holding_[key] = margin;
}

void BarrierBuilder::add_pair_row(std::int32_t i, std::int32_t j, const BarrierAgent& a, const BarrierAgent& b,
                                  std::vector<LinearRow>& rows) {
  const std::uint64_t key = pair_key(a, b);
  const double margin = delay_margin(a) + delay_margin(b) > 0.0 ? pair_margin(a, b, held(key)) : 0.0;
  hold(key, margin);
  push(pair_row(i, j, a, b, params_, margin), key, rows);
}

void BarrierBuilder::add_single_agent_rows(std::int32_t i, const BarrierAgent& a, double wall_range,
                                           std::vector<LinearRow>& rows) {
  if (!(a.max_accel > 0.0)) return;  // a static obstacle (dead agent) has no control
  walls_.contacts(a.state.position, wall_range, contacts_);
  const bool delayed = delay_margin(a) > 0.0;
  for (const WallContact& c : contacts_) {
    const std::uint64_t key = wall_key(a, c.wall);
    const bool inside = c.signed_distance < 0.0;
    const double margin = delayed ? wall_margin(a, c.closest, held(key), inside) : 0.0;
    hold(key, margin);
    push(wall_row(i, a, c.closest, params_, margin, inside), key, rows);
  }
  LinearRow speed;
  if (speed_row(i, a, params_, speed)) push(speed, speed_key(a), rows);
}

void BarrierBuilder::build(const std::vector<BarrierAgent>& agents, std::vector<LinearRow>& rows) {
  rows.clear();
  keys_.clear();
  holding_.clear();
  build_rows(agents, rows);
  held_.swap(holding_);
}

void BarrierBuilder::build_rows(const std::vector<BarrierAgent>& agents, std::vector<LinearRow>& rows) {
  if (agents.empty()) return;
  double max_reach = 0.0, max_radius = 0.0, max_margin = 0.0;
  margins_.resize(agents.size());
  for (std::size_t i = 0; i < agents.size(); ++i) {
    const BarrierAgent& a = agents[i];
    margins_[i] = delay_margin(a);
    max_radius = std::max(max_radius, a.radius);
    max_margin = std::max(max_margin, margins_[i]);
    if (!(a.max_accel > 0.0)) continue;
    // Pairs with a static obstacle have only this agent's authority.
    max_reach = std::max({max_reach, cached_cutoff(2.0 * a.max_accel, 2.0 * a.max_speed),
                          cached_cutoff(a.max_accel, 2.0 * a.max_speed)});
  }
  positions_.resize(agents.size());
  for (std::size_t i = 0; i < agents.size(); ++i) positions_[i] = agents[i].state.position;
  const double query = 2.0 * (max_radius + max_margin) + max_reach;
  grid_.build(positions_, query);
  for (std::size_t i = 0; i < agents.size(); ++i) {
    const BarrierAgent& a = agents[i];
    grid_.query(a.state.position, query, i, neighbours_);
    for (std::size_t j : neighbours_) {
      if (j <= i) continue;  // each pair once
      const BarrierAgent& b = agents[j];
      if (!(a.max_accel + b.max_accel > 0.0)) continue;  // two static obstacles
      const double gap = (a.state.position - b.state.position).norm() - a.radius - b.radius - margins_[i] - margins_[j];
      if (gap > cached_cutoff(a.max_accel + b.max_accel, a.max_speed + b.max_speed)) continue;
      add_pair_row(static_cast<std::int32_t>(i), static_cast<std::int32_t>(j), a, b, rows);
    }
    const double wall_range = a.radius + margins_[i] + cached_cutoff(a.max_accel, a.max_speed);
    add_single_agent_rows(static_cast<std::int32_t>(i), a, wall_range, rows);
  }
}

void BarrierBuilder::build_all_pairs(const std::vector<BarrierAgent>& agents,
                                     std::vector<LinearRow>& rows) {
  rows.clear();
  keys_.clear();
  holding_.clear();
  for (std::size_t i = 0; i < agents.size(); ++i) {
    for (std::size_t j = i + 1; j < agents.size(); ++j)
      if (agents[i].max_accel + agents[j].max_accel > 0.0)
        add_pair_row(static_cast<std::int32_t>(i), static_cast<std::int32_t>(j), agents[i], agents[j], rows);
    const BarrierAgent& a = agents[i];
    add_single_agent_rows(static_cast<std::int32_t>(i), a,
                          a.radius + delay_margin(a) + cached_cutoff(a.max_accel, a.max_speed),
                          rows);
  }
  held_.swap(holding_);
}

}  // namespace fleet
