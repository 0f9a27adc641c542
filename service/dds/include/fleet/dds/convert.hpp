#pragma once
// Conversions between wire types and core types (both in the world frame, SI units).
#include <chrono>
#include <string>

#include "FleetMsgs.h"
#include "fleet/lifelong/task.hpp"
#include "fleet/scenario/scenario.hpp"
#include "fleet/realtime/agent_loop.hpp"
#include "fleet/sim/agent_mode.hpp"

namespace fleet::dds {

inline msg::Vector2 to_msg(const Vec2& v) {
  msg::Vector2 m;
  m.x(v.x());
  m.y(v.y());
  return m;
}
inline Vec2 from_msg(const msg::Vector2& m) { return {m.x(), m.y()}; }

msg::AgentMode to_msg(AgentMode m);
/// "idle", "navigating", ... as the status enum says (fleet_ctl's and fleet_launch's words).
std::string mode_name(msg::AgentMode m);
/// A received command as the agents' real-time loop takes it.
CommandIn command_in(const msg::AgentCommand& c);
msg::Time now_msg();
double to_seconds(const msg::Time& t);

/// A TaskRequest's task (TASK_ADD): its id, stops, repeat, priority and agent, as sent
/// (the coordinator checks them).
Task task_from_msg(const msg::TaskRequest& m);
msg::TaskRequest task_to_msg(const Task& t);
msg::TaskState to_msg(TaskState s);
/// "queued", "active", "done", "cancelled" (TaskState's words).
std::string task_state_name(msg::TaskState s);

msg::World world_to_msg(const std::string& name, const WorldSpec& w, double dt);
/// Throws std::invalid_argument naming the problem (non-finite vertex, bad bounds).
WorldSpec world_from_msg(const msg::World& m);

}  // namespace fleet::dds
