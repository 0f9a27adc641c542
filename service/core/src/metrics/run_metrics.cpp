#include "fleet/metrics/run_metrics.hpp"

#include <algorithm>
#include <limits>
#include <set>

#include "fleet/geometry/neighbour_grid.hpp"

namespace fleet {

namespace {
double directed_hausdorff(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  double worst = 0.0;
  for (const Vec2& p : a) {
    double best = std::numeric_limits<double>::infinity();
    for (const Vec2& q : b) {
      best = std::min(best, (p - q).squaredNorm());
      if (best <= worst) break;  // cannot raise the maximum any more
    }
    worst = std::max(worst, best);
  }
  return std::sqrt(worst);
}
}  // namespace

double hausdorff(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  if (a.empty() || b.empty()) return 0.0;
  return std::max(directed_hausdorff(a, b), directed_hausdorff(b, a));
}

RunMetrics compute_metrics(const Scenario& s, const RunRecord& r,
                           const std::vector<std::vector<Vec2>>& nominal, double collision_tol) {
  RunMetrics m;
  m.agents = static_cast<int>(r.agents.size());
  m.qp_solver = r.qp_solver;
  m.deadlocks = r.deadlocks_detected;
  m.sim_time = r.ticks * r.dt;
  // Pairwise metrics compare agents at the same tick, so they stop where the
  // shortest track ends (reading past it crashed fleet_launch once).
  const std::size_t expected = r.ticks >= 0 ? static_cast<std::size_t>(r.ticks) + 1 : 0;
  std::size_t aligned = r.agents.empty() ? 0 : expected;
  for (const AgentTrack& t : r.agents) {
    aligned = std::min(aligned, t.position.size());
    m.missing_samples += static_cast<int>(expected - std::min(expected, t.position.size()));
  }
  m.aligned_samples = static_cast<int>(aligned);

  double first = std::numeric_limits<double>::infinity(), last = 0.0;
  double dv_sum = 0.0, pd_sum = 0.0, arrival_sum = 0.0;
  long dv_count = 0;
  for (std::size_t i = 0; i < r.agents.size(); ++i) {
    const AgentTrack& t = r.agents[i];
    if (t.arrival_time >= 0.0) {
      ++m.arrived;
      first = std::min(first, t.arrival_time);
      last = std::max(last, t.arrival_time);
      arrival_sum += t.arrival_time;
    }
    for (std::size_t k = 0; k + 1 < t.velocity.size(); ++k) {
      dv_sum += std::abs(t.velocity[k + 1].norm() - t.velocity[k].norm());
      ++dv_count;
    }
    if (i < nominal.size()) pd_sum += hausdorff(t.position, nominal[i]);
    m.perturbations += static_cast<int>(t.pseudo_goals.size());
  }
  m.avg_delta_velocity = dv_count ? dv_sum / static_cast<double>(dv_count) : 0.0;
  m.path_deviation = nominal.empty() || r.agents.empty() ? 0.0 : pd_sum / static_cast<double>(r.agents.size());
  if (m.arrived == m.agents && m.agents > 0) {
    m.makespan = last;
    m.makespan_ratio = first > 0.0 ? last / first : 1.0;
    m.mean_time_to_goal = arrival_sum / m.agents;
  }

  // Safety: every tick, every nearby pair and every wall.
  const WallMap walls = s.world.enclosed_wall_map();  // leaving the world counts
  std::set<std::pair<int, int>> hits;  // (i, j) for agents, (i, -1 - wall) for walls
  m.min_separation = std::numeric_limits<double>::infinity();
  m.min_wall_clearance = std::numeric_limits<double>::infinity();
  double max_radius = 0.0;
  for (const AgentTrack& t : r.agents) max_radius = std::max(max_radius, t.radius);
  NeighbourGrid grid;
  std::vector<Vec2> pos(r.agents.size());
  std::vector<std::size_t> near;
  std::vector<WallContact> contacts;
  const double reach = 2.0 * max_radius + 1.0;
  for (std::size_t k = 0; k < aligned; ++k) {
    for (std::size_t i = 0; i < r.agents.size(); ++i) pos[i] = r.agents[i].position[k];
    grid.build(pos, reach);
    for (std::size_t i = 0; i < pos.size(); ++i) {
      const double ri = r.agents[i].radius;
      grid.query(pos[i], reach, i, near);
      for (std::size_t j : near) {
        if (j <= i) continue;
        const double gap = (pos[i] - pos[j]).norm() - ri - r.agents[j].radius;
        m.min_separation = std::min(m.min_separation, gap);
        if (gap < -collision_tol) hits.insert({static_cast<int>(i), static_cast<int>(j)});
      }
      walls.contacts(pos[i], ri + 1.0, contacts);
      for (const WallContact& c : contacts) {
        const double gap = c.signed_distance - ri;
        m.min_wall_clearance = std::min(m.min_wall_clearance, gap);
        if (gap < -collision_tol) hits.insert({static_cast<int>(i), -1 - static_cast<int>(c.wall)});
      }
    }
  }
  m.collisions = static_cast<int>(hits.size());

  double wall_s = 0.0, cpu_s = 0.0;
  for (const TickStats& st : r.stats) {
    m.qp_solves += st.qp_solves;
    m.fast_solves += st.fast_solves;
    m.fast_rejected += st.fast_rejected;
    m.fast_infeasible += st.fast_infeasible;
    m.ipopt_components += st.ipopt_components;
    m.ipopt_calls += st.ipopt_calls;
    m.largest_component = std::max(m.largest_component, st.largest_component);
    m.fallbacks += st.fallbacks;
    m.feasible_fallbacks += st.feasible_fallbacks;
    m.least_violation_fallbacks += st.least_violation_fallbacks;
    wall_s += st.filter_wall_s;
    cpu_s += st.filter_cpu_s;
  }
  if (!r.stats.empty()) {
    const double n = static_cast<double>(r.stats.size());
    m.qp_solves_per_tick = m.qp_solves / n;
    m.filter_ms_per_tick = 1e3 * wall_s / n;
    m.filter_cpu_ms_per_tick = 1e3 * cpu_s / n;
  }
  m.success = m.arrived == m.agents && m.collisions == 0 && !r.timed_out && m.missing_samples == 0;
  return m;
}

}  // namespace fleet
