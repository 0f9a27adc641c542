#pragma once
// The paper's metrics (definitions from its authors' SMGLib, docs/metrics.md)
// plus safety and cost figures, computed from a RunRecord.
#include <string>
#include <vector>

#include "fleet/geometry/vec2.hpp"
#include "fleet/scenario/scenario.hpp"
#include "fleet/sim/run_record.hpp"

namespace fleet {

struct RunMetrics {
  bool success = false;        ///< all at goal, no collision, within the time limit
  int agents = 0;
  int arrived = 0;
  double avg_delta_velocity = 0.0;  ///< m/s per tick: mean | ||v_{k+1}|| - ||v_k|| |
  double path_deviation = 0.0;      ///< m: mean over agents of Hausdorff(actual, nominal)
  double makespan = -1.0;           ///< s: last arrival (-1 unless all arrived)
  double makespan_ratio = -1.0;     ///< last arrival / first arrival
  double mean_time_to_goal = -1.0;  ///< s: mean arrival time over agents (-1 unless all arrived)
  double min_separation = 0.0;      ///< m: min over ticks and pairs of ||p_i - p_j|| - r_i - r_j
  double min_wall_clearance = 0.0;  ///< m: min over ticks of wall distance - r_i
  int collisions = 0;               ///< pairs (agent-agent or agent-wall) that ever overlapped
  int deadlocks = 0;
  int perturbations = 0;
  std::string qp_solver;            ///< "auto" or "ipopt" (SBC and SPGP), else empty
  int qp_solves = 0;                ///< QP components solved, by either path (TickStats)
  double qp_solves_per_tick = 0.0;
  int fast_solves = 0;              ///< components certified on the fast path
  int fast_rejected = 0;            ///< fast-path answers the certificate refused (Ipopt took them)
  int fast_infeasible = 0;          ///< components the fast path proved infeasible (braked)
  int ipopt_components = 0;         ///< components Ipopt solved
  int ipopt_calls = 0;              ///< Ipopt solves
  int largest_component = 0;        ///< agents, over the run
  double filter_ms_per_tick = 0.0;  ///< mean wall-clock safety-filter time per tick
  double filter_cpu_ms_per_tick = 0.0;
  int fallbacks = 0;
  int feasible_fallbacks = 0;       ///< components given the fast path's feasible iterate (TickStats)
  int least_violation_fallbacks = 0;  ///< components given the least-violating iterate (TickStats)
  double sim_time = 0.0;            ///< simulated seconds
  /// Samples per agent that every agent has (ticks 0..aligned_samples-1): the
  /// part the pairwise metrics (separation, collisions, clearance) cover. Equals
  /// ticks + 1 for a complete recording.
  int aligned_samples = 0;
  /// Agent samples the recording lacks: over agents, ticks + 1 minus the
  /// samples of its track (a track cut short by a lost or late sample). A run
  /// with missing samples is not a success: its safety is unverified there.
  int missing_samples = 0;
};

/// Symmetric discrete Hausdorff distance between two polylines' samples, m.
double hausdorff(const std::vector<Vec2>& a, const std::vector<Vec2>& b);

/// `nominal[i]` is agent i's trajectory when alone in the world (empty: skip
/// path deviation). Overlaps count as collisions beyond `collision_tol` metres.
/// Tracks may be shorter than r.ticks + 1 or differ in length (a recording over
/// DDS with gaps): per-agent figures use each track as it is, pairwise ones the
/// aligned common part, and the gap is reported in missing_samples.
RunMetrics compute_metrics(const Scenario& s, const RunRecord& r,
                           const std::vector<std::vector<Vec2>>& nominal,
                           double collision_tol = 1e-6);

}  // namespace fleet
