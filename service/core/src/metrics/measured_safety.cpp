#include "fleet/metrics/measured_safety.hpp"

#include <algorithm>
#include <set>
#include <utility>

#include "fleet/geometry/neighbour_grid.hpp"
#include "fleet/geometry/wall_map.hpp"

namespace fleet {

MeasuredSafety measured_safety(const Scenario& s, const std::vector<MeasuredTrack>& tracks, double arrival_speed,
                               const FilledTicks* filled, double collision_tol) {
  auto measured = [&](std::size_t i, std::uint64_t k) {
    return !filled || i >= filled->size() || (*filled)[i].count(k) == 0;
  };
  MeasuredSafety m;
  m.agents = static_cast<int>(tracks.size());
  const double tolerance = s.controller.goal_tolerance;
  auto at_goal = [&](std::size_t i, const AgentState& x) {
    return (x.position - s.agents[i].goal).norm() <= tolerance && x.velocity.norm() <= arrival_speed;
  };
  std::uint64_t first_tick = UINT64_MAX;
  double last_arrival = 0.0;
  for (std::size_t i = 0; i < tracks.size(); ++i) {
    const MeasuredTrack& t = tracks[i];
    if (t.empty()) continue;
    first_tick = std::min(first_tick, t.begin()->first);
    m.last_tick = std::max(m.last_tick, t.rbegin()->first);
    const std::size_t skipped = filled && i < filled->size() ? (*filled)[i].size() : 0;
    m.states += t.size() - skipped;
    m.missing += t.rbegin()->first - t.begin()->first + 1 - (t.size() - skipped);
    if (!at_goal(i, t.rbegin()->second)) continue;
    ++m.arrived;
    std::uint64_t since = t.rbegin()->first;  // at the goal for good from here
    for (auto it = t.rbegin(); it != t.rend() && (it->second.position - s.agents[i].goal).norm() <= tolerance; ++it)
      since = it->first;
    last_arrival = std::max(last_arrival, static_cast<double>(since) * s.controller.dt);
  }
  if (m.arrived == m.agents && m.agents > 0) m.makespan = last_arrival;
  if (first_tick == UINT64_MAX) return m;

  const WallMap walls = s.world.enclosed_wall_map();  // leaving the world counts
  double max_radius = 0.0;
  for (const AgentSpec& a : s.agents) max_radius = std::max(max_radius, a.radius);
  const double reach = 2.0 * max_radius + 1.0;
  std::set<std::pair<int, int>> hits;  // (i, j) for agents, (i, -1 - wall) for walls
  std::vector<MeasuredTrack::const_iterator> next(tracks.size());
  for (std::size_t i = 0; i < tracks.size(); ++i) next[i] = tracks[i].begin();
  std::vector<Vec2> pos;
  std::vector<std::size_t> who, near;
  std::vector<WallContact> contacts;
  NeighbourGrid grid;
  for (std::uint64_t k = first_tick; k <= m.last_tick; ++k) {
    pos.clear();
    who.clear();
    for (std::size_t i = 0; i < tracks.size(); ++i)
      if (next[i] != tracks[i].end() && next[i]->first == k) {
        if (measured(i, k)) {
          pos.push_back(next[i]->second.position);
          who.push_back(i);
        }
        ++next[i];
      }
    if (pos.empty()) continue;
    grid.build(pos, reach);
    for (std::size_t a = 0; a < pos.size(); ++a) {
      const std::size_t i = who[a];
      const double ri = s.agents[i].radius;
      grid.query(pos[a], reach, a, near);
      for (const std::size_t b : near) {
        if (b <= a) continue;
        const std::size_t j = who[b];
        const double gap = (pos[a] - pos[b]).norm() - ri - s.agents[j].radius;
        if (gap < m.min_separation) {
          m.min_separation = gap;
          m.closest_pair = s.agents[i].id + " and " + s.agents[j].id + " at tick " + std::to_string(k);
        }
        if (gap < -collision_tol) hits.insert({static_cast<int>(i), static_cast<int>(j)});
      }
      walls.contacts(pos[a], ri + 1.0, contacts);
      for (const WallContact& c : contacts) {
        const double gap = c.signed_distance - ri;
        if (gap < m.min_wall_clearance) {
          m.min_wall_clearance = gap;
          m.closest_wall = s.agents[i].id + " at tick " + std::to_string(k);
        }
        if (gap < -collision_tol) hits.insert({static_cast<int>(i), -1 - static_cast<int>(c.wall)});
      }
    }
  }
  m.collisions = static_cast<int>(hits.size());
  return m;
}

}  // namespace fleet
