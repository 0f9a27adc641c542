#pragma once
// One DDS participant with the fleet's types and topics registered, plus small
// typed writer/reader handles. The only place that talks to the Fast DDS API.
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/ContentFilteredTopic.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "FleetMsgs.h"
#include "fleet/dds/id_filter.hpp"
#include "fleet/dds/security.hpp"
#include "fleet/dds/topics.hpp"

namespace fleet::dds {

/// What an endpoint's resource limits did to samples (updated by Fast DDS's
/// threads through a listener; each event is also a rate-limited log line).
struct EndpointHealth {
  std::atomic<std::uint64_t> rejected{0};      ///< samples a reader refused for a full history
  std::atomic<std::uint64_t> lost{0};          ///< samples a reader will never get
  std::atomic<std::uint64_t> write_failed{0};  ///< writes that failed (e.g. the writer's instance limit)
};

/// Wakes a waiter when data arrives on any reader created with it, and says which
/// (readers are tagged by the caller): one wait over many readers.
class Arrivals {
 public:
  /// From Fast DDS's threads: reader `tag` has data.
  void notify(int tag);
  /// Blocks until something arrived since the last take, or the timeout passes.
  bool wait(double timeout_s);
  /// The tags that had data since the last take (each once).
  std::vector<int> take();

 private:
  std::mutex m_;
  std::condition_variable cv_;
  std::vector<int> tags_;
  std::vector<bool> pending_;
};

namespace detail {
/// DataWriter::write that counts and logs (rate-limited) a failure, naming the
/// topic, the return code and the capacity the limits were sized for.
bool write_sample(eprosima::fastdds::dds::DataWriter* w, void* sample, EndpointHealth* health, int capacity);
}  // namespace detail

template <typename Msg>
class Writer {
 public:
  Writer() = default;
  Writer(eprosima::fastdds::dds::DataWriter* w, EndpointHealth* health, int capacity)
      : w_(w), health_(health), capacity_(capacity) {}
  bool write(const Msg& m) { return w_ && detail::write_sample(w_, const_cast<Msg*>(&m), health_, capacity_); }
  /// Unregisters the instance of `m`'s key: the writer forgets it once every
  /// reader has acknowledged, freeing its slot.
  bool unregister(const Msg& m) {
    return w_ && w_->unregister_instance(const_cast<Msg*>(&m), eprosima::fastrtps::rtps::c_InstanceHandle_Unknown) ==
                     ReturnCode_t::RETCODE_OK;
  }
  /// Whether the writer still holds an instance for `m`'s key.
  bool holds_instance(const Msg& m) const {
    return w_ && w_->lookup_instance(const_cast<Msg*>(&m)) != eprosima::fastrtps::rtps::c_InstanceHandle_Unknown;
  }
  int matched() const {
    eprosima::fastdds::dds::PublicationMatchedStatus s;
    w_->get_publication_matched_status(s);
    return s.current_count;
  }
  /// Waits (polling the match status, never a blind sleep) for `n` matched readers.
  bool wait_matched(int n, double timeout_s) const {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (matched() < n) {
      if (std::chrono::steady_clock::now() > end) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return true;
  }
  std::uint64_t write_failures() const { return health_ ? health_->write_failed.load() : 0; }
  /// Changes the writer's ownership strength (announced to the readers by discovery).
  bool set_strength(std::uint32_t strength) {
    if (!w_) return false;
    eprosima::fastdds::dds::DataWriterQos q;
    w_->get_qos(q);
    q.ownership_strength().value = strength;
    return w_->set_qos(q) == ReturnCode_t::RETCODE_OK;
  }
  /// The writer's handle, as a reader's SampleInfo::publication_handle names it.
  eprosima::fastrtps::rtps::InstanceHandle_t handle() const {
    return w_ ? w_->get_instance_handle() : eprosima::fastrtps::rtps::InstanceHandle_t{};
  }
  eprosima::fastdds::dds::DataWriter* get() const { return w_; }

 private:
  eprosima::fastdds::dds::DataWriter* w_ = nullptr;
  EndpointHealth* health_ = nullptr;
  int capacity_ = 0;
};

template <typename Msg>
class Reader {
 public:
  Reader() = default;
  Reader(eprosima::fastdds::dds::DataReader* r, const EndpointHealth* health) : r_(r), health_(health) {}
  /// Takes the next valid sample; false when none is waiting.
  bool take(Msg& m, eprosima::fastdds::dds::SampleInfo* info_out = nullptr) {
    eprosima::fastdds::dds::SampleInfo info;
    while (r_ && r_->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;  // disposal / unregistration notices
      if (info_out) *info_out = info;
      return true;
    }
    return false;
  }
  /// Takes the next sample, data or a notice (an instance disposed, or left without
  /// writers: info.valid_data false, `m` untouched); false when none is waiting.
  bool take_any(Msg& m, eprosima::fastdds::dds::SampleInfo& info) {
    return r_ && r_->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK;
  }
  /// Blocks until data may be available or the timeout passes.
  bool wait(double timeout_s) {
    return r_ && r_->wait_for_unread_message(eprosima::fastrtps::Duration_t(timeout_s));
  }
  int matched() const {
    eprosima::fastdds::dds::SubscriptionMatchedStatus s;
    r_->get_subscription_matched_status(s);
    return s.current_count;
  }
  /// Matched writers not known to have lost their liveliness: the alive ones, and
  /// those whose first assertion has not come yet. Fast DDS counts a writer alive
  /// only from its first liveliness message, up to an announcement period after the
  /// match; a fast lockstep run reaches its first daemon stall sooner than that.
  /// A writer that dies before asserting is caught when it is unmatched.
  int writers_not_known_dead() const {
    eprosima::fastdds::dds::LivelinessChangedStatus s;
    r_->get_liveliness_changed_status(s);
    return std::max(s.alive_count, matched() - s.not_alive_count);
  }
  std::uint64_t rejected() const { return health_ ? health_->rejected.load() : 0; }
  std::uint64_t lost() const { return health_ ? health_->lost.load() : 0; }
  eprosima::fastdds::dds::DataReader* get() const { return r_; }

