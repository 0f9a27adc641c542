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
    : o_(std::move(options)), sim_({o_.start, Vec2::Zero()}, o_.max_accel, o_.max_speed, o_.dt), clock_(o_.dt, o_.target_wait) {
  connect();
}

void AgentNode::connect() {
  participant_ = std::make_unique<dds::FleetParticipant>(
      o_.domain, "fleet_agent_" + o_.id, o_.capacity,
      dds::Security{o_.security_dir, o_.identity.empty() ? dds::agent_identity(o_.id) : o_.identity, dds::Role::Agents,
                    {o_.id}});
  info_writer_ = participant_->info_writer();
  state_writer_ = participant_->state_writer();
  // Real time: the newest command wins, a lost one is not waited for (commands expire).
  if (!o_.lockstep) participant_->set_stream_delivery(dds::StreamDelivery::NewestWins);
  command_reader_ = participant_->command_reader_for(o_.id);
  world_reader_ = participant_->world_reader();
  msg::AgentInfo info;
  info.agent_id(o_.id);
  info.radius(o_.radius);
  info.max_accel(o_.max_accel);
  info.max_speed(o_.max_speed);
  info_writer_.write(info);
}

void AgentNode::rejoin(double stopped) {
  spdlog::warn("agent '{}': this process did not run for {:.2f} s (stopped or starved): leaving the domain and "
               "joining it again as a new participant, so that the daemon matches it afresh (docs/wire-protocol.md, "
               "\"Participant lease\")",
               o_.id, stopped);
  info_writer_ = {};  // the handles first: the participant deletes what they point to
  state_writer_ = {};
  command_reader_ = {};
  world_reader_ = {};
  participant_.reset();
  connect();
}

void AgentNode::publish_state(std::uint32_t command_lag) {
  StateOut st;  // lockstep and the last word: no plan to report
  st.tick = sim_.tick();
  st.state = sim_.state();
  st.command_lag = command_lag;
  st.term = sim_.term();
  publish(st);
  if (!o_.latency_out.empty()) {
    sent_at_[sim_.tick()] = wall_clock();
    while (sent_at_.size() > 256) sent_at_.erase(sent_at_.begin());
  }
}

void AgentNode::publish(const StateOut& st) {
  msg::AgentState m;
  m.agent_id(o_.id);
  m.position(dds::to_msg(st.state.position));
  m.velocity(dds::to_msg(st.state.velocity));
  m.stamp(dds::now_msg());
  m.tick(st.tick);
  m.command_lag(st.command_lag);
  m.plan_tick(st.plan.id);
  m.plan_anchor_tick(st.plan.anchor);
  m.plan_acceleration(dds::to_msg(st.plan.u));
  m.plan_last_tick(st.plan.last);
  m.heard_tick(st.heard_tick);
  m.heard_at_tick(st.heard_at);
  m.numbering(st.numbering);
  m.term(st.term);
  const double t0 = wall_clock();
  state_writer_.write(m);
  // A write is a copy into a transport; one that takes half a watchdog period held
  // up this loop, watchdog included. Seen while the daemon was stopped (SIGSTOP) in
  // mid-exchange over shared memory: the write returned only when it resumed.
  if (const double took = wall_clock() - t0; took > 0.5 * o_.watchdog)
    spdlog::warn("agent '{}': publishing the state of tick {} blocked for {:.2f} s", o_.id, st.tick, took);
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
    if (!sim_.admit_term(cmd.term())) continue;  // a replaced daemon's
    const Vec2 u = dds::from_msg(cmd.acceleration());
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
    if (braking_) spdlog::info("agent '{}': commands are back", o_.id);
    braking_ = false;
    last_command_ = now;
    if (auto it = sent_at_.find(cmd.state_tick()); it != sent_at_.end()) {
      latencies_.push_back({wall_clock() - it->second, cmd.state_wait()});
      sent_at_.erase(it);  // count each state once
    }
  }
}

void AgentNode::wait_for_coordinator(const std::atomic<bool>& stop) {
  const double t0 = wall_clock();
  while (!stop.load() && command_reader_.matched() == 0 && wall_clock() - t0 < 30.0)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
}

int AgentNode::run(const std::atomic<bool>& stop) {
  const int rc = o_.lockstep ? run_lockstep(stop) : run_realtime(stop);
  if (!o_.latency_out.empty() && !write_latency_log(o_.latency_out, latencies_))
    spdlog::error("agent '{}': cannot write {}", o_.id, o_.latency_out);
  return rc;
}

