#include "agent_node.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <thread>

#include "fleet/dds/convert.hpp"

namespace fleet {

namespace {
double wall_clock() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

AgentNode::AgentNode(AgentNodeOptions options)
    : o_(std::move(options)), participant_(o_.domain, "fleet_agent_" + o_.id, o_.capacity) {
  info_writer_ = participant_.info_writer();
  state_writer_ = participant_.state_writer();
  command_reader_ = participant_.command_reader_for(o_.id);
  world_reader_ = participant_.world_reader();
  state_.position = o_.start;
  msg::AgentInfo info;
  info.agent_id(o_.id);
  info.radius(o_.radius);
  info.max_accel(o_.max_accel);
  info.max_speed(o_.max_speed);
  info_writer_.write(info);
}

void AgentNode::publish_state() {
  msg::AgentState m;
  m.agent_id(o_.id);
  m.position(dds::to_msg(state_.position));
  m.velocity(dds::to_msg(state_.velocity));
  m.stamp(dds::now_msg());
  m.tick(tick_);
  state_writer_.write(m);
  if (!o_.latency_out.empty()) {
    sent_at_[tick_] = wall_clock();
    while (sent_at_.size() > 256) sent_at_.erase(sent_at_.begin());
  }
}

void AgentNode::apply(const Vec2& u) {
  state_ = integrate(state_, u, o_.dt);
  ++tick_;
  publish_state();
}

int AgentNode::run(const std::atomic<bool>& stop) {
  // Speak only once a coordinator can answer: a state the daemon sees before our
  // command reader has matched would get its command lost (commands are volatile).
  const double t0 = wall_clock();
  while (!stop.load() && command_reader_.matched() == 0 && wall_clock() - t0 < 30.0)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  publish_state();
  double last_command = wall_clock(), last_publish = last_command, next_step = last_command + o_.dt;
  double last_slow_note = 0.0;
  Vec2 latest_u = Vec2::Zero();
  msg::AgentCommand cmd;
  while (!stop.load()) {
    // Sleep until a command arrives or the next thing to do: a step (real time,
    // or braking), a repeat of an unanswered lockstep state, the watchdog. Polling
    // every 2 ms instead cost each agent process about half of its CPU.
    double deadline = wall_clock() + 0.1;  // and look at `stop` now and then
    deadline = std::min(deadline, (!o_.lockstep || braking_) ? next_step : last_publish + o_.republish);
    if (!braking_) deadline = std::min(deadline, last_command + o_.watchdog);
    command_reader_.wait(std::max(0.0, deadline - wall_clock()));
    const double now = wall_clock();
    while (command_reader_.take(cmd)) {
      const Vec2 u = dds::from_msg(cmd.acceleration());
      if (!is_finite(u) || u.norm() > o_.max_accel * (1.0 + 1e-6)) {
        spdlog::warn("agent '{}': command of tick {} ignored (non-finite or beyond alpha)", o_.id, cmd.tick());
        continue;
      }
      if (braking_) spdlog::info("agent '{}': commands are back", o_.id);
      braking_ = false;
      last_command = now;
      if (auto it = sent_at_.find(cmd.state_tick()); it != sent_at_.end()) {
        latencies_.push_back(wall_clock() - it->second);
        sent_at_.erase(it);  // count each state once
      }
      latest_u = u;
      if (o_.lockstep && cmd.tick() >= tick_) {
        tick_ = cmd.tick();  // a restarted coordinator may be ahead of us
        apply(u);
        last_publish = now;
      }
    }
    if (!braking_ && now - last_command > o_.watchdog) {
      // Real time: the world moves on, so no command means brake. Lockstep: the
      // world waits for the daemon; brake only when it is gone (its World writer's
      // liveliness lease ran out, or it left the domain), not when it is merely
      // slow, so the trajectory does not depend on the machine's load.
      if (!o_.lockstep || world_reader_.alive_writers() == 0) {
        spdlog::warn("agent '{}': no command for {:.2f} s{}, braking to rest", o_.id, now - last_command,
                     o_.lockstep ? " and the daemon is gone" : "");
        braking_ = true;
      } else if (now - last_slow_note > 5.0) {
        spdlog::info("agent '{}': no command for {:.2f} s; the daemon is alive, waiting", o_.id, now - last_command);
        last_slow_note = now;
      }
    }
    if (o_.lockstep && !braking_) {
      if (now - last_publish > o_.republish) {  // the coordinator may not have heard us
        publish_state();
        last_publish = now;
      }
      next_step = now + o_.dt;
      continue;
    }
    if (now < next_step) continue;
    next_step += o_.dt;
    if (now > next_step + o_.dt) next_step = now + o_.dt;
    apply(braking_ ? braking_acceleration(state_.velocity, o_.max_accel, o_.dt) : latest_u);
  }
  if (!o_.latency_out.empty()) {
    std::ofstream out(o_.latency_out);
    for (double l : latencies_) out << l << "\n";
  }
  return 0;
}

}  // namespace fleet