 private:
  eprosima::fastdds::dds::DataReader* r_ = nullptr;
  const EndpointHealth* health_ = nullptr;
};

/// Whether a sample's writer may speak for the agent it claims (security.hpp).
enum class Origin { Granted, Refused, Unknown };

class FleetParticipant {
 public:
  /// Joins `domain_id` (0-232) with every resource limit sized for `capacity`
  /// agents (topics.hpp). Transports and discovery come from the Fast DDS XML
  /// profile named by FASTRTPS_DEFAULT_PROFILES_FILE, when set, except shared
  /// memory, which is never used (a stopped peer blocks its writers: see
  /// drop_shared_memory); the participant lease is lowered to 2 s so that dead
  /// peers are purged quickly. With
  /// `security` enabled the participant authenticates with its credentials,
  /// encrypts, and places its endpoints in the partitions of its role (security.hpp).
  /// Throws std::runtime_error when the credentials are bad (naming the file) or the
  /// participant cannot be created.
  FleetParticipant(int domain_id, const std::string& name, int capacity = kDefaultCapacity,
                   Security security = {});
  ~FleetParticipant();
  FleetParticipant(const FleetParticipant&) = delete;
  FleetParticipant& operator=(const FleetParticipant&) = delete;

  int capacity() const { return capacity_; }
  /// How the stream readers created from now on receive states and commands
  /// (StreamDelivery; Reliable unless set). Real-time programs set NewestWins.
  /// FLEET_STREAM_DELIVERY=reliable in the environment keeps them reliable (to
  /// measure the difference, docs/performance.md).
  void set_stream_delivery(StreamDelivery d);
  StreamDelivery stream_delivery() const { return streams_; }
  /// Failover: command writers created from now on have this ownership strength (every
  /// command reader is EXCLUSIVE: an agent takes the strongest writer's commands only;
  /// docs/wire-protocol.md, "Standby").
  void set_command_strength(std::uint32_t strength) { command_strength_ = strength; }
  /// Whether one of this participant's own writers wrote the sample.
  bool wrote(const eprosima::fastdds::dds::SampleInfo& info) const;

