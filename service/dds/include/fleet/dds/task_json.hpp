#pragma once
// Task statuses as JSON, the one shape fleet_ctl task list --json and the web view's
// GET /api/tasks both give: an array of {"id", "state", "agent", "stop" (1-based),
// "stops", "target": [x, y] (m), "laps", "repeat", "priority", "accepted_at",
// "assigned_at", "finished_at" (s of the daemon's clock, -1: not yet), "stalled",
// "reason"}.
#include <string>
#include <vector>

#include "FleetMsgs.h"

namespace fleet::dds {

std::string task_statuses_json(const std::vector<msg::TaskStatus>& tasks);

}  // namespace fleet::dds
