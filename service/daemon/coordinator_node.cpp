#include "coordinator_node.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "FleetMsgsPubSubTypes.h"
#include "fleet/dds/convert.hpp"
#include "fleet/dds/security_log.hpp"
#include "fleet/metrics/stopwatch.hpp"
#include "fleet/realtime/participant_lease.hpp"

namespace fleet {

namespace {
double wall_clock() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
SenderId sender_of(const eprosima::fastdds::dds::SampleInfo& info) {
  SenderId id{};
  const auto& prefix = info.sample_identity.writer_guid().guidPrefix;
  static_assert(sizeof(prefix.value) == std::tuple_size<SenderId>::value, "a GUID prefix is 12 bytes");
  std::memcpy(id.data(), prefix.value, id.size());
  return id;
}
msg::AgentMode to_msg(StatusMode m) {
  switch (m) {
    case StatusMode::Idle: return msg::MODE_IDLE;
    case StatusMode::Navigating: return msg::MODE_NAVIGATING;
    case StatusMode::Perturbing: return msg::MODE_PERTURBING;
    case StatusMode::Arrived: return msg::MODE_ARRIVED;
    case StatusMode::Braking: return msg::MODE_BRAKING;
    case StatusMode::Stale: return msg::MODE_STALE;
    case StatusMode::Rejected: return msg::MODE_REJECTED;
  }
  return msg::MODE_IDLE;
}
msg::AgentStatus to_msg(const AgentStatusReport& r) {
  msg::AgentStatus st;
  st.agent_id(r.agent_id);
  st.tick(r.tick);
  st.mode(to_msg(r.mode));
  st.goal(dds::to_msg(r.goal));
  st.has_pseudo_goal(r.has_pseudo_goal);
  st.pseudo_goal(dds::to_msg(r.pseudo_goal));
  st.reason(r.reason);
  return st;
}
void log_line(LogLevel level, const std::string& line) {
  switch (level) {
    case LogLevel::Debug: spdlog::debug("{}", line); break;
    case LogLevel::Info: spdlog::info("{}", line); break;
    case LogLevel::Warn: spdlog::warn("{}", line); break;
    case LogLevel::Error: spdlog::error("{}", line); break;
  }
}
}  // namespace

CoordinatorNode::CoordinatorNode(const Scenario& scenario, DaemonOptions options, SqliteGoalJournal* journal)
    : scenario_(scenario),
      options_(options),
      core_(scenario, options.coordinator, log_line),
      gate_(static_cast<std::size_t>(options.capacity)),
      role_(options.name, !options.failover.enabled || options.failover.primary, [&] {
        FailoverParams p = options.failover.params;
        p.period = scenario.controller.dt;
        // Lockstep has no period to miss: a commander is silent while the robots are slow.
        // Half the lockstep timeout, so that the standby commands before its own timeout
        // would hold the robots waiting for it as stale.
        if (options.coordinator.lockstep) p.takeover_after = std::max(p.takeover_after, 0.5 * options.coordinator.lockstep_timeout);
        return p;
      }()),
      started_at_(wall_clock()) {
  if (options_.failover.enabled) core_.set_sending(role_.commanding());
  if (scenario_.agents.size() > gate_.capacity())
    throw std::runtime_error("the scenario has " + std::to_string(scenario_.agents.size()) +
                             " agents, more than --capacity " + std::to_string(options.capacity));
  // The scenario's agents hold their slots from the start: an id outside the
  // scenario can take only what is left.
  for (const AgentSpec& a : scenario_.agents) gate_.admit(a.id);
  connect();
  spdlog::info("daemon '{}' up: domain {}, world '{}' ({} walls), {} expected agents, capacity {}, {} mode, "
               "controller {}",
               options_.name, options_.domain, scenario_.name, scenario_.world.walls.size(), scenario_.agents.size(),
               options_.capacity, options_.coordinator.lockstep ? "lockstep" : "real-time",
               to_string(options_.coordinator.controller.controller));
  if (options_.failover.enabled)
    spdlog::info("failover: {} (term {}, ownership strength {}); a standby takes over after {:.0f} ms without the "
                 "commander's diagnostics{}",
                 options_.failover.primary ? "primary, commanding" : "standby", role_.term(), role_.strength(),
                 1e3 * role_.params().takeover_after,
                 options_.coordinator.lockstep ? " (lockstep: the commander sends each tick once its standby has run "
                                                 "it, so that the standby computes the same run)"
                                               : "");
  journal_ = journal;
  if (journal) {
    std::vector<std::string> skipped;
    const std::vector<JournaledGoal> goals = journal->goals(&skipped);
    for (const std::string& why : skipped) spdlog::warn("goal journal {}: {}: left out", journal->path(), why);
    core_.set_goal_journal(journal);
    core_.restore_goals(goals);
    spdlog::info("goal journal {}: {} accepted goals to restore, each with its agent's first state", journal->path(),
                 goals.size());
    skipped.clear();
    const std::vector<JournaledTask> tasks = journal->tasks(&skipped);
    for (const std::string& why : skipped) spdlog::warn("task journal {}: {}: left out", journal->path(), why);
    core_.set_task_journal(journal);
    const std::size_t open = core_.restore_tasks(tasks);
    spdlog::info("task journal {}: {} tasks recorded, {} of them not ended and queued again", journal->path(),
                 tasks.size(), open);
  } else {
    spdlog::info("no goal journal (--journal): the goals this daemon accepts do not outlive it");
  }
  if (options_.web.enabled()) {
    web_ = std::make_unique<DaemonWebView>(scenario_, options_.web);
    web_->metrics().update([&](http::DaemonMetrics& m) {
      m.name = options_.name;
      m.world = scenario_.name;
      m.domain = options_.domain;
      m.lockstep = options_.coordinator.lockstep;
      m.secured = participant_->secured();
      m.journal = journal_ != nullptr;
    });
  }
}

CoordinatorNode::~CoordinatorNode() = default;

void CoordinatorNode::connect() {
  participant_ = std::make_unique<dds::FleetParticipant>(options_.domain, "fleet_daemon", options_.capacity, [&] {
    dds::Security s = options_.security;
    s.role = dds::Role::Daemon;
    return s;
  }());
  if (options_.failover.enabled) participant_->set_command_strength(role_.strength());
  world_writer_ = participant_->world_writer();
  // Secured, each agent's commands have a writer of their own in its partition.
  if (!participant_->secured()) command_writer_ = participant_->command_writer();
  status_writer_ = participant_->status_writer();
  diagnostics_writer_ = participant_->diagnostics_writer();
  info_reader_ = participant_->info_reader(gate_, dds::GateMode::AdmitNew);
  // Failover: every command of the strongest daemon, reliably (a plan the robot may take
  // that this daemon missed would be no future of its certificate).
  if (options_.failover.enabled) commanded_ = participant_->command_reader();
  // Real time plans on the newest state of each agent: a lost one is not waited for.
  if (!options_.coordinator.lockstep) participant_->set_stream_delivery(dds::StreamDelivery::NewestWins);
  // Secured, each agent's states have a reader of their own (agent_state_reader).
  if (!participant_->secured()) state_reader_ = participant_->state_reader(gate_);
  else state_watch_ = participant_->state_watch_reader();
  goal_reader_ = participant_->goal_reader(gate_);
  task_desk_ = std::make_unique<TaskDesk>(*participant_, core_);
  if (options_.failover.enabled) {
    peers_ = participant_->diagnostics_reader();  // the newest of each daemon
    commander_statuses_ = participant_->status_reader();
  }
  add_command_writers();
  for (const AgentSpec& a : scenario_.agents) listen_to_states_of(a.id);
  if (options_.ros2_names)
    ros2_ = std::make_unique<dds::Ros2Mirror>(*participant_, static_cast<int>(std::max<std::size_t>(scenario_.agents.size(), 16)));
  const msg::World world = dds::world_to_msg(scenario_.name, scenario_.world, scenario_.controller.dt);
  world_writer_.write(world);
  mirror(world);
}

void CoordinatorNode::rejoin(const std::string& why) {
  spdlog::warn("{}: leaving the domain and joining it again as a new participant, so that every peer matches "
               "this daemon afresh (docs/wire-protocol.md, \"Participant lease\")",
               why);
  // Every handle first: the participant deletes what they point to.
  if (participant_->secured()) authentication_failures_ += participant_->authentication_failures();
  ros2_.reset();
  task_desk_.reset();
  world_writer_ = {};
  command_writer_ = {};
  status_writer_ = {};
  diagnostics_writer_ = {};
  commands_.clear();
  info_reader_ = {};
  state_reader_ = {};
  state_watch_ = {};
  agent_states_.clear();
  agent_state_ids_.clear();
  arrivals_.take();
  unverified_infos_.clear();  // their SampleInfo names the old participant's readers
  rejections_.clear();        // instances of the old status writer
  goal_reader_ = {};
  peers_ = {};
  commanded_ = {};
  commander_statuses_ = {};
  participant_.reset();
  connect();
  for (std::size_t i = 0; i < core_.size(); ++i) listen_to_states_of(core_.id(i));
  add_command_writers();
  if (publishes_statuses()) task_desk_->publish_all();
  ++rejoins_;
  awaiting_matches_ = options_.coordinator.lockstep;
  rejoined_at_ = wall_clock();
}

void CoordinatorNode::add_command_writers() {
  while (commands_.size() < core_.size())
    commands_.push_back(participant_->command_writer_for(core_.id(commands_.size()), command_writer_));
}

bool CoordinatorNode::rejection_slot_free() {
  // Rejections of ids without a slot (unknown, or the fleet is full) hold status
  // instances beyond the served agents' (kRejectedStatusSlots of them), so a
  // late operator still sees the recent ones. When they are all taken, the
  // oldest is unregistered: the writer forgets it once every reader has it.
  auto forgotten = [&](const Rejection& r) {
    return core_.serves(r.status.agent_id()) ||  // served by now: its status is a served agent's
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
  if (!publishes_statuses()) return;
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
  ++refused_impostors_;
  const std::string why = std::string(what) + " for '" + id + "' rejected: its writer is not in the partition " +
                          dds::agent_partition(id) + " that only that agent's certificate is granted";
  if (!core_.refuse(id, why, wall_clock())) reject_unknown(id, why);
}

void CoordinatorNode::handle_info(const msg::AgentInfo& m, const eprosima::fastdds::dds::SampleInfo& info) {
  const std::string& id = m.agent_id();
  if (id.empty() || id.size() > dds::kMaxAgentIdLength)
    return reject_unknown(id, "agent id must be 1-" + std::to_string(dds::kMaxAgentIdLength) + " characters");
  switch (participant_->origin_of(info, id)) {
    case dds::Origin::Granted: break;
    case dds::Origin::Refused: return refuse_impostor(id, "announcement");
    case dds::Origin::Unknown:  // its writer's discovery is still on its way: try again
      if (unverified_infos_.size() < 4096) unverified_infos_.push_back({m, info, wall_clock()});
      return;
  }
  bool announced = false;
  AgentStatusReport status;
  const Refusal r =
      core_.announce({id, m.radius(), m.max_accel(), m.max_speed(), sender_of(info)}, wall_clock(), &announced, &status);
  if (r.refused) return reject_unknown(id, r.reason);
  if (!announced) return;
  listen_to_states_of(id);
  if (!publishes_statuses()) return;
  const msg::AgentStatus st = to_msg(status);
  status_writer_.write(st);
  mirror(st);
}

void CoordinatorNode::handle_state(const msg::AgentState& m, const eprosima::fastdds::dds::SampleInfo& info,
                                   double wall_now) {
  switch (participant_->origin_of(info, m.agent_id())) {
    case dds::Origin::Granted: break;
    case dds::Origin::Refused: return refuse_impostor(m.agent_id(), "state");
    case dds::Origin::Unknown: return;  // its writer's discovery is still on its way; the next state will do
  }
  StateReport r;
  r.agent_id = m.agent_id();
  r.position = dds::from_msg(m.position());
  r.velocity = dds::from_msg(m.velocity());
  r.tick = m.tick();
  r.command_lag = m.command_lag();
  r.sender = sender_of(info);
  r.plan = {m.plan_tick(), m.plan_anchor_tick(), dds::from_msg(m.plan_acceleration()), m.plan_last_tick()};
  r.heard_tick = m.heard_tick();
  r.heard_at = m.heard_at_tick();
  r.numbering = m.numbering();
  r.term = m.term();
  std::string why;
  switch (core_.receive_state(r, wall_now, &why)) {
    case Coordinator::Intake::Accepted: mirror(m); break;
    case Coordinator::Intake::Unknown: return reject_unknown(m.agent_id(), why);
    case Coordinator::Intake::Refused:
    case Coordinator::Intake::Ignored: break;
  }
  add_command_writers();  // a joiner's first state gives it a slot
}

void CoordinatorNode::handle_goal(const msg::GoalRequest& m) {
  decide_goal(m.agent_id(), "goal request " + std::to_string(m.request_id()), dds::from_msg(m.goal()));
}

http::GoalOutcome CoordinatorNode::decide_goal(const std::string& id, const std::string& request, const Vec2& goal) {
  using Kind = http::GoalOutcome::Kind;
  const GoalDecision d = core_.decide_goal(id, request, goal);
  switch (d.kind) {
    case GoalDecision::Kind::UnknownAgent: reject_unknown(id, d.reason); return {Kind::UnknownAgent, d.reason};
    case GoalDecision::Kind::Accepted: return {Kind::Accepted, d.reason};
    case GoalDecision::Kind::Rejected: break;
  }
  return {Kind::Rejected, d.reason};
}

void CoordinatorNode::update_view(const msg::TickDiagnostics& d) {
  if (!web_) return;  // every tick: nothing more without a view
  const double now = wall_clock();
  if (!web_->view().due(now)) return;
  const FleetController& c = core_.controller();
  std::vector<http::AgentView> agents;
  agents.reserve(core_.size());
  for (std::size_t i = 0; i < core_.size(); ++i) {
    if (!core_.has_state(i)) continue;
    const AgentSpec& spec = core_.spec(i);
    http::AgentView a;
    a.id = spec.id;
    a.position = core_.state(i).position;
    a.velocity = core_.state(i).velocity;
    a.radius = spec.radius;
    a.max_speed = spec.max_speed;
    a.mode = core_.stale(i) ? "stale" : to_string(c.mode(i));
    if (c.has_goal(i)) a.goal = spec.goal;
    if (c.perturbing(i)) a.pseudo_goal = c.pseudo_goal(i);
    a.reason = core_.reason(i);
    a.path = c.path(i);
    agents.push_back(std::move(a));
  }
  web_->view().publish(d.tick(), static_cast<double>(d.tick()) * scenario_.controller.dt, std::move(agents),
                       diagnostics_view(d, options_.coordinator.lockstep, participant_->secured()), now);
}

void CoordinatorNode::listen_to_states_of(const std::string& id) {
  if (!participant_->secured() || !dds::securable_id(id) || agent_states_.count(id)) return;
  agent_state_ids_.push_back(id);
  agent_states_[id] = participant_->agent_state_reader(id, arrivals_, static_cast<int>(agent_state_ids_.size() - 1));
}

bool CoordinatorNode::wait_for_states(double timeout_s) {
  return participant_->secured() ? arrivals_.wait(timeout_s) : state_reader_.wait(timeout_s);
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
  if (participant_->secured() && wall_now - last_state_sweep_ >= 0.5) {
    last_state_sweep_ = wall_now;
    ready.resize(agent_state_ids_.size());
    for (std::size_t t = 0; t < ready.size(); ++t) ready[t] = static_cast<int>(t);
  }
  for (int t : ready) {
    const std::string& id = agent_state_ids_[static_cast<std::size_t>(t)];
    dds::Reader<msg::AgentState>& r = agent_states_[id];
    while (r.take(state, &si))
      if (state.agent_id() == id) handle_state(state, si, wall_now);  // the filter passes no other
  }
  // A certificate speaking for an agent it is not granted (its own agent's, claiming
  // another): seen here only, refused and counted.
  while (state_watch_.take(state, &si))
    if (participant_->origin_of(si, state.agent_id()) == dds::Origin::Refused) refuse_impostor(state.agent_id(), "state");
  while (goal_reader_.take(goal)) handle_goal(goal);
  task_desk_->drain(publishes_statuses());
  if (options_.failover.enabled) hear_peers(wall_now);
  if (web_) {
    web_->goals().drain([this](const std::string& id, const Vec2& g) {
      return decide_goal(id, "web goal " + std::to_string(++web_goals_), g);
    });
    // A standby's answer would contradict the commander's: it has no tasks to show.
    web_->tasks().drain([this](const http::TaskCall& c) {
      if (!publishes_statuses()) return http::TaskOutcome{http::TaskOutcome::Kind::Rejected,
                                                          "this daemon stands by: tasks are the commander's", "[]"};
      return task_desk_->decide(c, ++web_tasks_);
    });
  }
  report_refused();
}

void CoordinatorNode::hear_peers(double wall_now) {
  msg::TickDiagnostics d;
  eprosima::fastdds::dds::SampleInfo si;
  while (peers_.take(d, &si)) {
    if (d.coordinator() != options_.name) {
      role_.heard(d.coordinator(), d.commanding(), d.term(), d.tick(), wall_now);
      // Its tick k was due when it started, late_ms after T_k, compute_ms before this.
      if (d.commanding() && !role_.commanding() && d.term() >= role_.term()) {
        core_.follow_grid(d.tick(), wall_now - 1e-3 * (d.compute_ms() + std::max(0.0, d.late_ms())));
        core_.follow_lockstep(d.tick());
      }
    } else if (!participant_->wrote(si) && wall_now - impostor_logged_ > 5.0) {
      spdlog::error("another daemon calls itself '{}' (term {}, {}): give each daemon its own --name", d.coordinator(),
                    d.term(), d.commanding() ? "commanding" : "standing by");
      impostor_logged_ = wall_now;
    }
  }
  msg::AgentStatus st;
  while (commander_statuses_.take(st, &si))
    if (!participant_->wrote(si) && !role_.commanding()) follow_status(st);
  msg::AgentCommand c;
  while (commanded_.take(c, &si)) {
    if (participant_->wrote(si)) continue;  // ours (secured: one writer per agent)
    core_.observe_plan(c.agent_id(), {c.tick(), c.anchor_tick(), dds::from_msg(c.acceleration()), c.valid_through_tick()},
                       {dds::from_msg(c.expected_position()), dds::from_msg(c.expected_velocity())}, c.numbering());
  }
}

void CoordinatorNode::follow_status(const msg::AgentStatus& st) {
  const msg::AgentMode m = st.mode();
  if (m == msg::MODE_REJECTED || m == msg::MODE_IDLE) return;
  // Its SPGP state: after a takeover the robots go on to the pseudo-goals they were sent to.
  core_.follow_perturbation(st.agent_id(), st.has_pseudo_goal(), dds::from_msg(st.pseudo_goal()), st.tick());
  if (m != msg::MODE_NAVIGATING && m != msg::MODE_PERTURBING && m != msg::MODE_ARRIVED) return;  // no goal it drives to
  const std::size_t i = core_.index_of(st.agent_id());
  if (i >= core_.size()) return;
  const Vec2 goal = dds::from_msg(st.goal());
  if (core_.controller().has_goal(i) && (core_.spec(i).goal - goal).norm() <= 1e-9) return;  // ours already
  decide_goal(st.agent_id(), "the commander's goal (its status of tick " + std::to_string(st.tick()) + ")", goal);
}

void CoordinatorNode::decide_role(double wall_now) {
  if (!options_.failover.enabled) {  // alone: in the robots' newest term, so that they take its commands
    core_.set_term(std::max<std::uint32_t>(1, core_.robots_term()));
    return;
  }
  role_.robots_at(core_.robots_term());
  role_.robots_commanded(core_.robots_commanded_at());
  role_.robots_heard(core_.robots_heard_at());
  // On the grid (an early start is decided at T_k): may_send relies on it. Lockstep has none.
  const FailoverEvent e =
      role_.update(options_.coordinator.lockstep ? wall_now : std::max(wall_now, core_.schedule().scheduled()));
  core_.set_term(role_.term());
  core_.set_sending(role_.commanding());
  if (e == FailoverEvent::None) return;
  // Secured, each agent's commands have a writer of their own; joiners' get it at creation.
  participant_->set_command_strength(role_.strength());
  bool moved = participant_->secured() || command_writer_.set_strength(role_.strength());
  for (dds::Writer<msg::AgentCommand>& w : commands_)
    if (participant_->secured() && w.get()) moved &= w.set_strength(role_.strength());
  if (e == FailoverEvent::TookOver) {
    std::size_t perturbing = 0;
    for (std::size_t i = 0; i < core_.size(); ++i) perturbing += core_.controller().perturbing(i);
    spdlog::warn("failover: took over command in term {} (ownership strength {}): {}; {} robots perturbing towards "
                 "the commander's pseudo-goals",
                 role_.term(), role_.strength(), role_.why(), perturbing);
    // The tasks the commander journaled, if we share its journal file (docs/operations.md, "Tasks").
    if (journal_) {
      const std::size_t open = core_.restore_tasks(journal_->tasks());
      if (open > 0) spdlog::info("failover: {} open tasks taken from the task journal {}", open, journal_->path());
    }
  }
  else
    spdlog::warn("failover: stepped down to standby in term {} (ownership strength {}): {}", role_.term(),
                 role_.strength(), role_.why());
  if (!moved) spdlog::error("failover: the command writer refused ownership strength {}", role_.strength());
}

void CoordinatorNode::send_commands(const std::vector<AgentCommandOut>& commands, std::uint32_t term) {
  for (const AgentCommandOut& c : commands) {
    msg::AgentCommand m;
    m.agent_id(c.agent_id);
    m.acceleration(dds::to_msg(c.acceleration));
    m.tick(c.tick);
    m.mode(dds::to_msg(c.mode));
    m.state_tick(c.state_tick);
    m.valid_through_tick(c.valid_through);
    m.state_wait(c.state_wait);
    m.anchor_tick(c.anchor);
    m.expected_position(dds::to_msg(c.expected.position));
    m.expected_velocity(dds::to_msg(c.expected.velocity));
    m.numbering(c.numbering);
    m.term(term);
    if (commands_[c.agent].write(m))
      mirror(m);
    else  // logged by the writer; the agent must hear why
      core_.command_not_sent(c.agent);
  }
}

void CoordinatorNode::wait_for_standby(std::uint64_t tick) {
  const double window = options_.coordinator.lockstep_timeout;
  const double since = wall_clock();
  for (double now = since; !role_.standbys_reached(tick, now, window); now = wall_clock()) {
    peers_.wait(0.002);
    hear_peers(wall_clock());
  }
  const double waited = wall_clock() - since;
  waited_for_standby_ += waited;
  if (waited > 0.5 * window && wall_clock() - standby_wait_logged_ > 5.0) {
    spdlog::warn("failover: tick {} waited {:.2f} s for the standby's run of it{}", tick, waited,
                 waited >= window ? " and was sent without it: the standby may compute another run from here" : "");
    standby_wait_logged_ = wall_clock();
  }
}

void CoordinatorNode::watch_lockstep(double now) {
  // Only once this daemon itself has waited as long as a takeover for the robots' next
  // states: before that, a commander is silent because it waits for this standby's tick.
  if (!core_.started() || now - last_tick_end_ < role_.params().takeover_after) return;
  const bool was_commanding = role_.commanding();
  decide_role(now);
  if (!role_.commanding()) return;
  if (!was_commanding) resend_after_takeover_ = true;
  // The robots wait at the tick this daemon ran last (or some have stepped on the old
  // commander's commands of it, and ignore these). Again until the next tick runs: an
  // agent's reader takes them once discovery has told it our new ownership strength.
  if (!resend_after_takeover_ || now - last_resend_ < 0.05) return;
  send_commands(core_.last_tick().commands, role_.term());
  last_resend_ = now;
}

void CoordinatorNode::run_tick() {
  const double start = wall_clock();
  decide_role(start);
  const double due = core_.schedule().scheduled();
  const CoordinatorTick& t = core_.begin_tick(start);
  // A standby computes and sends nothing; a commander whose tick overran its period may
  // have been replaced meanwhile (FailoverRole::may_send).
  resend_after_takeover_ = false;
  if (lockstep_failover() && role_.commanding()) wait_for_standby(t.tick);
  // Lockstep has no period to overrun: what a commander sends for the tick the robots
  // wait at is what its standby computed too.
  const bool send = !options_.failover.enabled ||
                    (options_.coordinator.lockstep ? role_.commanding()
                                                   : role_.may_send(t.tick, due, scenario_.controller.dt, wall_clock()));
  if (!send && role_.commanding() && wall_clock() - fence_logged_ > 5.0) {
    spdlog::warn("failover: the commands of tick {} are not sent: the tick ran past its period, and a standby may "
                 "have taken over meanwhile ({} ticks withheld so far)",
                 t.tick, role_.fenced_ticks());
    fence_logged_ = wall_clock();
  }
  if (send) send_commands(t.commands, core_.term());
  for (const AgentStatusReport& r : core_.statuses()) {
    if (!publishes_statuses()) break;
    const msg::AgentStatus st = to_msg(r);
    status_writer_.write(st);
    mirror(st);
  }
  if (publishes_statuses()) task_desk_->publish();
  msg::TickDiagnostics d;
  d.coordinator(options_.name);
  d.tick(t.tick);
  d.period(scenario_.controller.dt);
  d.agents_served(t.served);
  d.stale_agents(t.stale);
  d.qp_components(static_cast<std::uint32_t>(t.stats.qp_solves));
  d.qp_fast(static_cast<std::uint32_t>(t.stats.fast_solves));
  d.qp_ipopt(static_cast<std::uint32_t>(t.stats.ipopt_components));
  d.fallbacks(static_cast<std::uint32_t>(t.stats.fallbacks));
  d.oldest_state_ms(1e3 * t.oldest_state_s);
  d.max_margin_m(t.max_margin_m);
  d.violations(t.violations);
  d.violations_active(t.violations_active);
  d.qp_deferred(static_cast<std::uint32_t>(t.stats.qp_deferred));
  d.agents_deferred(static_cast<std::uint32_t>(t.stats.agents_deferred));
  d.ipopt_ms(1e3 * t.stats.ipopt_wall_s);
  d.commanding(role_.commanding());
  d.term(core_.term());
  const Coordinator::TaskCounts tasks = core_.task_counts();
  d.tasks_queued(tasks.queued);
  d.tasks_active(tasks.active);
  d.tasks_stalled(tasks.stalled);
  d.tasks_done(tasks.done);
  const dds::SecurityRefusalCounts refused = dds::security_refusals();
  d.refused_participants(authentication_failures_ + participant_->authentication_failures() + refused.participants);
  d.refused_endpoints(refused.endpoints);
  d.refused_impostor_samples(refused_impostors_);
  d.refused_web_requests(web_ ? web_->refused_requests() : 0);
  account(core_.end_tick(wall_clock()), d);
  last_tick_end_ = wall_clock();
}

void CoordinatorNode::account(const TickTiming& timing, msg::TickDiagnostics& d) {
  const TickSchedule& schedule = core_.schedule();
  const bool lockstep = options_.coordinator.lockstep;
  d.compute_ms(1e3 * timing.compute_s);
  d.late_ms(1e3 * timing.late_s);
  d.ticks(schedule.ticks());
  d.overruns(schedule.overruns());
  d.on_time_ratio(lockstep ? 1.0 : schedule.on_time_ratio());
  diagnostics_writer_.write(d);
  mirror(d);
  update_view(d);
  update_metrics(timing, d);
  const double dt = scenario_.controller.dt;
  if (!timing.overran && timing.skipped == 0 && timing.late_s <= 0.5 * dt) return;
  ++behind_ticks_;
  worst_late_ = std::max(worst_late_, timing.late_s);
  worst_compute_ = std::max(worst_compute_, timing.compute_s);
  const double now = wall_clock();
  if (now - last_behind_log_ < options_.behind_log_period) return;
  spdlog::warn("behind the {:.0f} ms period: {} late or overrunning ticks since the last warning (late up to {:.1f} ms, "
               "compute up to {:.1f} ms), {} overruns in {} ticks; barrier margins up to {:.3f} m, oldest state {:.1f} ms",
               1e3 * dt, behind_ticks_, 1e3 * worst_late_, 1e3 * worst_compute_, schedule.overruns(),
               schedule.ticks(), d.max_margin_m(), d.oldest_state_ms());
  last_behind_log_ = now;
  behind_ticks_ = 0;
  worst_late_ = worst_compute_ = 0.0;
}

void CoordinatorNode::update_metrics(const TickTiming& timing, const msg::TickDiagnostics& d) {
  if (!web_) return;
  const Coordinator::Totals& q = core_.totals();
  web_->metrics().update([&](http::DaemonMetrics& m) {
    m.commanding = role_.commanding();
    m.role = m.commanding ? "primary" : "standby";
    m.term = role_.term();
    m.ticks = d.ticks();
    m.overruns = d.overruns();
    m.on_time_ratio = d.on_time_ratio();
    m.agents_served = d.agents_served();
    m.agents_stale = d.stale_agents();
    m.qp_fast = q.qp_fast;
    m.qp_ipopt = q.qp_ipopt;
    m.ipopt_calls = q.ipopt_calls;
    m.fallbacks = q.fallbacks;
    m.qp_deferred = q.qp_deferred;
    m.agents_deferred = q.agents_deferred;
    m.refused_samples = gate_.refused_samples();
    m.refused_participants = d.refused_participants();
    m.refused_endpoints = d.refused_endpoints();
    m.refused_impostor_samples = d.refused_impostor_samples();
    m.journal_writes = journal_ ? journal_->records() : 0;
    m.safety_violations = d.violations();
    m.violations_active = d.violations_active();
    m.compute_seconds.observe(timing.compute_s);
    m.late_seconds.observe(std::max(0.0, timing.late_s));  // early is on time
  });
}

void CoordinatorNode::notice_deafness(double now, double waited) {
  // Stopped (every thread): the peers may have dropped this participant.
  if (const double stopped = stop_watcher_.take(); may_have_been_dropped(stopped)) {
    char why[96];
    std::snprintf(why, sizeof why, "this daemon did not run for %.2f s (stopped or starved)", stopped);
    rejoin(why);
  }
  // The loop was stopped, starved or blocked, and heard nothing meanwhile.
  const double deaf = unrun_.take(now, Stopwatch::thread_cpu_seconds(), waited);
  if (deaf < kDeafAfter || !options_.failover.enabled) return;
  role_.deaf_for(deaf, now);
  if (role_.commanding() || deaf < role_.params().takeover_after || now - deaf_logged_ < 5.0) return;
  spdlog::warn("failover: this daemon did not run for {:.2f} s (stopped or starved): the commander's silence "
               "meanwhile is not counted",
               deaf);
  deaf_logged_ = now;
}

int CoordinatorNode::run(const std::atomic<bool>& stop) {
  unrun_ = UnrunTime(wall_clock(), Stopwatch::thread_cpu_seconds());
  double waited = 0.0;
  while (!stop.load()) {
    const double now = wall_clock();
    notice_deafness(now, waited + waited_for_standby_);
    waited = waited_for_standby_ = 0.0;
    drain_inputs(now);
    // Lockstep starts once our command writers have matched every expected agent, so
    // that no command of a tick is lost to discovery order.
    bool matched = true;
    if (options_.coordinator.lockstep && (!core_.started() || awaiting_matches_)) {
      if (participant_->secured()) {
        for (std::size_t i = 0; i < scenario_.agents.size(); ++i) matched &= commands_[i].matched() >= 1;
      } else {
        matched = command_writer_.matched() >= static_cast<int>(scenario_.agents.size());
      }
      // A lockstep primary starts once its standby has run the first tick (it runs it on
      // the robots' first states, sending nothing), so that the standby sees every tick.
      if (lockstep_failover() && role_.commanding() && !role_.heard_any() && !core_.started()) {
        const bool waited_out = now - started_at_ >= options_.coordinator.startup_timeout;
        if (!waited_out && !standby_wait_logged_start_) {
          spdlog::info("failover: the first lockstep tick waits up to {:.0f} s for a standby", options_.coordinator.startup_timeout);
          standby_wait_logged_start_ = true;
        }
        matched &= waited_out;
      }
    }
    // Rejoined in lockstep: a tick's commands wait for the agents' readers to match (as
    // at the start), or they would be lost and the robots wait for them to the timeout.
    if (awaiting_matches_) {
      if (matched || now - rejoined_at_ >= options_.coordinator.startup_timeout) {
        awaiting_matches_ = false;
      } else {
        wait_for_states(0.01);
        waited = 0.01;
        continue;
      }
    }
    const LoopStep step = core_.poll(now, matched);
    if (step.finished) break;
    if (!step.run_tick) {
      if (lockstep_failover()) watch_lockstep(now);
      wait_for_states(step.wait_s);
      waited = step.wait_s;
      continue;
    }
    run_tick();
    if (core_.finished()) break;
  }
  const Coordinator::Totals& q = core_.totals();
  const TickSchedule& schedule = core_.schedule();
  spdlog::info("daemon stopping after {} ticks; {} samples of ids without a slot were filtered out",
               core_.next_tick(), gate_.refused_samples());
  spdlog::info("QP solver {}: {} components solved, {} on the certified fast path, {} by Ipopt in {} calls; "
               "{} braking fallbacks; {} components ({} robot-ticks) left for a later tick by the time budget",
               to_string(options_.coordinator.controller.qp_solver), q.qp_components, q.qp_fast, q.qp_ipopt,
               q.ipopt_calls, q.fallbacks, q.qp_deferred, q.agents_deferred);
  if (rejoins_ > 0) spdlog::info("rejoined the domain {} times after stops", rejoins_);
  if (!options_.coordinator.lockstep)
    spdlog::info("real-time budget: {} ticks, {} overruns, on-time ratio {:.4f}", schedule.ticks(),
                 schedule.overruns(), schedule.on_time_ratio());
  if (participant_->secured()) {
    const dds::SecurityRefusalCounts refused = dds::security_refusals();
    spdlog::info("DDS Security: {} remote participants failed authentication, {} more were refused by their "
                 "permissions, {} remote endpoints refused",
                 authentication_failures_ + participant_->authentication_failures(), refused.participants,
                 refused.endpoints);
  }
  spdlog::info("refused: {} samples from writers outside the agent's partition, {} web view requests",
               refused_impostors_, web_ ? web_->refused_requests() : 0);
  return 0;
}

}  // namespace fleet
