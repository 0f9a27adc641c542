#pragma once
// A scenario's world as JSON, for the live web view (/api/world) and beside the
// trajectory CSV of a recorded run (NAME_world.json), so a run can be replayed
// with its walls. World frame, metres:
//   {"name": ..., "dt": s, "bounds": {"min": [x, y], "max": [x, y]},
//    "walls": [[[x, y], ...], ...],              each wall's polygon, in order
//    "agents": [{"id": ..., "radius": m, "goal": [x, y]}, ...]}   (with_agents only)
#include <string>

#include "fleet/scenario/scenario.hpp"

namespace fleet {

std::string world_json(const Scenario& s, bool with_agents);

/// world_json(s, true) into the file at `path`. Returns false and, when `error` is
/// not null, sets a message on failure.
bool write_world_json_file(const Scenario& s, const std::string& path, std::string* error);

}  // namespace fleet
