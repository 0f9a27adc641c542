// Fuzz target: the scenario loader on arbitrary YAML text. parse_scenario either
// throws ScenarioError naming at least one problem, or returns a scenario that keeps
// the promises of docs/scenario-format.md (finite numbers, positive sizes, unique ids,
// simple walls); the geometric checks then run on it without planning. Any other
// exception escaping is a finding (libFuzzer reports it as a crash).
#include <cmath>
#include <set>
#include <string>

#include "fleet/scenario/scenario_loader.hpp"
#include "fleet/scenario/scenario_validation.hpp"
#include "fuzz_check.hpp"

namespace {
bool finite_positive(double v) { return std::isfinite(v) && v > 0.0; }
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  fleet::Scenario s;
  try {
    s = fleet::parse_scenario(text, "fuzz.yaml");
  } catch (const fleet::ScenarioError& e) {
    FUZZ_CHECK(!e.problems().empty(), "a ScenarioError without a problem");
    return 0;
  }
  FUZZ_CHECK(!s.agents.empty(), "a scenario without agents was accepted");
  const fleet::Aabb& b = s.world.bounds;
  FUZZ_CHECK(fleet::is_finite(b.min) && fleet::is_finite(b.max) && b.min.x() < b.max.x() && b.min.y() < b.max.y(),
             "bounds accepted that are not a finite, non-empty box");
  std::set<std::string> ids;
  for (const fleet::AgentSpec& a : s.agents) {
    FUZZ_CHECK(ids.insert(a.id).second, "duplicate id '%s' accepted", a.id.c_str());
    FUZZ_CHECK(fleet::is_finite(a.start) && fleet::is_finite(a.goal), "agent '%s': non-finite start or goal",
               a.id.c_str());
    FUZZ_CHECK(finite_positive(a.radius) && finite_positive(a.max_accel) && finite_positive(a.max_speed),
               "agent '%s': radius %g, max_accel %g, max_speed %g accepted", a.id.c_str(), a.radius, a.max_accel,
               a.max_speed);
  }
  for (const fleet::WallSpec& w : s.world.walls)
    FUZZ_CHECK(fleet::is_simple(w.shape.vertices()), "wall '%s' is not a simple polygon", w.name.c_str());
  FUZZ_CHECK(finite_positive(s.controller.dt), "dt %g accepted", s.controller.dt);

  fleet::ValidationOptions options;
  options.check_reachability = false;  // the planner is the controller harness's business
  for (const fleet::ScenarioProblem& p : fleet::find_scenario_problems(s, options))
    FUZZ_CHECK(!p.what.empty(), "a problem without a description at '%s'", p.path.c_str());
  return 0;
}
