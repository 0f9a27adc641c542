#include "coordinator_node.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <sstream>
#include <thread>

#include "FleetMsgsPubSubTypes.h"
#include "fleet/dds/convert.hpp"
#include "fleet/realtime/possible_travel.hpp"

namespace fleet {

namespace {
double wall_clock() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
std::string fmt_point(const Vec2& p) {
  std::ostringstream os;
  os << "(" << p.x() << ", " << p.y() << ")";
  return os.str();
}
using GuidPrefix = eprosima::fastrtps::rtps::GuidPrefix_t;
/// Real time: periods of travel always in every barrier radius: a command answers a
/// state up to a period old (the agents' phase locks keep it a few ms old). The rest
/// of the measured delay is added where the state leaves room (BarrierAgent::delay).
constexpr double kBaseDelaySteps = 1.0;
/// Ticks beyond this are refused: 2^40 periods of 50 ms are 1700 years (a tick of
/// 2^64 - 1 used to pass the jump check and end a lockstep daemon's run).
constexpr std::uint64_t kMaxPlausibleTick = 1ULL << 40;
/// An unchanged status is sent again after this many ticks.
constexpr std::uint64_t kStatusRefreshTicks = 20;
}  // namespace

struct CoordinatorNode::Slot {
  bool connected = false;      ///< has announced itself (or was expected and sent a state)
  bool have_state = false;
  bool stale = true;
  bool rejected = false;       ///< the agent itself is rejected (bad announcement)
  AgentState state;
  std::uint64_t tick = 0;
  double last_seen = 0.0;      ///< wall-clock s of the last accepted state
  GuidPrefix owner;            ///< participant that owns this id
  bool has_owner = false;
  std::string reason;          ///< shown on the status topic
  double received_at = 0.0;    ///< wall-clock s the current state arrived
  bool commanded = false;      ///< a command was sent (its lag reports count from then)
  CommandValidity validity;    ///< real time: steps a command may drive, and the margin
  double last_refusal_log = -1e9;  ///< wall-clock s of the last refused-state log line
  bool unheard = false;        ///< real time: its newest state is older than any command could
                               ///< drive; an obstacle where it can be (hold_if_unheard)
  msg::AgentStatus last_status;  ///< the last one published
  bool status_sent = false;
  dds::Writer<msg::AgentCommand> commands;  ///< its commands' writer (its own when secured)
  bool rejoining = false;  ///< lockstep: back from stale with a state older than the next tick;
                           ///< commanded at that tick (it jumps to it), not waited for
};

CoordinatorNode::CoordinatorNode(const Scenario& scenario, DaemonOptions options)
    : scenario_(scenario),
      options_(options),
      controller_(scenario.world, scenario.controller, [&] {
        // Real time: one period of travel is always in the radius; measured delay
        // beyond it is added where the state leaves room (BarrierAgent::delay).
        FleetControllerOptions c = options.controller;
        if (!options.lockstep) c.barrier_margin_ticks = kBaseDelaySteps;
        return c;
      }()),
      gate_(static_cast<std::size_t>(options.capacity)),
      participant_(options.domain, "fleet_daemon", options.capacity, [&] {
        dds::Security s = options.security;
        s.role = dds::Role::Daemon;
        return s;
      }()),
      schedule_(scenario.controller.dt, options.lockstep ? 0.0 : options.early_window) {
  if (scenario_.agents.size() > gate_.capacity())
    throw std::runtime_error("the scenario has " + std::to_string(scenario_.agents.size()) +
                             " agents, more than --capacity " + std::to_string(options.capacity));
  // The scenario's agents hold their slots from the start: an id outside the
  // scenario can take only what is left.
  for (const AgentSpec& a : scenario_.agents) gate_.admit(a.id);
  world_writer_ = participant_.world_writer();
  // Secured, each agent's commands have a writer of their own in its partition.
  if (!participant_.secured()) command_writer_ = participant_.command_writer();
  status_writer_ = participant_.status_writer();
  diagnostics_writer_ = participant_.diagnostics_writer();
  info_reader_ = participant_.info_reader(gate_, dds::GateMode::AdmitNew);
  // Real time plans on the newest state of each agent: a lost one is not waited for.
  if (!options_.lockstep) participant_.set_stream_delivery(dds::StreamDelivery::NewestWins);
  // Secured, each agent's states have a reader of their own (agent_state_reader).
  if (!participant_.secured()) state_reader_ = participant_.state_reader(gate_);
  goal_reader_ = participant_.goal_reader(gate_);
  for (const AgentSpec& a : scenario_.agents) {
    std::string error;
    const std::size_t i = controller_.add_agent(a, true, &error);
    if (!error.empty()) spdlog::error("agent '{}': {}", a.id, error);
    index_[a.id] = i;
    Slot s;
    s.state = {a.start, Vec2::Zero()};
    s.validity = CommandValidity(options_.validity);
    s.commands = participant_.command_writer_for(a.id, command_writer_);
    slots_.push_back(s);
    listen_to_states_of(a.id);
    controller_.set_obstacle(i, true, /*plan_around=*/false);  // until it shows up
  }
  if (options_.ros2_names)
    ros2_ = std::make_unique<dds::Ros2Mirror>(participant_, static_cast<int>(std::max<std::size_t>(scenario_.agents.size(), 16)));
  const msg::World world = dds::world_to_msg(scenario_.name, scenario_.world, scenario_.controller.dt);
  world_writer_.write(world);
  mirror(world);
  spdlog::info("daemon up: domain {}, world '{}' ({} walls), {} expected agents, capacity {}, {} mode, controller {}",
               options_.domain, scenario_.name, scenario_.world.walls.size(), scenario_.agents.size(),
               options_.capacity, options_.lockstep ? "lockstep" : "real-time",
               to_string(options_.controller.controller));
  if (options_.web.enabled()) web_ = std::make_unique<DaemonWebView>(scenario_, options_.web);
}

CoordinatorNode::~CoordinatorNode() = default;

bool CoordinatorNode::rejection_slot_free() {
  // Rejections of ids without a slot (unknown, or the fleet is full) hold status
  // instances beyond the served agents' (kRejectedStatusSlots of them), so a
  // late operator still sees the recent ones. When they are all taken, the
  // oldest is unregistered: the writer forgets it once every reader has it.
  auto forgotten = [&](const Rejection& r) {
    return index_.count(r.status.agent_id()) > 0 ||  // served by now: its status is a served agent's
           (r.unregistered && !status_writer_.holds_instance(r.status));
  };
  rejections_.erase(std::remove_if(rejections_.begin(), rejections_.end(), forgotten), rejections_.end());
  const auto slots = static_cast<std::size_t>(dds::kRejectedStatusSlots);
  if (rejections_.size() < slots) return true;
  for (Rejection& r : rejections_) {
    if (r.unregistered) continue;
    status_writer_.unregister(r.status);
    r.unregistered = true;
    break;
  }
  rejections_.erase(std::remove_if(rejections_.begin(), rejections_.end(), forgotten), rejections_.end());
  return rejections_.size() < slots;
}

void CoordinatorNode::reject_unknown(const std::string& id, const std::string& reason) {
  if (id.empty() || id.size() > dds::kMaxAgentIdLength) {  // no status: it cannot be keyed
    spdlog::warn("agent id of {} bytes rejected: {}", id.size(), reason);
    return;
  }
  if (rejected_unknown_[id] == reason) return;  // say it once
  if (rejected_unknown_.size() > 4096) rejected_unknown_.clear();  // bounded memory; may repeat itself
  rejected_unknown_[id] = reason;
  spdlog::warn("agent '{}' rejected: {}", id, reason);
  msg::AgentStatus st;
  st.agent_id(id);
  st.mode(msg::MODE_REJECTED);
  st.reason(reason);
  if (!rejection_slot_free()) {
    if (rejections_unpublished_++ % 100 == 0)
      spdlog::warn("{} rejections logged but not published: {} rejection statuses are still being delivered",
                   rejections_unpublished_, rejections_.size());
    return;
  }
  if (status_writer_.write(st)) rejections_.push_back({st, false});
  mirror(st);
}

void CoordinatorNode::report_refused() {
  for (dds::IdGate::Refused& r : gate_.take_refused()) {
    if (r.why == dds::IdGate::Refusal::Invalid) {
      reject_unknown(r.id, "agent id must be 1-" + std::to_string(dds::kMaxAgentIdLength) + " characters");
    } else if (r.why == dds::IdGate::Refusal::Full) {
      reject_unknown(r.id, "fleet at capacity: " + std::to_string(gate_.capacity()) +
                               " agents already served (fleet_daemon --capacity " +
                               std::to_string(options_.capacity) + "); announcement ignored");
    } else if (r.topic == dds::topic_name(dds::TopicId::GoalRequest)) {
      // Quote the request id, as for the requests of known agents.
      msg::GoalRequest g;
      eprosima::fastrtps::rtps::SerializedPayload_t p(static_cast<uint32_t>(r.payload.size()));
      std::copy(r.payload.begin(), r.payload.end(), p.data);
      p.length = static_cast<uint32_t>(r.payload.size());
      const bool ok = msg::GoalRequestPubSubType().deserialize(&p, &g);
      reject_unknown(r.id, "goal request " + (ok ? std::to_string(g.request_id()) + " " : std::string()) +
                               "rejected: unknown agent id");
    } else {
      reject_unknown(r.id, "unknown agent id: publish AgentInfo first");
    }
  }
}

void CoordinatorNode::refuse_impostor(const std::string& id, const char* what) {
  const std::string why = std::string(what) + " for '" + id + "' rejected: its writer is not in the partition " +
                          dds::agent_partition(id) + " that only that agent's certificate is granted";
  auto it = index_.find(id);
  if (it == index_.end()) return reject_unknown(id, why);
  refuse(slots_[it->second], id, why, wall_clock());
}

void CoordinatorNode::refuse(Slot& s, const std::string& id, const std::string& why, double wall_now) {
  s.reason = why;
  if (wall_now - s.last_refusal_log >= 1.0) {  // a stream of them is one line a second
    spdlog::warn("agent '{}': {}", id, why);
    s.last_refusal_log = wall_now;
  }
}

void CoordinatorNode::handle_info(const msg::AgentInfo& m, const eprosima::fastdds::dds::SampleInfo& info) {
  const std::string& id = m.agent_id();
  const GuidPrefix who = info.sample_identity.writer_guid().guidPrefix;
  if (id.empty() || id.size() > dds::kMaxAgentIdLength)
    return reject_unknown(id, "agent id must be 1-" + std::to_string(dds::kMaxAgentIdLength) + " characters");
  switch (participant_.origin_of(info, id)) {
    case dds::Origin::Granted: break;
    case dds::Origin::Refused: return refuse_impostor(id, "announcement");
    case dds::Origin::Unknown:  // its writer's discovery is still on its way: try again
      if (unverified_infos_.size() < 4096) unverified_infos_.push_back({m, info, wall_clock()});
      return;
  }
  if (!(std::isfinite(m.radius()) && m.radius() > 0 && std::isfinite(m.max_accel()) && m.max_accel() > 0 &&
        std::isfinite(m.max_speed()) && m.max_speed() > 0))
    return reject_unknown(id, "radius, max_accel and max_speed must be finite and > 0");
  auto it = index_.find(id);
  if (it != index_.end()) {
    Slot& s = slots_[it->second];
    if (s.has_owner && s.owner != who && !s.stale) {
      spdlog::warn("agent '{}': a second process announced the same id; ignoring it", id);
      s.reason = "duplicate agent id: a second process announced '" + id + "' and is ignored";
      return;
    }
    s.owner = who;
    s.has_owner = true;
    s.connected = true;
    return;
  }
  // A new agent holds its slot (the gate admitted it) but enters the world only
  // with its first state: until then its position is unknown, and an obstacle
  // at a made-up place would push the others around.
  AgentSpec spec;
  spec.id = id;
  spec.radius = m.radius();
  spec.max_accel = m.max_accel();
  spec.max_speed = m.max_speed();
  const bool first = pending_joins_.count(id) == 0;
  pending_joins_[id] = {spec, who};
  if (!first) return;
  listen_to_states_of(id);
  spdlog::info("agent '{}' announced (radius {} m, alpha {} m/s^2, v_max {} m/s); it joins with its first state", id,
               spec.radius, spec.max_accel, spec.max_speed);
  msg::AgentStatus st;
  st.agent_id(id);
  st.mode(msg::MODE_IDLE);
  st.reason("announced: joins the fleet with its first state");
  status_writer_.write(st);
  mirror(st);
}

std::size_t CoordinatorNode::join(const std::string& id, const Vec2& at, double wall_now) {
  auto pj = pending_joins_.find(id);
  AgentSpec spec = pj->second.spec;
  spec.start = at;
  spec.goal = at;
  const std::size_t i = controller_.add_agent(spec, false, nullptr);
  index_[id] = i;
  Slot s;
  s.validity = CommandValidity(options_.validity);
  s.connected = true;
  s.owner = pj->second.owner;
  s.has_owner = true;
  s.last_seen = wall_now;
  s.state = {at, Vec2::Zero()};
  s.reason = "joined at " + fmt_point(at);
  s.commands = participant_.command_writer_for(id, command_writer_);
  slots_.push_back(s);
  controller_.set_obstacle(i, true, /*plan_around=*/false);  // until the state is accepted
  pending_joins_.erase(pj);
  spdlog::info("agent '{}' joined at {}", id, fmt_point(at));
  return i;
}

std::string CoordinatorNode::implausible(const Slot& s, const AgentSpec& spec, const msg::AgentState& m,
                                         const Vec2& p, const Vec2& v, double wall_now) const {
  std::ostringstream os;
  const Aabb& world = scenario_.world.bounds;
  if (p.x() < world.min.x() || p.y() < world.min.y() || p.x() > world.max.x() || p.y() > world.max.y()) {
    os << "position " << fmt_point(p) << " is outside the world";
    return os.str();
  }
  // An agent keeps its own speed limit; a little over it is rounding.
  if (v.norm() > spec.max_speed * 1.05 + 1e-6) {
    os << "speed " << v.norm() << " m/s is above the agent's limit " << spec.max_speed << " m/s";
    return os.str();
  }
  if (m.tick() > kMaxPlausibleTick) {
    os << "tick " << m.tick() << " is implausible (above " << kMaxPlausibleTick << ")";
    return os.str();
  }
  const double dt = scenario_.controller.dt;
  if (!s.have_state) {
    // A scenario agent starts at its start; one that has driven for `tick` periods
    // (a restarted daemon finds it on its way) is at most that far from it. (A joiner's
    // start is where this very state put it.)
    const double t = static_cast<double>(m.tick()) * dt;
    const double reach = spec.max_speed * t + options_.jump_margin;
    const double away = (p - spec.start).norm();
    if (away > reach) {
      os << "first state at " << fmt_point(p) << " is " << away << " m from the scenario's start "
         << fmt_point(spec.start) << ", farther than it can drive by tick " << m.tick() << " (" << reach << " m)";
      return os.str();
    }
    return {};
  }
  const double silence = wall_now - s.last_seen;
  if (!s.stale) {  // a stale agent's id may be carried by a new process, counting afresh
    // Ticks go forward (a repeated or older sample is not news), by at most what the
    // time since the last state allows, or up to the coordinator's own tick numbers
    // (a real-time agent takes them with its first command).
    // Backwards only from another coordinator's numbering onto ours (an agent
    // realigning to a restarted coordinator).
    const bool ours = s.tick > latest_tick_ + 20 && m.tick() + 20 >= latest_tick_ && m.tick() <= latest_tick_ + 20;
    if (m.tick() < s.tick && !ours) return "tick goes backwards (last accepted " + std::to_string(s.tick) + ")";
    const double allowed = std::max(static_cast<double>(s.tick) + 2.0 * silence / dt + 20.0,
                                    static_cast<double>(latest_tick_) + 20.0);
    if (static_cast<double>(m.tick()) > allowed)
      return "tick jumps ahead by " + std::to_string(m.tick() - s.tick) + " after " + std::to_string(silence) + " s";
  }
  // However long it was silent, it cannot have moved faster than its limits allow.
  const double ticks = m.tick() > s.tick ? static_cast<double>(m.tick() - s.tick) : 0.0;
  const double elapsed = s.stale ? silence : std::max(ticks * dt, silence);
  const double reach = spec.max_speed * elapsed + 0.5 * spec.max_accel * elapsed * elapsed + options_.jump_margin;
  const double reach_capped = std::min(reach, spec.max_speed * elapsed + options_.jump_margin +
                                                  0.5 * spec.max_speed * spec.max_speed / spec.max_accel);
  const double jump = (p - s.state.position).norm();
  if (jump > reach_capped) {
    os << "jumped " << jump << " m in " << elapsed << " s (at most " << reach_capped << " m possible)";
    return os.str();
  }
  return {};
}

void CoordinatorNode::handle_state(const msg::AgentState& m, const eprosima::fastdds::dds::SampleInfo& info,
                                   double wall_now) {
  switch (participant_.origin_of(info, m.agent_id())) {
    case dds::Origin::Granted: break;
    case dds::Origin::Refused: return refuse_impostor(m.agent_id(), "state");
    case dds::Origin::Unknown: return;  // its writer's discovery is still on its way; the next state will do
  }
  auto it = index_.find(m.agent_id());
  if (it == index_.end()) {
    const Vec2 at = dds::from_msg(m.position());
    if (!pending_joins_.count(m.agent_id()))
      return reject_unknown(m.agent_id(), "unknown agent id: publish AgentInfo first");
    if (!is_finite(at)) return reject_unknown(m.agent_id(), "first state rejected: non-finite position");
    join(m.agent_id(), at, wall_now);
    it = index_.find(m.agent_id());
  }
  const std::size_t i = it->second;
  Slot& s = slots_[i];
  const GuidPrefix who = info.sample_identity.writer_guid().guidPrefix;
  if (s.has_owner && s.owner != who) {
    if (!s.stale) return;  // the duplicate's states are ignored while the owner is alive
    s.owner = who;  // the owner died; whoever carries the id now takes over
  }
  s.owner = who;
  s.has_owner = true;
  s.connected = true;
  const Vec2 p = dds::from_msg(m.position()), v = dds::from_msg(m.velocity());
  if (!is_finite(p) || !is_finite(v)) {
    s.reason = "state of tick " + std::to_string(m.tick()) + " rejected: non-finite position or velocity";
    spdlog::warn("agent '{}': {}", m.agent_id(), s.reason);
    return;
  }
  const AgentSpec& spec = controller_.spec(i);
  if (const std::string why = implausible(s, spec, m, p, v, wall_now); !why.empty()) {
    return refuse(s, m.agent_id(), "state of tick " + std::to_string(m.tick()) + " rejected: " + why, wall_now);
  }
  const bool first = !s.have_state;
  const bool was_stale = s.stale;
  if (s.reason.rfind("state of tick ", 0) == 0) s.reason.clear();  // its states are good again
  s.state = {p, v};
  s.tick = m.tick();
  mirror(m);
  s.have_state = true;
  s.last_seen = wall_now;
  s.received_at = wall_now;
  if (s.commanded) s.validity.report(m.command_lag());
  s.stale = false;
  s.unheard = false;
  controller_.set_obstacle(i, false);
  if (was_stale && !first) spdlog::info("agent '{}' is back at {}", m.agent_id(), fmt_point(p));
  // Held stale, it still waits for the command of its own tick, which is past: were it
  // waited for again it would be held stale again, and never hear from us.
  s.rejoining = options_.lockstep && was_stale && !first && s.tick <= latest_tick_;
  // A restarted daemon (or a late agent) finds it away from where its plan starts.
  if (first && controller_.has_goal(i) && (controller_.path(i).front() - p).norm() > 1e-9) {
    std::string error;
    if (!controller_.set_goal(i, p, controller_.spec(i).goal, &error)) s.reason = "replan failed: " + error;
  }
}

void CoordinatorNode::handle_goal(const msg::GoalRequest& m) {
  decide_goal(m.agent_id(), "goal request " + std::to_string(m.request_id()), dds::from_msg(m.goal()));
}

http::GoalOutcome CoordinatorNode::decide_goal(const std::string& id, const std::string& request, const Vec2& goal) {
  using Kind = http::GoalOutcome::Kind;
  auto it = index_.find(id);
  if (it == index_.end()) {
    const std::string why = request + " rejected: " +
                            (pending_joins_.count(id) ? "the agent has sent no state yet" : "unknown agent id");
    reject_unknown(id, why);
    return {Kind::UnknownAgent, why};
  }
  const std::size_t i = it->second;
  Slot& s = slots_[i];
  bool accepted = false;
  if (!is_finite(goal)) {
    s.reason = request + " rejected: goal is not finite";
  } else {
    std::string error;
    accepted = controller_.set_goal(i, s.state.position, goal, &error);
    s.reason = request + (accepted ? " accepted: goal " + fmt_point(goal) : " rejected: " + error);
  }
  spdlog::info("agent '{}': {}", id, s.reason);
  return {accepted ? Kind::Accepted : Kind::Rejected, s.reason};
}

void CoordinatorNode::update_view(const msg::TickDiagnostics& d) {
  if (!web_) return;  // every tick: nothing more without a view
  const double now = wall_clock();
  if (!web_->view().due(now)) return;
  std::vector<http::AgentView> agents;
  agents.reserve(slots_.size());
  for (std::size_t i = 0; i < slots_.size(); ++i) {
    const Slot& s = slots_[i];
    if (!s.have_state) continue;
    const AgentSpec& spec = controller_.spec(i);
    http::AgentView a;
    a.id = spec.id;
    a.position = s.state.position;
    a.velocity = s.state.velocity;
    a.radius = spec.radius;
    a.max_speed = spec.max_speed;
    a.mode = s.stale || s.unheard ? "stale" : to_string(controller_.mode(i));
    if (controller_.has_goal(i)) a.goal = spec.goal;
    if (controller_.perturbing(i)) a.pseudo_goal = controller_.pseudo_goal(i);
    a.reason = s.reason;
    a.path = controller_.path(i);
    agents.push_back(std::move(a));
  }
  web_->view().publish(d.tick(), static_cast<double>(d.tick()) * scenario_.controller.dt, std::move(agents),
                       diagnostics_view(d, options_.lockstep), now);
}

void CoordinatorNode::listen_to_states_of(const std::string& id) {
  if (!participant_.secured() || !dds::securable_id(id) || agent_states_.count(id)) return;
  agent_state_ids_.push_back(id);
  agent_states_[id] = participant_.agent_state_reader(id, arrivals_, static_cast<int>(agent_state_ids_.size() - 1));
}

bool CoordinatorNode::wait_for_states(double timeout_s) {
  return participant_.secured() ? arrivals_.wait(timeout_s) : state_reader_.wait(timeout_s);
}

void CoordinatorNode::drain_inputs(double wall_now) {
  msg::AgentInfo info;
  msg::AgentState state;
  msg::GoalRequest goal;
  eprosima::fastdds::dds::SampleInfo si;
  std::vector<UnverifiedInfo> retry;
  retry.swap(unverified_infos_);
  for (const UnverifiedInfo& u : retry)
    if (wall_now - u.since < 5.0) handle_info(u.info, u.sample);
  while (info_reader_.take(info, &si)) handle_info(info, si);
  while (state_reader_.take(state, &si)) handle_state(state, si, wall_now);
  // Secured: the readers that had data, and every reader twice a second in case a
  // notice was missed.
  std::vector<int> ready = arrivals_.take();
  if (participant_.secured() && wall_now - last_state_sweep_ >= 0.5) {
    last_state_sweep_ = wall_now;
    ready.resize(agent_state_ids_.size());
    for (std::size_t t = 0; t < ready.size(); ++t) ready[t] = static_cast<int>(t);
  }
  for (int t : ready) {
    const std::string& id = agent_state_ids_[static_cast<std::size_t>(t)];
    dds::Reader<msg::AgentState>& r = agent_states_[id];
    while (r.take(state, &si)) {
      if (state.agent_id() != id) {  // the agent's own certificate, speaking for another
        refuse_impostor(state.agent_id(), "state");
        continue;
      }
      handle_state(state, si, wall_now);
    }
  }
  while (goal_reader_.take(goal)) handle_goal(goal);
  if (web_)
    web_->goals().drain([this](const std::string& id, const Vec2& g) {
      return decide_goal(id, "web goal " + std::to_string(++web_goals_), g);
    });
  report_refused();
}

void CoordinatorNode::update_staleness(double wall_now) {
  for (auto& [id, i] : index_) {
    Slot& s = slots_[i];
    if (!s.have_state || s.stale || wall_now - s.last_seen <= options_.stale_after) continue;
    s.stale = true;
    controller_.set_obstacle(i, true);
    std::ostringstream os;
    os << "no state for " << wall_now - s.last_seen << " s: kept as a static obstacle at "
       << fmt_point(s.state.position);
    s.reason = os.str();
    spdlog::warn("agent '{}' is stale: {}", id, s.reason);
  }
}

bool CoordinatorNode::any_live() const {
  for (const Slot& s : slots_)
    if (s.have_state && !s.stale) return true;
  return false;
}

bool CoordinatorNode::tick_ready(std::uint64_t k) const {
  for (const Slot& s : slots_)
    if (!s.stale && s.have_state && !s.rejoining && s.tick < k) return false;
  return true;
}

void CoordinatorNode::publish_status(std::size_t i, std::uint64_t k, AgentMode mode) {
  Slot& s = slots_[i];
  msg::AgentStatus st;
  st.agent_id(controller_.spec(i).id);
  st.tick(k);
  st.mode(s.stale || s.unheard ? msg::MODE_STALE : dds::to_msg(mode));
  st.goal(dds::to_msg(controller_.spec(i).goal));
  st.has_pseudo_goal(controller_.perturbing(i));
  st.pseudo_goal(dds::to_msg(controller_.pseudo_goal(i)));
  st.reason(s.reason);
  // On a change, and once a second otherwise: a status per agent and tick was half
  // of the daemon's DDS writes, and nobody needs it at 20 Hz.
  const bool changed = !s.status_sent || st.mode() != s.last_status.mode() || st.reason() != s.last_status.reason() ||
                       st.has_pseudo_goal() != s.last_status.has_pseudo_goal() ||
                       !(st.goal() == s.last_status.goal()) || !(st.pseudo_goal() == s.last_status.pseudo_goal());
  if (!changed && k < s.last_status.tick() + kStatusRefreshTicks) return;
  status_writer_.write(st);
  mirror(st);
  s.last_status = st;
  s.status_sent = true;
}

void CoordinatorNode::hold_if_unheard(std::size_t i, double tick_start) {
  Slot& s = slots_[i];
  const double dt = scenario_.controller.dt;
  // Its age counts from its arrival (an agent's tick numbers are the daemon's only once
  // it has aligned to its first command); a delay on the way in shows in the command
  // lags it reports, and so in its validity.
  const double age = tick_start - s.received_at;
  const double drive = s.validity.steps() * dt;  // what its held commands may still drive
  // A command of this tick answers that state; valid through its last step, it would
  // reach the agent after it (half a period of slack against clock rounding).
  const bool unheard = s.stale || age > drive - 0.5 * dt;
  if (!unheard) {
    s.unheard = false;
    return;
  }
  const AgentSpec& spec = controller_.spec(i);
  const TravelLimits limits{spec.max_accel, spec.max_speed, dt};
  const double speed = s.state.velocity.norm();
  if (!s.unheard && !s.stale)  // transient under loss: the status says STALE, the reason stays
    spdlog::debug("agent '{}': no state for {:.3f} s, no command can reach it in time; held as an obstacle where "
                  "it can be (a disc growing with its possible travel, at most {:.3f} m wider, at rest {:.2f} s after "
                  "its last state)", spec.id, age, possible_travel(speed, 1e9, drive, limits),
                  must_have_stopped_after(speed, drive, limits));
  s.unheard = true;
  controller_.set_obstacle(i, true, /*plan_around=*/s.stale);
  // Where it can be by the end of this period, when the next tick sees it again.
  controller_.set_obstacle_reach(i, possible_travel(speed, age + dt, drive, limits));
}

void CoordinatorNode::compute_and_publish(std::uint64_t k, double tick_start, double due_at,
                                          msg::TickDiagnostics& d) {
  const double dt = scenario_.controller.dt;
  std::vector<AgentState> states;
  states.reserve(slots_.size());
  double max_margin = 0.0, oldest = 0.0;
  std::uint32_t stale = 0;
  for (std::size_t i = 0; i < slots_.size(); ++i) {
    Slot& s = slots_[i];
    states.push_back(s.state);
    stale += s.have_state && s.stale;
    if (!options_.lockstep && s.have_state) hold_if_unheard(i, tick_start);
    if (options_.lockstep || !s.have_state || s.stale || s.unheard) continue;
    // Real time: a command may act on a state up to (L - 1) dt newer than it saw;
    // the first period is in every radius already.
    const double delay = s.validity.delay(dt);
    controller_.set_command_delay(i, std::max(0.0, delay - kBaseDelaySteps * dt));
    max_margin = std::max(max_margin, std::max(delay, kBaseDelaySteps * dt) * controller_.spec(i).max_speed);
    oldest = std::max(oldest, tick_start - s.received_at);
  }
  latest_tick_ = k;
  const FleetTick& t = controller_.tick(static_cast<double>(k) * dt, states);
  for (const auto& [i, e] : t.new_pseudo_goals)
    spdlog::info("agent '{}' deadlocked at {}: pseudo-goal {}", controller_.spec(i).id, fmt_point(e.from),
                 fmt_point(e.pseudo_goal));
  std::uint32_t served = 0;
  for (std::size_t i = 0; i < slots_.size(); ++i) {
    Slot& s = slots_[i];
    if (s.have_state && !s.stale && !s.unheard) {
      msg::AgentCommand c;
      c.agent_id(controller_.spec(i).id);
      c.acceleration(dds::to_msg(t.agents[i].u));
      c.tick(k);
      c.mode(dds::to_msg(t.agents[i].mode));
      c.state_tick(s.tick);
      // Lockstep: the agent waits for exactly this command. Real time: it may also
      // drive the next L - 1 steps if their commands are late.
      c.valid_through_tick(options_.lockstep ? s.tick : s.tick + static_cast<std::uint64_t>(s.validity.steps() - 1));
      // Against T_k, not the start: the agents' phase locks aim at the grid.
      c.state_wait(options_.lockstep ? 0.0 : due_at - s.received_at);
      if (s.commands.write(c)) {
        ++served;
        mirror(c);
      } else {  // logged by the writer; the agent must hear why
        s.reason = "command of tick " + std::to_string(k) + " not sent: the command writer refused it (see daemon log)";
      }
      s.commanded = true;
      s.rejoining = false;
    }
    if (s.connected || s.have_state) publish_status(i, k, t.agents[i].mode);
  }
  qp_components_ += static_cast<std::uint64_t>(t.stats.qp_solves);
  qp_fast_ += static_cast<std::uint64_t>(t.stats.fast_solves);
  qp_ipopt_ += static_cast<std::uint64_t>(t.stats.ipopt_components);
  ipopt_calls_ += static_cast<std::uint64_t>(t.stats.ipopt_calls);
  fallbacks_ += static_cast<std::uint64_t>(t.stats.fallbacks);
  d.coordinator("fleet_daemon");
  d.tick(k);
  d.period(dt);
  d.agents_served(served);
  d.stale_agents(stale);
  d.qp_components(static_cast<std::uint32_t>(t.stats.qp_solves));
  d.qp_fast(static_cast<std::uint32_t>(t.stats.fast_solves));
  d.qp_ipopt(static_cast<std::uint32_t>(t.stats.ipopt_components));
  d.fallbacks(static_cast<std::uint32_t>(t.stats.fallbacks));
  d.oldest_state_ms(1e3 * oldest);
  d.max_margin_m(max_margin);
}

void CoordinatorNode::account(const TickTiming& timing, msg::TickDiagnostics& d) {
  d.compute_ms(1e3 * timing.compute_s);
  d.late_ms(1e3 * timing.late_s);
  d.ticks(schedule_.ticks());
  d.overruns(schedule_.overruns());
  d.on_time_ratio(options_.lockstep ? 1.0 : schedule_.on_time_ratio());
  diagnostics_writer_.write(d);
  mirror(d);
  update_view(d);
  const double dt = scenario_.controller.dt;
  if (!timing.overran && timing.skipped == 0 && timing.late_s <= 0.5 * dt) return;
  ++behind_ticks_;
  worst_late_ = std::max(worst_late_, timing.late_s);
  worst_compute_ = std::max(worst_compute_, timing.compute_s);
  const double now = wall_clock();
  if (now - last_behind_log_ < options_.behind_log_period) return;
  spdlog::warn("behind the {:.0f} ms period: {} late or overrunning ticks since the last warning (late up to {:.1f} ms, "
               "compute up to {:.1f} ms), {} overruns in {} ticks; barrier margins up to {:.3f} m, oldest state {:.1f} ms",
               1e3 * dt, behind_ticks_, 1e3 * worst_late_, 1e3 * worst_compute_, schedule_.overruns(),
               schedule_.ticks(), d.max_margin_m(), d.oldest_state_ms());
  last_behind_log_ = now;
  behind_ticks_ = 0;
  worst_late_ = worst_compute_ = 0.0;
}

int CoordinatorNode::run(const std::atomic<bool>& stop) {
  const double dt = scenario_.controller.dt;
  std::uint64_t k = 0;
  bool started = false;
  const double t_start = wall_clock();
  double waiting_since = t_start;
  double paced_from = t_start;  // --lockstep-pace: tick paced_tick is due at paced_from
  std::uint64_t paced_tick = 0;
  while (!stop.load()) {
    const double now = wall_clock();
    drain_inputs(now);
    if (options_.lockstep) {
      if (!started) {
        // Wait for the scenario's agents (all of them, or until the startup timeout).
        bool all = true;
        for (const Slot& s : slots_) all &= s.have_state;
        // ... and for our command writers to have matched each of their readers.
        if (participant_.secured()) {
          for (const Slot& s : slots_) all &= s.commands.matched() >= 1;
        } else {
          all &= command_writer_.matched() >= static_cast<int>(slots_.size());
        }
        if (!all && now - t_start < options_.startup_timeout) {
          wait_for_states(0.01);
          continue;
        }
        for (const Slot& s : slots_) k = std::max(k, s.tick);
        started = true;
        waiting_since = paced_from = now;
        paced_tick = k;
      }
      if (!any_live()) {  // nobody to serve: wait instead of spinning through ticks
        wait_for_states(0.01);
        waiting_since = wall_clock();
        continue;
      }
      if (!tick_ready(k)) {
        if (now - waiting_since > options_.lockstep_timeout) {
          for (auto& [id, i] : index_) {
            Slot& s = slots_[i];
            if (s.stale || !s.have_state || s.rejoining || s.tick >= k) continue;
            s.stale = true;
            controller_.set_obstacle(i, true);
            s.reason = "no state for tick " + std::to_string(k) + " within " +
                       std::to_string(options_.lockstep_timeout) + " s: kept as a static obstacle";
            spdlog::warn("agent '{}' is stale: {}", id, s.reason);
          }
        } else {
          wait_for_states(0.005);
          continue;
        }
      }
      if (options_.lockstep_pace > 0.0) {  // not before its time on the paced clock
        const double due = paced_from + static_cast<double>(k - paced_tick) / options_.lockstep_pace;
        if (wall_clock() < due) {
          wait_for_states(std::min(due - wall_clock(), 0.01));
          continue;
        }
      }
      const double start = wall_clock();
      msg::TickDiagnostics d;
      compute_and_publish(k++, start, start, d);
      waiting_since = wall_clock();
      // Lockstep has no clock to keep: a tick is never late nor an overrun; the
      // schedule only counts it.
      TickTiming timing;
      timing.compute_s = waiting_since - start;
      schedule_.finish(schedule_.scheduled(), schedule_.scheduled());
      account(timing, d);
    } else {
      if (!started) {
        schedule_.start(now);
        started = true;
      }
      // Due at T_k; the agents' phase locks put their states just before it, and the
      // tick starts as soon as the last of them is in.
      const bool all_in = tick_ready(schedule_.next_tick());
      if (!schedule_.due(now, all_in)) {
        wait_for_states(std::clamp(schedule_.scheduled() - now, 0.0002, 0.002));  // or a state arrives
        continue;
      }
      // A state of this period still on its way is waited for a little: answered a
      // tick later, it would cost its agent a whole period and a step of lag.
      const double grace_end = schedule_.scheduled() + options_.state_grace;
      if (now < grace_end && !all_in) {
        wait_for_states(std::clamp(grace_end - now, 0.0002, 0.001));
        continue;
      }
      const double start = wall_clock();
      update_staleness(start);
      msg::TickDiagnostics d;
      k = schedule_.next_tick();
      compute_and_publish(k, start, schedule_.scheduled(), d);
      account(schedule_.finish(start, wall_clock()), d);
      k = schedule_.next_tick();
    }
    if (options_.max_time > 0 && static_cast<double>(k) * dt >= options_.max_time) break;
  }
  spdlog::info("daemon stopping after {} ticks; {} samples of ids without a slot were filtered out", k,
               gate_.refused_samples());
  spdlog::info("QP solver {}: {} components solved, {} on the certified fast path, {} by Ipopt in {} calls; "
               "{} braking fallbacks", to_string(options_.controller.qp_solver), qp_components_, qp_fast_, qp_ipopt_,
               ipopt_calls_, fallbacks_);
  if (!options_.lockstep)
    spdlog::info("real-time budget: {} ticks, {} overruns, on-time ratio {:.4f}", schedule_.ticks(),
                 schedule_.overruns(), schedule_.on_time_ratio());
  return 0;
}

}  // namespace fleet
