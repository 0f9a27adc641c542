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

}  // namespace fleet
