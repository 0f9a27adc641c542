#pragma once
// Reading scenario YAML (format: docs/scenario-format.md). Parsing is strict:
// unknown or duplicate keys, missing fields, non-finite numbers and values beyond
// the documented limits (scenario_limits.hpp) are errors.
#include <string>

#include "fleet/scenario/scenario.hpp"
#include "fleet/scenario/scenario_error.hpp"
#include "fleet/scenario/scenario_validation.hpp"

namespace fleet {

/// Parses YAML text; `source` names it in messages. Throws ScenarioError listing
/// every field problem found, or the limits the whole breaks (find_limit_problems).
/// Does not check geometry (see validate_scenario). Text over limits::kMaxFileBytes
/// is refused unparsed.
Scenario parse_scenario(const std::string& yaml_text, const std::string& source);

/// The file's text; throws ScenarioError when it cannot be read or is larger than
/// limits::kMaxFileBytes (refused before reading when its size is known).
std::string read_scenario_file(const std::string& path);

/// Reads and parses a file, then runs validate_scenario. Throws ScenarioError.
Scenario load_scenario(const std::string& path, const ValidationOptions& options = {});

}  // namespace fleet
