#pragma once
// RunMetrics (and a lifelong run's figures) as JSON, the record format of fleet_sim
// --json and fleet_experiments.
#include <nlohmann/json.hpp>

#include "fleet/lifelong/lifelong_run.hpp"
#include "fleet/metrics/run_metrics.hpp"

namespace fleet {

nlohmann::json metrics_to_json(const RunMetrics& m);
/// Inverse of metrics_to_json (a null number reads back as +infinity, which is
/// what a non-finite value was written as); throws nlohmann::json::exception on
/// a missing or mistyped field.
RunMetrics metrics_from_json(const nlohmann::json& j);
/// A lifelong run's figures with what it ran: world, agents, controller, rate (tasks/s), seed.
nlohmann::json lifelong_to_json(const std::string& controller, std::size_t agents, double rate, std::uint64_t seed,
                                const LifelongResult& r);

}  // namespace fleet
