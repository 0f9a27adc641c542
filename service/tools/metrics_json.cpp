#include "metrics_json.hpp"

#include <limits>
#include <type_traits>

namespace fleet {

// One list of (name, member) pairs keeps the two directions in step.
template <typename F>
void for_each_field(RunMetrics& m, F&& f) {
  f("success", m.success);
  f("agents", m.agents);
  f("arrived", m.arrived);
  f("avg_delta_velocity", m.avg_delta_velocity);
  f("path_deviation", m.path_deviation);
  f("makespan", m.makespan);
  f("makespan_ratio", m.makespan_ratio);
  f("mean_time_to_goal", m.mean_time_to_goal);
  f("min_separation", m.min_separation);
  f("min_wall_clearance", m.min_wall_clearance);
  f("collisions", m.collisions);
  f("deadlocks", m.deadlocks);
  f("perturbations", m.perturbations);
  f("qp_solver", m.qp_solver);
  f("qp_solves", m.qp_solves);
  f("qp_solves_per_tick", m.qp_solves_per_tick);
  f("fast_solves", m.fast_solves);
  f("fast_rejected", m.fast_rejected);
  f("fast_infeasible", m.fast_infeasible);
  f("ipopt_components", m.ipopt_components);
  f("ipopt_calls", m.ipopt_calls);
  f("largest_component", m.largest_component);
  f("filter_ms_per_tick", m.filter_ms_per_tick);
  f("filter_cpu_ms_per_tick", m.filter_cpu_ms_per_tick);
  f("fallbacks", m.fallbacks);
  f("feasible_fallbacks", m.feasible_fallbacks);
  f("least_violation_fallbacks", m.least_violation_fallbacks);
  f("sim_time", m.sim_time);
  f("aligned_samples", m.aligned_samples);
  f("missing_samples", m.missing_samples);
}

nlohmann::json metrics_to_json(const RunMetrics& metrics) {
  nlohmann::json j;
  RunMetrics m = metrics;
  for_each_field(m, [&](const char* name, auto& value) { j[name] = value; });
  return j;
}

RunMetrics metrics_from_json(const nlohmann::json& j) {
  RunMetrics m;
  for_each_field(m, [&](const char* name, auto& value) {
    const nlohmann::json& v = j.at(name);
    // JSON has no infinity: nlohmann writes a non-finite double as null (e.g. the
    // minimum separation of a 1-agent run, which has no pairs).
    if constexpr (std::is_floating_point_v<std::decay_t<decltype(value)>>) {
      if (v.is_null()) {
        value = std::numeric_limits<double>::infinity();
        return;
      }
    }
    v.get_to(value);
  });
  return m;
}

nlohmann::json lifelong_to_json(const std::string& controller, std::size_t agents, double rate, std::uint64_t seed,
                   const LifelongResult& r) {
  return nlohmann::json{{"world", "lifelong_warehouse"}, {"agents", agents}, {"controller", controller}, {"rate_per_s", rate},
          {"seed", seed}, {"simulated_s", r.simulated_s}, {"wall_s", r.wall_s}, {"tasks_arrived", r.tasks_arrived},
          {"tasks_completed", r.tasks_completed}, {"tasks_open", r.tasks_open}, {"tasks_refused", r.tasks_refused},
          {"tasks_abandoned", r.tasks_abandoned}, {"throughput_per_hour", r.throughput_per_hour},
          {"latency_median_s", r.latency_median}, {"latency_p95_s", r.latency_p95}, {"latency_max_s", r.latency_max},
          {"wait_median_s", r.wait_median}, {"idle_share", r.idle_share}, {"deadlocks", r.deadlocks},
          {"perturbations", r.perturbations}, {"collisions", r.collisions}, {"wall_collisions", r.wall_collisions},
          {"min_separation_m", r.min_separation}, {"min_wall_clearance_m", r.min_wall_clearance},
          {"longest_without_progress_s", r.longest_without_progress_s}, {"stall_reports", r.stalls.size()}, {"stall_replans", r.stall_replans},
          {"filter_ms_median", r.filter_ms_median}, {"filter_ms_p99", r.filter_ms_p99},
          {"filter_ms_max", r.filter_ms_max}, {"tick_ms_median", r.tick_ms_median}, {"tick_ms_p99", r.tick_ms_p99},
          {"largest_component", r.largest_component}};
}

}  // namespace fleet
