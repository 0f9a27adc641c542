#include "agent_node.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <thread>

#include "fleet/dds/convert.hpp"

namespace fleet {

namespace {
double wall_clock() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

AgentNode::AgentNode(AgentNodeOptions options)
    : o_(std::move(options)),
      participant_(o_.domain, "fleet_agent_" + o_.id, o_.capacity,
                   dds::Security{o_.security_dir, o_.identity.empty() ? dds::agent_identity(o_.id) : o_.identity,
                                 dds::Role::Agents, {o_.id}}),
      sim_({o_.start, Vec2::Zero()}, o_.max_accel, o_.max_speed, o_.dt),
      clock_(o_.dt, o_.target_wait) {
  info_writer_ = participant_.info_writer();
  state_writer_ = participant_.state_writer();
  // Real time: the newest command wins, a lost one is not waited for (commands expire).
  if (!o_.lockstep) participant_.set_stream_delivery(dds::StreamDelivery::NewestWins);
  command_reader_ = participant_.command_reader_for(o_.id);
  world_reader_ = participant_.world_reader();
  msg::AgentInfo info;
  info.agent_id(o_.id);
  info.radius(o_.radius);
  info.max_accel(o_.max_accel);
  info.max_speed(o_.max_speed);
  info_writer_.write(info);
}

void AgentNode::publish_state(std::uint32_t command_lag) {
  msg::AgentState m;
  m.agent_id(o_.id);
  m.position(dds::to_msg(sim_.state().position));
  m.velocity(dds::to_msg(sim_.state().velocity));
  m.stamp(dds::now_msg());
  m.tick(sim_.tick());
  m.command_lag(command_lag);
  const double t0 = wall_clock();
  state_writer_.write(m);
  // A write is a copy into a transport; one that takes half a watchdog period held
  // up this loop, watchdog included. Seen while the daemon was stopped (SIGSTOP) in
  // mid-exchange over shared memory: the write returned only when it resumed.
  if (const double took = wall_clock() - t0; took > 0.5 * o_.watchdog)
    spdlog::warn("agent '{}': publishing the state of tick {} blocked for {:.2f} s", o_.id, sim_.tick(), took);
  if (!o_.latency_out.empty()) {
    sent_at_[sim_.tick()] = wall_clock();
    while (sent_at_.size() > 256) sent_at_.erase(sent_at_.begin());
  }
}

void AgentNode::take_commands(double now) {
  msg::AgentCommand cmd;
  while (command_reader_.take(cmd)) {
    if (cmd.agent_id() != o_.id) {  // the content filter should have kept it away
      if (now - last_invalid_note_ > 1.0) {
        spdlog::warn("agent '{}': a command for '{}' reached it; ignored", o_.id, cmd.agent_id());
        last_invalid_note_ = now;
      }
      continue;
    }
    const Vec2 u = dds::from_msg(cmd.acceleration());
    if (o_.lockstep) {
      // The command of this very step; a restarted coordinator may be ahead of us.
      if (!is_finite(u) || u.norm() > o_.max_accel * (1.0 + 1e-6) || cmd.tick() < sim_.tick()) {
        if (cmd.tick() >= sim_.tick())
          spdlog::warn("agent '{}': command of tick {} ignored (non-finite or beyond alpha)", o_.id, cmd.tick());
        continue;
      }
      sim_.set_tick(cmd.tick());
      sim_.step_with(u);
      publish_state(0);
      last_publish_ = now;
    } else {
      const auto receipt = sim_.receive(u, cmd.state_tick(), cmd.valid_through_tick());
      if (receipt == SimulatedAgent::Receipt::Invalid) {
        if (now - last_invalid_note_ > 1.0) {
          spdlog::warn("agent '{}': command for state {} (valid through {}) ignored: non-finite, beyond alpha "
                       "or for a state not yet sent", o_.id, cmd.state_tick(), cmd.valid_through_tick());
          last_invalid_note_ = now;
        }
        continue;
      }
      // The wait of the state just sent tells where the coordinator's tick is: move
      // the next sample now, before it is due.
      if (cmd.state_tick() == sim_.tick()) clock_.correct(cmd.state_wait(), cmd.tick() == cmd.state_tick());
      sim_.answered(cmd.state_tick(), cmd.tick());
    }
    if (braking_) spdlog::info("agent '{}': commands are back", o_.id);
    braking_ = false;
    last_command_ = now;
    if (auto it = sent_at_.find(cmd.state_tick()); it != sent_at_.end()) {
      latencies_.push_back({wall_clock() - it->second, cmd.state_wait()});
      sent_at_.erase(it);  // count each state once
    }
  }
}

int AgentNode::run(const std::atomic<bool>& stop) {
  // Speak only once a coordinator can answer: a state the daemon sees before our
  // command reader has matched would get its command lost (commands are volatile).
  const double t0 = wall_clock();
  while (!stop.load() && command_reader_.matched() == 0 && wall_clock() - t0 < 30.0)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  publish_state(kNoCommandLag);
  last_command_ = last_publish_ = wall_clock();
  clock_.start(last_command_);
  double last_slow_note = 0.0;
  while (!stop.load()) {
    // Sleep until a command arrives or the next thing to do: a step (real time,
    // or braking), a repeat of an unanswered lockstep state, the watchdog. Polling
    // every 2 ms instead cost each agent process about half of its CPU.
    double deadline = wall_clock() + 0.1;  // and look at `stop` now and then
    deadline = std::min(deadline, (!o_.lockstep || braking_) ? clock_.next() : last_publish_ + o_.republish);
    if (!braking_) deadline = std::min(deadline, last_command_ + o_.watchdog);
    command_reader_.wait(std::max(0.0, deadline - wall_clock()));
    double now = wall_clock();
    take_commands(now);
    if (!braking_ && now - last_command_ > o_.watchdog) {
      // Real time: the world moves on, so no command means brake. Lockstep: the
      // world waits for the daemon; brake only when it is gone (its World writer's
      // liveliness lease ran out, or it left the domain), not when it is merely
      // slow, so the trajectory does not depend on the machine's load.
      if (!o_.lockstep || world_reader_.writers_not_known_dead() == 0) {
        spdlog::warn("agent '{}': no command for {:.2f} s{}, braking to rest", o_.id, now - last_command_,
                     o_.lockstep ? " and the daemon is gone" : "");
        braking_ = true;
      } else if (now - last_slow_note > 5.0) {
        spdlog::info("agent '{}': no command for {:.2f} s; the daemon is alive, waiting", o_.id, now - last_command_);
        last_slow_note = now;
      }
    }
    if (o_.lockstep && !braking_) {
      if (now - last_publish_ > o_.republish) {  // the coordinator may not have heard us
        publish_state(0);
        last_publish_ = now;
      }
      clock_.start(now);
      continue;
    }
    // Every step that fell due (a late process catches up: its robot did not stop),
    // each with the held command if it may drive that step, else braking.
    const int due = clock_.take_due(now);
    if (due == 0) continue;
    for (int k = 0; k < due; ++k) {
      std::uint32_t lag = kNoCommandLag;
      if (braking_) {
        sim_.step_braking();
      } else {
        lag = sim_.step();
      }
      publish_state(lag);
    }
    last_publish_ = now;
  }
  if (!o_.latency_out.empty() && !write_latency_log(o_.latency_out, latencies_))
    spdlog::error("agent '{}': cannot write {}", o_.id, o_.latency_out);
  return 0;
}

}  // namespace fleet