  Writer<msg::World> world_writer() { return writer<msg::World>(TopicId::World); }
  Writer<msg::AgentInfo> info_writer() { return writer<msg::AgentInfo>(TopicId::AgentInfo); }
  Writer<msg::AgentState> state_writer() { return writer<msg::AgentState>(TopicId::AgentState); }
  /// States sent best effort, volatile, newest only: matched only by readers that want
  /// no more (a real-time daemon's), never by a reliable recorder, and nothing to repair
  /// (the flood of the fault tests, fleet_bench_dds --flood).
  Writer<msg::AgentState> best_effort_state_writer();
  Writer<msg::AgentCommand> command_writer() { return writer<msg::AgentCommand>(TopicId::AgentCommand); }
  /// The writer of agent `id`'s commands: with security, a writer of its own in the
  /// agent's partition (only that agent's reader matches it, so no other agent can
  /// read its commands); without, the shared `shared` writer.
  Writer<msg::AgentCommand> command_writer_for(const std::string& id, const Writer<msg::AgentCommand>& shared);
  bool secured() const { return security_.enabled(); }
  /// Secured: remote participants refused by authentication so far (each also a
  /// rate-limited log line naming its GUID prefix).
  std::uint64_t authentication_failures() const;
  /// The Fast DDS participant, for adapters of this library that add topics of other
  /// types on the same domain (ros2_mirror.hpp).
  eprosima::fastdds::dds::DomainParticipant* native() const { return participant_; }
  /// Whether the writer of sample `info` may speak for agent `id`: always without
  /// security; with it, only when the writer's partitions (granted by its
  /// permissions) include the agent's partition.
  bool may_speak_for(const eprosima::fastdds::dds::SampleInfo& info, const std::string& id) const {
    return origin_of(info, id) == Origin::Granted;
  }
  /// The same, telling a refusal from a writer not yet discovered (its first samples
  /// can be taken before Fast DDS reports the writer's discovery).
  Origin origin_of(const eprosima::fastdds::dds::SampleInfo& info, const std::string& id) const;
  Writer<msg::GoalRequest> goal_writer() { return writer<msg::GoalRequest>(TopicId::GoalRequest); }
  Writer<msg::AgentStatus> status_writer() { return writer<msg::AgentStatus>(TopicId::AgentStatus); }
  Writer<msg::TickDiagnostics> diagnostics_writer() { return writer<msg::TickDiagnostics>(TopicId::Diagnostics); }
  Writer<msg::TaskRequest> task_request_writer() { return writer<msg::TaskRequest>(TopicId::TaskRequest); }
  Writer<msg::TaskReply> task_reply_writer() { return writer<msg::TaskReply>(TopicId::TaskReply); }
  Writer<msg::TaskStatus> task_status_writer() { return writer<msg::TaskStatus>(TopicId::TaskStatus); }
  Reader<msg::TaskRequest> task_request_reader() { return reader<msg::TaskRequest>(TopicId::TaskRequest); }
  Reader<msg::TaskReply> task_reply_reader() { return reader<msg::TaskReply>(TopicId::TaskReply); }
  Reader<msg::TaskStatus> task_status_reader() { return reader<msg::TaskStatus>(TopicId::TaskStatus); }

  Reader<msg::World> world_reader() { return reader<msg::World>(TopicId::World); }
  Reader<msg::AgentInfo> info_reader() { return reader<msg::AgentInfo>(TopicId::AgentInfo); }
  Reader<msg::AgentState> state_reader() { return reader<msg::AgentState>(TopicId::AgentState); }
  /// Every state sample of every id, for recording trajectories (unfiltered: see
  /// fleet_run.cpp; its instances are not bounded by the capacity, so made-up ids
  /// cannot crowd the fleet's agents out of it).
  Reader<msg::AgentState> state_recorder() { return reader<msg::AgentState>(TopicId::AgentState, true); }
  Reader<msg::AgentCommand> command_reader() { return reader<msg::AgentCommand>(TopicId::AgentCommand); }
  /// Commands for these agents only (a fixed id-set filter, evaluated by the
  /// daemon's writer).
  Reader<msg::AgentCommand> command_reader_for(const std::vector<std::string>& agent_ids);
  Reader<msg::AgentCommand> command_reader_for(const std::string& agent_id) {
    return command_reader_for(std::vector<std::string>{agent_id});
  }
  Reader<msg::GoalRequest> goal_reader() { return reader<msg::GoalRequest>(TopicId::GoalRequest); }
  Reader<msg::AgentStatus> status_reader() { return reader<msg::AgentStatus>(TopicId::AgentStatus); }
  /// The newest tick diagnostics of each coordinator (counters are cumulative, so
  /// a reader that skips samples loses no totals).
  Reader<msg::TickDiagnostics> diagnostics_reader() { return reader<msg::TickDiagnostics>(TopicId::Diagnostics); }

