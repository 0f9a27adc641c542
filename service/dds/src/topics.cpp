#include "fleet/dds/topics.hpp"

#include <algorithm>

namespace fleet::dds {

namespace edds = eprosima::fastdds::dds;
using eprosima::fastrtps::ResourceLimitedContainerConfig;

const char* topic_name(TopicId t) {
  switch (t) {
    case TopicId::World: return "fleet/world";
    case TopicId::AgentInfo: return "fleet/agent_info";
    case TopicId::AgentState: return "fleet/agent_state";
    case TopicId::AgentCommand: return "fleet/agent_command";
    case TopicId::GoalRequest: return "fleet/goal_request";
    case TopicId::AgentStatus: return "fleet/agent_status";
    case TopicId::Diagnostics: return "fleet/diagnostics";
    case TopicId::TaskRequest: return "fleet/task_request";
    case TopicId::TaskReply: return "fleet/task_reply";
    case TopicId::TaskStatus: return "fleet/task_status";
  }
  return "fleet/unknown";
}

namespace {

/// Late joiners (a restarted daemon, a new agent) must get these at once; the
/// streams (states, commands) only need the newest sample of each agent.
bool transient_local(TopicId t) {
  return t == TopicId::World || t == TopicId::GoalRequest || t == TopicId::AgentStatus || t == TopicId::AgentInfo ||
         t == TopicId::Diagnostics ||  // a tool that joins sees the latest tick's budget at once
         t == TopicId::TaskStatus ||   // fleet_ctl task list sees every task at once
         t == TopicId::TaskReply;      // a reply written before the requester's reader matched reaches it
}

int clamp_capacity(int capacity) { return std::clamp(capacity, 1, kMaxCapacity); }

/// Matched remote endpoints of one endpoint: every agent process may hold one
/// (the daemon's command writer matches one reader per fleet_agent), plus tools.
ResourceLimitedContainerConfig matched_allocation(int capacity) {
  return {0u, static_cast<std::size_t>(clamp_capacity(capacity) + kToolParticipants), 1u};
}

/// Samples per instance and in all: `per_instance` for each of the instances,
/// preallocating only a few (the pools grow as instances appear).
void size_history(edds::ResourceLimitsQosPolicy& r, TopicId t, int capacity, int per_instance) {
  r.max_instances = max_instances(t, capacity);
  r.max_samples_per_instance = per_instance;
  r.max_samples = r.max_instances * per_instance;
  r.allocated_samples = std::min(r.max_samples, 100);
  r.extra_samples = 1;
}

template <typename Qos>
void apply(Qos& q, TopicId t) {
  // Reliable everywhere: lockstep needs every tick's state and command, and
  // keep-last-1 per instance bounds what reliability can queue.
  q.reliability().kind = edds::RELIABLE_RELIABILITY_QOS;
  q.history().kind = edds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 1;
  q.durability().kind =
      transient_local(t) ? edds::TRANSIENT_LOCAL_DURABILITY_QOS : edds::VOLATILE_DURABILITY_QOS;
  // No liveliness lease on the agents' writers: asserting one (every 0.25 s to
  // every participant of the domain) cost O(N^2) messages, with 20 agent
  // processes more CPU than their states and commands; the daemon judges agents
  // by their states' age instead.
  if (t == TopicId::World) {
    // The daemon's liveliness, for lockstep agents to tell a slow daemon (wait)
    // from a dead one (brake). Automatic: asserted by Fast DDS while the process
    // runs. On the World writer, not the command writer: Fast DDS 2.9 turns off
    // writer-side content filtering for a writer with a finite lease, and every
    // agent would then receive every agent's commands.
    q.liveliness().kind = edds::AUTOMATIC_LIVELINESS_QOS;
    q.liveliness().lease_duration = eprosima::fastrtps::Duration_t(kDaemonLivelinessLease);
    q.liveliness().announcement_period = eprosima::fastrtps::Duration_t(kDaemonLivelinessLease / 8);
  }
  // Commands are owned: each agent's reader takes them only from the strongest daemon
  // alive, so a standby's (weaker) commands reach no robot until the commander is gone
  // (docs/wire-protocol.md, "Standby"). Strength 0 unless the daemon sets one.
  if (t == TopicId::AgentCommand) q.ownership().kind = edds::EXCLUSIVE_OWNERSHIP_QOS;
}

}  // namespace

int max_instances(TopicId t, int capacity) {
  if (t == TopicId::World) return 1;  // not keyed
  if (t == TopicId::Diagnostics) return kDiagnosticsInstances;
  if (t == TopicId::TaskRequest || t == TopicId::TaskReply) return std::max(kTaskRequesters, clamp_capacity(capacity));
  if (t == TopicId::TaskStatus) return kTaskStatusInstances;
  const int agents = clamp_capacity(capacity);
  return t == TopicId::AgentStatus ? agents + kRejectedStatusSlots : agents;
}

int max_participants(int capacity) { return clamp_capacity(capacity) + kToolParticipants; }

void size_participant(edds::DomainParticipantQos& qos, int capacity) {
  // One participant per agent process at most, plus tools. Endpoints per remote
  // participant stay unbounded: fleet participants have at most 8, and a foreign
  // tool with more would otherwise be cut off silently.
  qos.allocation().participants = {0u, static_cast<std::size_t>(max_participants(capacity)), 1u};
}

edds::DataWriterQos writer_qos(TopicId t, int capacity) {
  edds::DataWriterQos q = edds::DATAWRITER_QOS_DEFAULT;
  apply(q, t);
  // States keep a writer history so that a recorder (keep-all reader) that falls
  // behind still receives every tick; the daemon's reader keeps only the newest.
  // Lockstep runs at about 200 ticks/s on 2 cores, so 64 covered only a 0.3 s
  // stall of the recorder, which ctest -j2 load produced; 400 covers about 2 s in
  // lockstep and 20 s in real time.
  if (t == TopicId::AgentState) {
    q.history().depth = kAgentStateHistory;
    // ... and a recorder that joins a moment late still gets the first ticks.
    q.durability().kind = edds::TRANSIENT_LOCAL_DURABILITY_QOS;
    // Payloads sized to the sample (about 70 bytes) instead of the type's
    // 300-byte bound: a swarm process keeps 400 states of each of its agents.
    q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
  }
  // Diagnostics too: a standby judges the commander alive by them (failover_role.hpp).
  // ... and the task requests and replies: a sample that reached a peer before the peer
  // had discovered its writer is repaired after the next heartbeat (3 s by default: as
  // long as fleet_ctl waits for an answer).
  if (t == TopicId::AgentState || t == TopicId::AgentCommand || t == TopicId::Diagnostics ||
      t == TopicId::TaskRequest || t == TopicId::TaskReply)
    q.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(kStreamHeartbeatPeriod);
  size_history(q.resource_limits(), t, capacity, q.history().depth);
  // Every fleet_ctl run is a requester of its own, and an instance of the daemon's reply
  // writer that Fast DDS 2.9 kept after the daemon unregistered it: a bound of 256 made
  // every reply after the 256th fail. A large bound instead (LENGTH_UNLIMITED made every
  // write fail): one small sample per requester process.
  if (t == TopicId::TaskReply) size_history(q.resource_limits(), t, kMaxCapacity, q.history().depth);
  q.writer_resource_limits().matched_subscriber_allocation = matched_allocation(capacity);
  // Writer-side content filtering (each agent's command reader filters on its id)
  // covers every matched reader, not Fast DDS's default 32; beyond that the
  // readers would still filter, but receive every agent's commands.
  q.writer_resource_limits().reader_filters_allocation = matched_allocation(capacity);
  return q;
}


edds::DataReaderQos reader_qos(TopicId t, int capacity, StreamDelivery streams) {
  edds::DataReaderQos q = edds::DATAREADER_QOS_DEFAULT;
  apply(q, t);
  if (streams == StreamDelivery::NewestWins &&
      (t == TopicId::AgentState || t == TopicId::AgentCommand || t == TopicId::Diagnostics))
    q.reliability().kind = edds::BEST_EFFORT_RELIABILITY_QOS;
  size_history(q.resource_limits(), t, capacity, q.history().depth);
  // A reliable reader refuses a sample while the samples it holds plus those it
  // has not yet received from that writer (a gap) reach max_samples, even in
  // keep-last, where the missing ones would only be superseded: at instances x
  // depth, a swarm's state writer (400 samples of each of its agents) that the
  // daemon fell behind by more than the fleet's size had all its states refused.
  // A keep-last history reserves instances x depth whatever this says, so the
  // check is lifted; memory stays bounded.
  q.resource_limits().max_samples = eprosima::fastdds::dds::LENGTH_UNLIMITED;
  q.reader_resource_limits().matched_publisher_allocation = matched_allocation(capacity);
  return q;
}

edds::DataReaderQos recorder_qos(TopicId t, int capacity) {
  edds::DataReaderQos q = reader_qos(t, capacity);
  q.history().kind = edds::KEEP_ALL_HISTORY_QOS;
  q.durability().kind = edds::TRANSIENT_LOCAL_DURABILITY_QOS;
  size_history(q.resource_limits(), t, capacity, kAgentStateHistory);
  // Fast DDS checks the per-instance limit against the samples of the instance
  // plus the gap of the whole writer (all of a swarm's agents), and the total
  // against the samples held plus that gap: a recorder that fell behind a swarm
  // refused its samples (seen with 200 agents in 4 swarms). A recorder must get
  // every tick, so only its instances are bounded (one per agent); its memory
  // is what it has not yet taken, and FleetRun takes continuously.
  q.resource_limits().max_samples = eprosima::fastdds::dds::LENGTH_UNLIMITED;
  q.resource_limits().max_samples_per_instance = eprosima::fastdds::dds::LENGTH_UNLIMITED;
  // Unfiltered (fleet_run.cpp), a recorder sees every id on the domain: a flood of
  // made-up ids must not take the instances the fleet's agents need.
  q.resource_limits().max_instances = eprosima::fastdds::dds::LENGTH_UNLIMITED;
  return q;
}

}  // namespace fleet::dds
