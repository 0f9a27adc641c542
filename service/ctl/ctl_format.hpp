#pragma once
// fleet_ctl's output: aligned tables for people, JSON for scripts. The JSON is written
// with nlohmann::json (fields in the order below; invalid UTF-8 from the network is
// replaced, not thrown on; non-finite numbers come out as null).
#include <map>
#include <string>

#include "FleetMsgs.h"
#include "fleet/dds/convert.hpp"
#include "fleet_view.hpp"

namespace fleet::ctl {

using dds::mode_name;
/// (x, y), fixed decimals.
std::string text_point(const msg::Vector2& p, int decimals = 2);

/// Rows: the agents the daemon reports on (with `all`, also the ids it rejected).
std::string agents_table(const std::map<std::string, AgentRow>& agents, bool all);
std::string agents_json(const std::map<std::string, AgentRow>& agents, bool all);

/// One line each: {"type":"status",...}, {"type":"diagnostics",...}, {"type":"daemon","present":...}.
std::string status_json(const msg::AgentStatus& s);
std::string diagnostics_json(const msg::TickDiagnostics& d);
std::string daemon_json(bool present);
/// The diagnostics as one line of text for the terminal view.
std::string diagnostics_text(const msg::TickDiagnostics& d);

std::string world_text(const msg::World& w);
/// The shape of the daemon's web API /api/world (fleet/report/world_json.hpp):
/// {"name", "dt" (control period, s), "bounds": {"min": [x, y], "max": [x, y]}, "walls": [[[x, y], ...], ...]}.
std::string world_json(const msg::World& w);

}  // namespace fleet::ctl
