#include "fleet/dds/convert.hpp"

#include <cmath>
#include <stdexcept>

namespace fleet::dds {

CommandIn command_in(const msg::AgentCommand& c) {
  CommandIn in;
  in.agent_id = c.agent_id();
  in.acceleration = from_msg(c.acceleration());
  in.tick = c.tick();
  in.state_tick = c.state_tick();
  in.valid_through = c.valid_through_tick();
  in.state_wait = c.state_wait();
  in.anchor = c.anchor_tick();
  in.expected = {from_msg(c.expected_position()), from_msg(c.expected_velocity())};
  in.numbering = c.numbering();
  in.term = c.term();
  return in;
}

Task task_from_msg(const msg::TaskRequest& m) {
  Task t;
  t.id = m.task_id();
  for (const msg::TaskStop& s : m.stops()) t.stops.push_back({from_msg(s.position()), s.dwell()});
  t.repeat = m.repeat();
  t.priority = m.priority();
  t.agent = m.agent_id();
  return t;
}

msg::TaskRequest task_to_msg(const Task& t) {
  msg::TaskRequest m;
  m.action(msg::TASK_ADD);
  m.task_id(t.id);
  for (const TaskStop& s : t.stops) {
    msg::TaskStop stop;
    stop.position(to_msg(s.position));
    stop.dwell(s.dwell_s);
    m.stops().push_back(stop);
  }
  m.repeat(t.repeat);
  m.priority(t.priority);
  m.agent_id(t.agent);
  return m;
}

msg::TaskState to_msg(TaskState s) {
  switch (s) {
    case TaskState::Queued: return msg::TASK_QUEUED;
    case TaskState::Active: return msg::TASK_ACTIVE;
    case TaskState::Done: return msg::TASK_DONE;
    case TaskState::Cancelled: return msg::TASK_CANCELLED;
  }
  return msg::TASK_CANCELLED;
}

std::string task_state_name(msg::TaskState s) {
  switch (s) {
    case msg::TASK_QUEUED: return "queued";
    case msg::TASK_ACTIVE: return "active";
    case msg::TASK_DONE: return "done";
    case msg::TASK_CANCELLED: return "cancelled";
  }
  return "unknown";
}

msg::AgentMode to_msg(AgentMode m) {
  switch (m) {
    case AgentMode::Idle: return msg::MODE_IDLE;
    case AgentMode::Navigating: return msg::MODE_NAVIGATING;
    case AgentMode::Perturbing: return msg::MODE_PERTURBING;
    case AgentMode::Arrived: return msg::MODE_ARRIVED;
    case AgentMode::Braking: return msg::MODE_BRAKING;
  }
  return msg::MODE_IDLE;
}

std::string mode_name(msg::AgentMode m) {
  switch (m) {
    case msg::MODE_IDLE: return "idle";
    case msg::MODE_NAVIGATING: return "navigating";
    case msg::MODE_PERTURBING: return "perturbing";
    case msg::MODE_ARRIVED: return "arrived";
    case msg::MODE_BRAKING: return "braking";
    case msg::MODE_STALE: return "stale";
    case msg::MODE_REJECTED: return "rejected";
  }
  return "mode " + std::to_string(static_cast<int>(m));  // a newer daemon's mode
}

msg::Time now_msg() {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                      std::chrono::system_clock::now().time_since_epoch())
                      .count();
  msg::Time t;
  t.sec(static_cast<int32_t>(ns / 1000000000));
  t.nanosec(static_cast<uint32_t>(ns % 1000000000));
  return t;
}

double to_seconds(const msg::Time& t) { return t.sec() + 1e-9 * t.nanosec(); }

msg::World world_to_msg(const std::string& name, const WorldSpec& w, double dt) {
  msg::World m;
  m.name(name);
  m.bounds_min(to_msg(w.bounds.min));
  m.bounds_max(to_msg(w.bounds.max));
  m.control_period(dt);
  for (const WallSpec& wall : w.walls) {
    msg::Wall mw;
    for (const Vec2& v : wall.shape.vertices()) mw.vertices().push_back(to_msg(v));
    m.walls().push_back(mw);
  }
  return m;
}

WorldSpec world_from_msg(const msg::World& m) {
  WorldSpec w;
  w.bounds = {from_msg(m.bounds_min()), from_msg(m.bounds_max())};
  if (!is_finite(w.bounds.min) || !is_finite(w.bounds.max) || !(w.bounds.min.x() < w.bounds.max.x()) ||
      !(w.bounds.min.y() < w.bounds.max.y()))
    throw std::invalid_argument("world bounds are not a finite, non-empty box");
  for (std::size_t k = 0; k < m.walls().size(); ++k) {
    std::vector<Vec2> v;
    for (const auto& p : m.walls()[k].vertices()) {
      if (!is_finite(from_msg(p))) throw std::invalid_argument("wall " + std::to_string(k) + " has a non-finite vertex");
      v.push_back(from_msg(p));
    }
    // Checked as stored (counter-clockwise): is_simple's rounding can tell a nearly
    // degenerate polygon apart from its reverse, and the daemon re-sends what it stores
    // (found by tests/fuzz/fuzz_wire.cpp; tests/fuzz/regressions/wire/).
    // Its area must be positive as stored, too: a nearly flat wall's rounded area can be
    // negative both ways round, and it would flip orientation on every round trip.
    Polygon shape(std::move(v));
    if (!is_simple(shape.vertices()) || !(signed_area2(shape.vertices()) > 0.0))
      throw std::invalid_argument("wall " + std::to_string(k) + " is not a simple polygon with non-zero area");
    w.walls.push_back({"walls[" + std::to_string(k) + "]", std::move(shape)});
  }
  return w;
}

}  // namespace fleet::dds