int AgentNode::run_realtime(const std::atomic<bool>& stop) {
  wait_for_coordinator(stop);
  // The walls, from the daemon's map: the robot's own safety layer keeps off them.
  msg::World world;
  const double t0 = wall_clock();
  while (!stop.load() && !world_reader_.take(world) && wall_clock() - t0 < 5.0) world_reader_.wait(0.1);
  if (!world.walls().empty() || !world.name().empty()) {
    try {
      walls_ = std::make_unique<WallMap>(dds::world_from_msg(world).enclosed_wall_map());
    } catch (const std::exception& e) {
      spdlog::warn("agent '{}': the daemon's map is unusable ({}); no wall check of its own", o_.id, e.what());
    }
  } else {
    spdlog::warn("agent '{}': no map from the daemon within 5 s; no wall check of its own", o_.id);
  }
  AgentLoopOptions lo;
  lo.dt = o_.dt;
  lo.watchdog = o_.watchdog;
  lo.target_wait = o_.target_wait;
  lo.record_latency = !o_.latency_out.empty();
  lo.walls = walls_.get();
  AgentLoop loop({{o_.id, {o_.start, Vec2::Zero()}, o_.max_accel, o_.max_speed, o_.radius}}, lo,
                 [](bool warning, const std::string& line) {
                   if (warning)
                     spdlog::warn("{}", line);
                   else
                     spdlog::info("{}", line);
                 });
  std::vector<StateOut> out;
  loop.start(wall_clock(), out);
  msg::AgentCommand cmd;
  while (!stop.load()) {
    for (const StateOut& st : out) publish(st);
    out.clear();
    // Sleep until a command arrives or the next step is due (and look at `stop` now
    // and then). Polling every 2 ms instead cost each agent process about half of its CPU.
    command_reader_.wait(std::clamp(loop.next_wake() - wall_clock(), 0.0, 0.1));
    const double now = wall_clock();
    if (const double stopped = stop_watcher_.take(); may_have_been_dropped(stopped)) rejoin(stopped);
    while (command_reader_.take(cmd)) {
      if (cmd.agent_id() != o_.id) {  // the content filter should have kept it away
        if (now - last_invalid_note_ > 1.0) {
          spdlog::warn("agent '{}': a command for '{}' reached it; ignored", o_.id, cmd.agent_id());
          last_invalid_note_ = now;
        }
        continue;
      }
      loop.receive(dds::command_in(cmd), now);
    }
    loop.step_due(now, out);
  }
  latencies_ = loop.latencies();
  return 0;
}

int AgentNode::run_lockstep(const std::atomic<bool>& stop) {
  wait_for_coordinator(stop);
  publish_state(kNoCommandLag);
  last_command_ = last_publish_ = wall_clock();
  clock_.start(last_command_);
  double last_slow_note = 0.0;
  while (!stop.load()) {
    // Sleep until a command arrives or the next thing to do: a repeat of an unanswered
    // state, the watchdog, or (braking) a step.
    double deadline = wall_clock() + 0.1;  // and look at `stop` now and then
    deadline = std::min(deadline, braking_ ? clock_.next() : last_publish_ + o_.republish);
    if (!braking_) deadline = std::min(deadline, last_command_ + o_.watchdog);
    command_reader_.wait(std::max(0.0, deadline - wall_clock()));
    double now = wall_clock();
    if (const double stopped = stop_watcher_.take(); may_have_been_dropped(stopped)) {
      rejoin(stopped);
      publish_state(0);  // the daemon waits for it: the new participant's first word
      last_publish_ = now;
    }
    take_commands(now);
    if (!braking_ && now - last_command_ > o_.watchdog) {
      // The world waits for the daemon; brake only when it is gone (its World writer's
      // liveliness lease ran out, or it left the domain), not when it is merely slow,
      // so the trajectory does not depend on the machine's load.
      if (world_reader_.writers_not_known_dead() == 0) {
        spdlog::warn("agent '{}': no command for {:.2f} s and the daemon is gone, braking to rest", o_.id,
                     now - last_command_);
        braking_ = true;
      } else if (now - last_slow_note > 5.0) {
        spdlog::info("agent '{}': no command for {:.2f} s; the daemon is alive, waiting", o_.id, now - last_command_);
        last_slow_note = now;
      }
    }
    if (!braking_) {
      if (now - last_publish_ > o_.republish) {  // the coordinator may not have heard us
        publish_state(0);
        last_publish_ = now;
      }
      clock_.start(now);
      continue;
    }
    // Braking to rest, one step per period (every step that fell due).
    const int due = clock_.take_due(now);
    for (int k = 0; k < due; ++k) {
      sim_.step_braking();
      publish_state(kNoCommandLag);
    }
    if (due > 0) last_publish_ = now;
  }
  return 0;
}

}  // namespace fleet
