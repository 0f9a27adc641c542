#include "fleet/realtime/agent_loop.hpp"

#include <algorithm>
#include <sstream>

namespace fleet {

AgentLoop::AgentLoop(std::vector<AgentSetup> robots, AgentLoopOptions options, Log log)
    : o_(options), log_(std::move(log)), clock_(options.dt, options.target_wait), target_(options.target_wait) {
  for (AgentSetup& r : robots) {
    index_[r.id] = robots_.size();
    SimulatedAgent agent(r.start, r.max_accel, r.max_speed, o_.dt);
    agent.set_tick(r.tick);
    if (r.aligned) agent.set_aligned();
    agent.set_walls(o_.walls, r.radius);
    robots_.push_back({r.id, agent, 0.0, false, 0, {}});
  }
}

std::uint64_t AgentLoop::refused_plans() const {
  std::uint64_t n = 0;
  for (const Robot& r : robots_) n += r.agent.refused();
  return n;
}

void AgentLoop::publish(std::size_t i, std::uint32_t lag, double now, std::vector<StateOut>& out) {
  Robot& r = robots_[i];
  out.push_back({i, r.agent.tick(), r.agent.state(), lag, r.agent.plan(), r.agent.heard_tick(), r.agent.heard_at(),
                 r.agent.numbering(), r.agent.term()});
  if (!o_.record_latency) return;
  r.sent.emplace_back(r.agent.tick(), now);
  if (r.sent.size() > 8) r.sent.pop_front();
}

void AgentLoop::start(double now, std::vector<StateOut>& out) {
  for (std::size_t i = 0; i < robots_.size(); ++i) {
    robots_[i].last_command = now;
    publish(i, kNoCommandLag, now, out);  // tick 0: where it starts
  }
  clock_.start(now);
}

void AgentLoop::receive(const CommandIn& c, double now) {
  auto it = index_.find(c.agent_id);
  if (it == index_.end()) return;
  Robot& r = robots_[it->second];
  const std::uint64_t newest = r.agent.tick();  // the state it published last
  const PlanCommand plan{{c.tick, c.anchor, c.acceleration, c.valid_through}, c.expected, c.state_tick, c.state_wait,
                         c.numbering, c.term};
  const SimulatedAgent::Receipt receipt = r.agent.receive(plan);
  if (receipt == SimulatedAgent::Receipt::Fenced) {
    ++fenced_;
    if (log_ && now - last_fenced_note_ > 1.0) {
      std::ostringstream os;
      os << "agent '" << r.id << "': command of tick " << c.tick << " from a daemon of term " << c.term
         << " ignored: it has taken commands of term " << r.agent.term() << " (a daemon that was replaced)";
      log_(true, os.str());
      last_fenced_note_ = now;
    }
    return;
  }
  if (receipt == SimulatedAgent::Receipt::Invalid) {
    ++invalid_;
    if (log_ && now - last_invalid_note_ > 1.0) {
      std::ostringstream os;
      os << "agent '" << r.id << "': command for state " << c.state_tick << " (valid through " << c.valid_through
         << ") ignored: non-finite, beyond alpha or for a state not yet sent";
      log_(true, os.str());
      last_invalid_note_ = now;
    }
    return;
  }
  if (r.gone && log_ && robots_.size() == 1) log_(false, "agent '" + r.id + "': commands are back");
  r.gone = false;
  r.last_command = now;
  if (c.state_tick == newest && c.state_wait < shortest_wait_) {
    // The wait of the newest state tells where the coordinator's tick is: move the next
    // sample now, before it is due, by the least waited state (the robot closest to
    // missing its tick).
    shortest_wait_ = c.state_wait;
    clock_.correct(c.state_wait, c.tick == c.state_tick);
  }
  missed_ |= c.tick > c.state_tick;  // answered a tick late
  if (!o_.record_latency) return;
  for (const auto& [tick, at] : r.sent)
    if (tick == c.state_tick && tick >= r.answered) {
      latencies_.push_back({now - at, c.state_wait});
      r.answered = tick + 1;  // each state once
    }
}

void AgentLoop::step_due(double now, std::vector<StateOut>& out) {
  // Every step that fell due (a late process catches up: its robots did not stop).
  const int due = clock_.take_due(now);
  if (due == 0) return;
  shortest_wait_ = 1e9;
  std::size_t braking = 0;
  for (int k = 0; k < due; ++k) {
    braking = 0;
    for (std::size_t i = 0; i < robots_.size(); ++i) {
      Robot& r = robots_[i];
      if (!r.gone && now - r.last_command > o_.watchdog) {
        r.gone = true;
        if (log_ && robots_.size() == 1) {
          std::ostringstream os;
          os.precision(3);
          os << "agent '" << r.id << "': no command for " << now - r.last_command
             << " s; its plan brakes it to rest";
          log_(true, os.str());
        }
      }
      braking += r.gone;
      publish(i, r.agent.step(), now, out);
    }
  }
  if (o_.adaptive_target) {
    target_ = missed_ ? std::min(target_ + 0.001, 0.25 * o_.dt) : std::max(o_.target_wait, target_ - 0.0001);
    clock_.set_target(target_);
  }
  missed_ = false;
  if (braking != braking_ && log_ && robots_.size() > 1) {
    std::ostringstream os;
    os << braking << " of " << robots_.size() << " agents without a command for " << o_.watchdog
       << " s; their plans brake them to rest";
    log_(braking > braking_, os.str());
  }
  braking_ = braking;
}

}  // namespace fleet
