#pragma once
// Topic names and QoS of the fleet protocol (docs/wire-protocol.md). Every keyed
// topic has one instance per agent (key: agent_id).
//
// Every DDS resource limit is set here, sized from the fleet's capacity (agents):
// Fast DDS's defaults (10 instances per reader and writer, 5000 samples, 400 per
// instance, 32 writer-side filtered readers) silently served 10 agents.
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include <cstdint>

#include "fleet/realtime/participant_lease.hpp"

namespace fleet::dds {

enum class TopicId {
  World,
  AgentInfo,
  AgentState,
  AgentCommand,
  GoalRequest,
  AgentStatus,
  Diagnostics,
  TaskRequest,  ///< keyed by requester
  TaskReply,    ///< keyed by requester
  TaskStatus,   ///< keyed by task id
};

const char* topic_name(TopicId t);

/// Agents a fleet is sized for unless `--capacity` says otherwise.
inline constexpr int kDefaultCapacity = 2000;
/// Largest --capacity accepted (keeps instance * depth products far from int32 limits).
inline constexpr int kMaxCapacity = 100000;
/// Participants and endpoints beyond one per agent that a domain may hold: the
/// daemon, recorders, launchers, operators' tools.
inline constexpr int kToolParticipants = 32;
/// Status instances beyond one per agent: rejections of ids that have no slot
/// (unknown ids, a full fleet). The daemon keeps at most this many undelivered.
inline constexpr int kRejectedStatusSlots = 64;
/// Requesters (tool processes) whose task requests and replies a reader keeps apart.
inline constexpr int kTaskRequesters = 256;
/// Task statuses a reader or writer holds: the daemon keeps the open tasks and the
/// newest 1000 ended ones (Coordinator::kTasksKeptEnded) and unregisters older ones.
inline constexpr int kTaskStatusInstances = 20000;
/// Coordinators whose tick diagnostics a reader keeps apart (one instance each).
inline constexpr int kDiagnosticsInstances = 8;

/// How a reader of the streams (AgentState, AgentCommand, and TickDiagnostics) receives them.
/// Reliable: every sample, in order; a lost one is repaired after the writer's next
/// heartbeat (kStreamHeartbeatPeriod), and the samples behind it wait for it. That is
/// what lockstep needs (every tick's state and command). NewestWins: best effort,
/// no repair and no waiting: a lost sample is superseded by the next one a period
/// later. That is what a real-time control loop needs; the daemon judges agents by
/// their states' age and commands expire (docs/wire-protocol.md, "QoS").
enum class StreamDelivery { Reliable, NewestWins };

/// Writer and reader QoS for a topic (they always match each other: writers are
/// reliable, so both kinds of stream reader match them), with every resource limit
/// sized for `capacity` agents.
eprosima::fastdds::dds::DataWriterQos writer_qos(TopicId t, int capacity);
eprosima::fastdds::dds::DataReaderQos reader_qos(TopicId t, int capacity,
                                                 StreamDelivery streams = StreamDelivery::Reliable);
/// A reader that keeps every sample (recorders, tests).
eprosima::fastdds::dds::DataReaderQos recorder_qos(TopicId t, int capacity);
/// Instances a reader or writer of `t` holds at most.
int max_instances(TopicId t, int capacity);
/// Remote participants a participant keeps track of: one per agent process plus tools.
int max_participants(int capacity);
/// Applies the participant-wide allocation limits for `capacity` agents.
void size_participant(eprosima::fastdds::dds::DomainParticipantQos& qos, int capacity);

/// Liveliness lease of the daemon's World writer (s): a lockstep agent brakes on
/// its own only when the daemon is gone (not merely slow), which it learns from
/// this lease running out (or from the writer unmatching on a clean exit). Fast
/// DDS asserts it every lease / 8 from its own thread; 1 s ran out while a
/// stopped daemon was only 0.8 s late, and a starved one must not look dead.
inline constexpr double kDaemonLivelinessLease = 2.0;
/// Participant lease (s), announced every kLeaseAnnouncement: a peer silent this long is
/// dropped (logged at warning) and its endpoints unmatched, then matched again if it
/// speaks (fleet/realtime/participant_lease.hpp: what a stopped process does about it).
inline constexpr double kParticipantLeaseSeconds = fleet::kParticipantLease;
/// Heartbeat period of the stream writers, s: a reliable reader learns of a lost
/// sample (and asks for it) within this. Fast DDS's default is 3 s; Fast DDS sends
/// periodic heartbeats only while a reliable reader has not acknowledged a sample,
/// so the short period costs nothing without loss.
inline constexpr double kStreamHeartbeatPeriod = 0.05;
/// Agent-state samples each agent's writer keeps (per instance) for recorders and late
/// joiners.
inline constexpr int kAgentStateHistory = 400;

}  // namespace fleet::dds