  /// Readers that see only the ids `gate` lets through, filtered in this process
  /// before a sample takes an instance of the reader (`gate` must outlive the
  /// participant). AdmitNew gives new ids a slot while the gate has room.
  Reader<msg::AgentInfo> info_reader(IdGate& gate, GateMode mode);
  Reader<msg::AgentState> state_reader(IdGate& gate);
  /// Secured daemon: agent `id`'s states alone, in its partition (only writers that
  /// its certificate is granted match) and filtered on the id at the writer, each
  /// arrival told to `arrivals` with `tag`. A reader of its own: no other writer's
  /// sample can take (or supersede) the agent's instance in it, and a swarm's writer,
  /// granted all its agents' partitions, sends each state to its own agent's reader only.
  Reader<msg::AgentState> agent_state_reader(const std::string& id, Arrivals& arrivals, int tag);
  /// Secured daemon: every agent's states, newest only, to notice a writer claiming an
  /// agent whose partition it is not granted (agent_state_reader's filter drops those
  /// samples unseen). Never a source of states to plan on.
  Reader<msg::AgentState> state_watch_reader() { return reader<msg::AgentState>(TopicId::AgentState); }
  Reader<msg::GoalRequest> goal_reader(IdGate& gate);

 private:
  template <typename Msg>
  Writer<Msg> writer(TopicId t) {
    EndpointHealth* h = new_health();
    return Writer<Msg>(make_writer(t, h), h, capacity_);
  }
  template <typename Msg>
  Reader<Msg> reader(TopicId t, bool keep_all = false) {
    EndpointHealth* h = new_health();
    return Reader<Msg>(make_reader(topics_.at(t), t, keep_all, h), h);
  }
  template <typename Msg>
  Reader<Msg> filtered(TopicId t, const std::string& filter_class, const std::string& expression, bool keep_all);
  EndpointHealth* new_health();
  /// The partitions of this participant's writers (or readers) of `t`.
  std::vector<std::string> partitions(TopicId t, bool writer) const;
  eprosima::fastdds::dds::Publisher* publisher_in(const std::vector<std::string>& partitions);
  eprosima::fastdds::dds::Subscriber* subscriber_in(const std::vector<std::string>& partitions);
  eprosima::fastdds::dds::DataWriter* make_writer(TopicId t, EndpointHealth* h);
  eprosima::fastdds::dds::DataReader* make_reader(eprosima::fastdds::dds::TopicDescription* topic, TopicId t,
                                                  bool keep_all, EndpointHealth* h);
  eprosima::fastdds::dds::DataReader* make_reader_in(const std::vector<std::string>& partitions,
                                                     eprosima::fastdds::dds::TopicDescription* topic, TopicId t,
                                                     bool keep_all, EndpointHealth* h, Arrivals* arrivals = nullptr,
                                                     int tag = 0);
  std::string register_gate(IdGate& gate, GateMode mode, TopicId t);

  struct Listeners;
  int capacity_;
  Security security_;
  StreamDelivery streams_ = StreamDelivery::Reliable;
  std::uint32_t command_strength_ = 0;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  std::map<std::vector<std::string>, eprosima::fastdds::dds::Publisher*> publishers_;  ///< by partitions
  std::map<std::vector<std::string>, eprosima::fastdds::dds::Subscriber*> subscribers_;
  std::map<TopicId, eprosima::fastdds::dds::Topic*> topics_;
  int filters_ = 0;
  IdFilterFactory filter_factory_;
  std::unique_ptr<Listeners> listeners_;
};

}  // namespace fleet::dds
