#include "fleet/dds/fleet_participant.hpp"

#include <algorithm>
#include <cstdlib>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/UDPv6TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <spdlog/spdlog.h>

#include <deque>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "FleetMsgsPubSubTypes.h"
#include "FleetMsgsTypeObject.h"
#include "unicast_first_transport.hpp"

namespace fleet::dds {

namespace edds = eprosima::fastdds::dds;

namespace {

// Issue 13: Fast DDS 2.9 aborts (OutputTrafficManager assertion) when a writer matches a
// reader whose unicast locator it never opened because two multicast peers' readers share a
// multicast locator; see unicast_first_transport.hpp. Every UDP transport of the profile is
// wrapped so that writers select readers' unicast locators.
void select_unicast_first(edds::DomainParticipantQos& qos) {
  namespace frtps = eprosima::fastdds::rtps;
  for (auto& d : qos.transport().user_transports)
    if (std::dynamic_pointer_cast<frtps::UDPv4TransportDescriptor>(d) ||
        std::dynamic_pointer_cast<frtps::UDPv6TransportDescriptor>(d))
      d = std::make_shared<UnicastFirstTransportDescriptor>(d);
}

// A process stopped while one of its threads holds the lock of its shared-memory port
// queue (SIGSTOP, Ctrl-Z, a debugger, a paused container) blocks every writer that pushes
// into that queue for as long as it stays stopped: Fast DDS 2.9's shared-memory transport
// takes the peer port's mutex without a timeout (SharedMemGlobal::Port::try_push). A
// stopped agent froze the daemon's loop, and with it the commands of every other agent, in
// about one run of six of DdsTest.AnAgentHeldStaleInLockstepRejoinsAndArrives. So no fleet
// participant uses shared memory, whatever the profile says; on one host UDP on the
// loopback interface measured the same latency (docs/remote-hosts.md, "Transports").
// Returns whether the profile itself named a shared-memory transport.
bool drop_shared_memory(edds::DomainParticipantQos& qos) {
  namespace frtps = eprosima::fastdds::rtps;
  auto& transports = qos.transport().user_transports;
  const std::size_t before = transports.size();
  transports.erase(std::remove_if(transports.begin(), transports.end(),
                                  [](const std::shared_ptr<frtps::TransportDescriptorInterface>& d) {
                                    return std::dynamic_pointer_cast<frtps::SharedMemTransportDescriptor>(d) != nullptr;
                                  }),
                   transports.end());
  const bool named = transports.size() != before;
  if (qos.transport().use_builtin_transports) {  // Fast DDS's builtin pair: UDPv4 and shared memory
    qos.transport().use_builtin_transports = false;
    transports.push_back(std::make_shared<frtps::UDPv4TransportDescriptor>());
  }
  if (transports.empty())
    throw std::runtime_error("the Fast DDS profile (FASTRTPS_DEFAULT_PROFILES_FILE) has no transport but shared "
                             "memory, which fleet programs do not use (docs/remote-hosts.md, \"Transports\"): add a "
                             "UDPv4 transport, as deploy/fastdds/local_host.xml has");
  return named;
}

edds::TypeSupport type_of(TopicId t) {
  switch (t) {
    case TopicId::World: return edds::TypeSupport(new msg::WorldPubSubType());
    case TopicId::AgentInfo: return edds::TypeSupport(new msg::AgentInfoPubSubType());
    case TopicId::AgentState: return edds::TypeSupport(new msg::AgentStatePubSubType());
    case TopicId::AgentCommand: return edds::TypeSupport(new msg::AgentCommandPubSubType());
    case TopicId::GoalRequest: return edds::TypeSupport(new msg::GoalRequestPubSubType());
    case TopicId::AgentStatus: return edds::TypeSupport(new msg::AgentStatusPubSubType());
    case TopicId::Diagnostics: return edds::TypeSupport(new msg::TickDiagnosticsPubSubType());
    case TopicId::TaskRequest: return edds::TypeSupport(new msg::TaskRequestPubSubType());
    case TopicId::TaskReply: return edds::TypeSupport(new msg::TaskReplyPubSubType());
    case TopicId::TaskStatus: return edds::TypeSupport(new msg::TaskStatusPubSubType());
  }
  throw std::logic_error("unknown topic");
}

/// At most one line per second per caller: a full history rejects samples at the
/// stream's rate, and the count in the next line says how many followed.
class RateLimit {
 public:
  bool ready() {
    const auto now = std::chrono::steady_clock::now();
    std::lock_guard<std::mutex> lock(m_);
    if (now < next_) return false;
    next_ = now + std::chrono::seconds(1);
    return true;
  }

 private:
  std::mutex m_;
  std::chrono::steady_clock::time_point next_{};
};

const char* reason_of(edds::SampleRejectedStatusKind k) {
  switch (k) {
    case edds::REJECTED_BY_INSTANCES_LIMIT: return "instance limit (one per agent)";
    case edds::REJECTED_BY_SAMPLES_LIMIT: return "sample limit";
    case edds::REJECTED_BY_SAMPLES_PER_INSTANCE_LIMIT: return "per-instance sample limit";
    default: return "not rejected";
  }
}

/// Counts and logs what the resource limits of one reader did (and, with
/// `arrivals`, says when data arrives).
class ReaderHealthListener : public edds::DataReaderListener {
 public:
  ReaderHealthListener(EndpointHealth* h, std::string topic, bool keep_all, int capacity, Arrivals* arrivals,
                       int tag)
      : h_(h), topic_(std::move(topic)), keep_all_(keep_all), capacity_(capacity), arrivals_(arrivals), tag_(tag) {}

  void on_data_available(edds::DataReader*) override {
    if (arrivals_) arrivals_->notify(tag_);
  }

  void on_sample_rejected(edds::DataReader*, const edds::SampleRejectedStatus& s) override {
    h_->rejected = static_cast<std::uint64_t>(s.total_count);
    if (log_.ready())
      spdlog::warn("{}: {} samples rejected so far by a full reader history ({}; limits sized for "
                   "--capacity {}); reliability re-sends them once the reader has room",
                   topic_, s.total_count, reason_of(s.last_reason), capacity_);
  }
  void on_sample_lost(edds::DataReader*, const edds::SampleLostStatus& s) override {
    h_->lost = static_cast<std::uint64_t>(s.total_count);
    // A keep-last reader loses superseded samples by design; a recorder (keep
    // all) must not lose any.
    if (keep_all_ && log_.ready())
      spdlog::warn("{}: {} samples lost so far by a recorder (the writers no longer had them)", topic_,
                   s.total_count);
  }

 private:
  EndpointHealth* h_;
  std::string topic_;
  bool keep_all_;
  int capacity_;
  Arrivals* arrivals_;
  int tag_;
  RateLimit log_;
};

/// Counts discovered participants, to say when the participant limit is reached
/// (Fast DDS then ignores further processes of the domain without a word); with
/// security, remembers the partitions of the agents' info and state writers, which
/// access control granted them, to check whose samples they may carry.
class ParticipantCounter : public edds::DomainParticipantListener {
 public:
  ParticipantCounter(std::string name, int limit, bool track_writers)
      : name_(std::move(name)), limit_(limit), track_writers_(track_writers) {}

  void on_publisher_discovery(edds::DomainParticipant*, eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    using Info = eprosima::fastrtps::rtps::WriterDiscoveryInfo;
    if (!track_writers_) return;
    const std::string topic = info.info.topicName().to_string();
    if (topic != topic_name(TopicId::AgentState) && topic != topic_name(TopicId::AgentInfo)) return;
    std::lock_guard<std::mutex> lock(m_);
    if (info.status == Info::REMOVED_WRITER) {
      writers_.erase(info.info.guid());
      return;
    }
    writers_[info.info.guid()] = info.info.m_qos.m_partition.names();
  }
  /// Whether remote writer `guid` was admitted with `partition` among its partitions
  /// (asked for every state sample: no copy).
  Origin origin(const eprosima::fastrtps::rtps::GUID_t& guid, const std::string& partition) const {
    std::lock_guard<std::mutex> lock(m_);
    const auto it = writers_.find(guid);
    if (it == writers_.end()) return Origin::Unknown;
    const auto& names = it->second;
    return std::find(names.begin(), names.end(), partition) != names.end() ? Origin::Granted : Origin::Refused;
  }
  void on_participant_discovery(edds::DomainParticipant*,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    using Info = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
    if (info.status == Info::DISCOVERED_PARTICIPANT) {
      if (++count_ >= limit_)
        spdlog::warn("{}: {} remote participants discovered, the limit for this capacity; further "
                     "processes on the domain are ignored (raise --capacity)",
                     name_, count_.load());
    } else if (info.status == Info::REMOVED_PARTICIPANT || info.status == Info::DROPPED_PARTICIPANT) {
      --count_;
      // A peer that left without a word (killed, stopped, or starved past the lease):
      // its endpoints are unmatched now and matched again if it speaks.
      if (info.status == Info::DROPPED_PARTICIPANT)
        spdlog::warn("{}: participant '{}' dropped: nothing heard from it for its {:.1f} s lease", name_,
                     info.info.m_participantName.to_string(), kParticipantLeaseSeconds);
    }
  }

#if HAVE_SECURITY
  // A remote participant that could not authenticate (no certificate, another CA's, a
  // failed handshake) matches nothing of ours; without this line it left no trace.
  void onParticipantAuthentication(edds::DomainParticipant*,
                                   eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override {
    using Info = eprosima::fastrtps::rtps::ParticipantAuthenticationInfo;
    if (info.status != Info::UNAUTHORIZED_PARTICIPANT) return;
    const std::uint64_t n = ++auth_failures_;
    if (!auth_log_.ready()) return;
    std::ostringstream guid;
    guid << info.guid.guidPrefix;
    spdlog::warn("{}: participant {} failed authentication (no certificate of this fleet's CA, or its handshake "
                 "failed): it is ignored; {} such failure{} so far",
                 name_, guid.str(), n, n == 1 ? "" : "s");
  }
#endif
  std::uint64_t authentication_failures() const { return auth_failures_.load(); }

 private:
  std::string name_;
  int limit_;
  bool track_writers_;
  std::atomic<int> count_{0};
  std::atomic<std::uint64_t> auth_failures_{0};
  RateLimit auth_log_;
  mutable std::mutex m_;
  std::map<eprosima::fastrtps::rtps::GUID_t, std::vector<std::string>> writers_;
};

}  // namespace

struct FleetParticipant::Listeners {
  std::deque<EndpointHealth> health;  // stable addresses
  std::vector<std::unique_ptr<ReaderHealthListener>> readers;
  std::unique_ptr<ParticipantCounter> participants;
};

namespace detail {
bool write_sample(edds::DataWriter* w, void* sample, EndpointHealth* health, int capacity) {
  // The overload with a handle returns why a write failed (the other, a bool).
  const ReturnCode_t rc = w->write(sample, eprosima::fastrtps::rtps::c_InstanceHandle_Unknown);
  if (rc == ReturnCode_t::RETCODE_OK) return true;
  static RateLimit log;
  const std::uint64_t n = health ? ++health->write_failed : 0;
  if (log.ready())
    spdlog::warn("{}: write failed (return code {}), {} failures so far; a full writer history (limits "
                 "sized for --capacity {}) or a deleted writer",
                 w->get_topic()->get_name(), rc(), n, capacity);
  return false;
}
}  // namespace detail

FleetParticipant::FleetParticipant(int domain_id, const std::string& name, int capacity, Security security)
    : capacity_(capacity), security_(std::move(security)), listeners_(std::make_unique<Listeners>()) {
  if (domain_id < 0 || domain_id > 232)
    throw std::runtime_error("DDS domain id must be 0-232, got " + std::to_string(domain_id));
  if (capacity < 1 || capacity > kMaxCapacity)
    throw std::runtime_error("capacity must be 1-" + std::to_string(kMaxCapacity) + " agents, got " +
                             std::to_string(capacity));
  static const bool registered = [] {
    registerFleetMsgsTypes();  // TypeObjects, for the SQL content filter of foreign tools
    return true;
  }();
  (void)registered;
  auto* factory = edds::DomainParticipantFactory::get_instance();
  // The factory reads FASTRTPS_DEFAULT_PROFILES_FILE lazily: load it now, or the
  // default QoS copied below would not include the XML default profile.
  factory->load_profiles();
  edds::DomainParticipantQos qos = factory->get_default_participant_qos();
  if (drop_shared_memory(qos))
    spdlog::info("{}: the profile's shared-memory transport is not used (a stopped peer process would block "
                 "our writers); UDP carries same-host traffic", name);
  select_unicast_first(qos);
  qos.name(name);
  auto& discovery = qos.wire_protocol().builtin.discovery_config;
  discovery.leaseDuration = eprosima::fastrtps::Duration_t(kParticipantLeaseSeconds);
  discovery.leaseDuration_announcementperiod = eprosima::fastrtps::Duration_t(kLeaseAnnouncement);
  size_participant(qos, capacity_);
  check_credentials(security_);
  apply_security(qos, security_);
  listeners_->participants = std::make_unique<ParticipantCounter>(name, max_participants(capacity_),
                                                                  security_.enabled());
  participant_ = factory->create_participant(domain_id, qos, listeners_->participants.get(), edds::StatusMask::none());
  if (!participant_ && security_.enabled())
    throw std::runtime_error("DDS Security refused the credentials of identity '" + security_.identity + "' in " +
                             security_.dir + " on domain " + std::to_string(domain_id) +
                             " (Fast DDS's error above says why; the governance and permissions must cover the domain)");
  if (!participant_) throw std::runtime_error("cannot create a DDS participant on domain " + std::to_string(domain_id));
  if (!security_.enabled()) {  // once per process, however many participants it makes
    static std::once_flag said;
    std::call_once(said, [&] {
      spdlog::warn("{}: DDS Security is off: any process that joins domain {} can read this fleet and command its "
                   "robots (--security: docs/security.md)",
                   name, domain_id);
    });
  }
  // Every fleet participant can evaluate id-set filters, so a writer filters for
  // its readers (an agent gets only its own commands).
  participant_->register_content_filter_factory(kIdSetFilterClass, &filter_factory_);
  for (const auto t : {TopicId::World, TopicId::AgentInfo, TopicId::AgentState, TopicId::AgentCommand,
                       TopicId::GoalRequest, TopicId::AgentStatus, TopicId::Diagnostics, TopicId::TaskRequest,
                       TopicId::TaskReply, TopicId::TaskStatus}) {
    edds::TypeSupport type = type_of(t);
    // No XTypes TypeInformation (PID 0x75) in endpoint announcements: Cyclone DDS 0.10
    // rejects Fast DDS 2.9's encoding of it and with it the whole endpoint, and nothing
    // here needs it (types match by name; the id-set filter is this library's own).
    type->auto_fill_type_information(false);
    type.register_type(participant_);
    topics_[t] = participant_->create_topic(topic_name(t), type.get_type_name(), edds::TOPIC_QOS_DEFAULT);
    if (!topics_[t]) throw std::runtime_error(std::string("cannot create topic ") + topic_name(t));
  }
}

FleetParticipant::~FleetParticipant() {
  if (!participant_) return;
  participant_->delete_contained_entities();
  edds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

void FleetParticipant::set_stream_delivery(StreamDelivery d) {
  const char* forced = std::getenv("FLEET_STREAM_DELIVERY");
  streams_ = forced && std::string(forced) == "reliable" ? StreamDelivery::Reliable : d;
}

EndpointHealth* FleetParticipant::new_health() { return &listeners_->health.emplace_back(); }

std::vector<std::string> FleetParticipant::partitions(TopicId t, bool writer) const {
  if (!security_.enabled()) return {};
  const bool per_agent = t == TopicId::AgentInfo || t == TopicId::AgentState;
  switch (security_.role) {
    case Role::Daemon:
      // A standby reads every agent's commands too (each in the agent's partition).
      if ((per_agent || t == TopicId::AgentCommand) && !writer) return {kEveryAgentPartition};
      if (t == TopicId::AgentCommand && writer)
        throw std::logic_error("a secured daemon writes each agent's commands with command_writer_for");
      return {};
    case Role::Agents:
      if ((per_agent && writer) || (t == TopicId::AgentCommand && !writer)) {
        std::vector<std::string> own;
        for (const std::string& id : security_.agents) own.push_back(agent_partition(id));
        return own;
      }
      return {};
    case Role::Operator:
      if (per_agent && !writer) return {kEveryAgentPartition};
      return {};
  }
  return {};
}

edds::Publisher* FleetParticipant::publisher_in(const std::vector<std::string>& names) {
  auto& p = publishers_[names];
  if (p) return p;
  edds::PublisherQos qos = edds::PUBLISHER_QOS_DEFAULT;
  for (const std::string& n : names) qos.partition().push_back(n.c_str());
  p = participant_->create_publisher(qos);
  if (!p) throw std::runtime_error("cannot create a DDS publisher");
  return p;
}

edds::Subscriber* FleetParticipant::subscriber_in(const std::vector<std::string>& names) {
  auto& s = subscribers_[names];
  if (s) return s;
  edds::SubscriberQos qos = edds::SUBSCRIBER_QOS_DEFAULT;
  for (const std::string& n : names) qos.partition().push_back(n.c_str());
  s = participant_->create_subscriber(qos);
  if (!s) throw std::runtime_error("cannot create a DDS subscriber");
  return s;
}

edds::DataWriter* FleetParticipant::make_writer(TopicId t, EndpointHealth*) {
  edds::DataWriterQos qos = writer_qos(t, capacity_);
  if (t == TopicId::AgentCommand) qos.ownership_strength().value = command_strength_;
  auto* w = publisher_in(partitions(t, true))->create_datawriter(topics_.at(t), qos);
  if (!w && security_.enabled())
    throw std::runtime_error(std::string("DDS Security: identity '") + security_.identity + "' may not publish " +
                             topic_name(t) + " here (its permissions)");
  if (!w) throw std::runtime_error(std::string("cannot create a writer on ") + topic_name(t));
  return w;
}

Writer<msg::AgentState> FleetParticipant::best_effort_state_writer() {
  EndpointHealth* h = new_health();
  edds::DataWriterQos qos = writer_qos(TopicId::AgentState, capacity_);
  qos.reliability().kind = edds::BEST_EFFORT_RELIABILITY_QOS;
  qos.durability().kind = edds::VOLATILE_DURABILITY_QOS;
  qos.history().depth = 1;
  qos.resource_limits().max_samples_per_instance = 1;
  qos.resource_limits().max_samples = qos.resource_limits().max_instances;
  qos.resource_limits().allocated_samples = std::min(qos.resource_limits().max_samples, 100);
  auto* w = publisher_in(partitions(TopicId::AgentState, true))->create_datawriter(topics_.at(TopicId::AgentState), qos);
  if (!w) throw std::runtime_error("cannot create a best-effort state writer");
  return Writer<msg::AgentState>(w, h, capacity_);
}

Writer<msg::AgentCommand> FleetParticipant::command_writer_for(const std::string& id,
                                                               const Writer<msg::AgentCommand>& shared) {
  if (!security_.enabled()) return shared;
  if (!securable_id(id)) return {};  // no partition can name it; such an agent was refused
  EndpointHealth* h = new_health();
  // One instance: this writer only ever carries agent `id`'s commands.
  edds::DataWriterQos qos = writer_qos(TopicId::AgentCommand, 1);
  qos.ownership_strength().value = command_strength_;
  auto* w = publisher_in({agent_partition(id)})->create_datawriter(topics_.at(TopicId::AgentCommand), qos);
  if (!w)
    throw std::runtime_error("DDS Security: identity '" + security_.identity + "' may not publish commands for '" +
                             id + "' (its permissions)");
  return Writer<msg::AgentCommand>(w, h, 1);
}

std::uint64_t FleetParticipant::authentication_failures() const {
  return listeners_->participants->authentication_failures();
}

bool FleetParticipant::wrote(const edds::SampleInfo& info) const {
  return participant_ && info.sample_identity.writer_guid().guidPrefix == participant_->guid().guidPrefix;
}

Origin FleetParticipant::origin_of(const edds::SampleInfo& info, const std::string& id) const {
  if (!security_.enabled()) return Origin::Granted;
  // Access control admitted the writer with its partitions: its certificate is
  // granted each of them (an agent's only its own; a swarm's, its agents').
  return listeners_->participants->origin(eprosima::fastrtps::rtps::iHandle2GUID(info.publication_handle),
                                          agent_partition(id));
}

void Arrivals::notify(int tag) {
  {
    std::lock_guard<std::mutex> lock(m_);
    const auto i = static_cast<std::size_t>(tag);
    if (pending_.size() <= i) pending_.resize(i + 1, false);
    if (!pending_[i]) {
      pending_[i] = true;
      tags_.push_back(tag);
    }
  }
  cv_.notify_one();
}

bool Arrivals::wait(double timeout_s) {
  std::unique_lock<std::mutex> lock(m_);
  return cv_.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] { return !tags_.empty(); });
}

std::vector<int> Arrivals::take() {
  std::lock_guard<std::mutex> lock(m_);
  std::vector<int> out;
  out.swap(tags_);
  for (int t : out) pending_[static_cast<std::size_t>(t)] = false;
  return out;
}

edds::DataReader* FleetParticipant::make_reader(edds::TopicDescription* topic, TopicId t, bool keep_all,
                                                EndpointHealth* h) {
  return make_reader_in(partitions(t, false), topic, t, keep_all, h);
}

edds::DataReader* FleetParticipant::make_reader_in(const std::vector<std::string>& names,
                                                   edds::TopicDescription* topic, TopicId t, bool keep_all,
                                                   EndpointHealth* h, Arrivals* arrivals, int tag) {
  listeners_->readers.push_back(
      std::make_unique<ReaderHealthListener>(h, topic_name(t), keep_all, capacity_, arrivals, tag));
  edds::StatusMask mask =
      edds::StatusMask::sample_rejected() << edds::StatusMask::sample_lost() << edds::StatusMask::liveliness_changed();
  if (arrivals) mask << edds::StatusMask::data_available();
  edds::DataReaderQos qos = keep_all ? recorder_qos(t, capacity_) : reader_qos(t, capacity_, streams_);
  // A per-agent reader holds one agent's instance. Its instance limit stays the
  // fleet's: the agent's own writers may add others (refused on take), and a limit
  // of one would let the first of them lock the agent's own instance out. Only the
  // preallocation shrinks (one reader per agent).
  if (arrivals) qos.resource_limits().allocated_samples = 2;
  auto* r = subscriber_in(names)
                ->create_datareader(topic, qos,
                                    listeners_->readers.back().get(), mask);
  if (!r && security_.enabled())
    throw std::runtime_error(std::string("DDS Security: identity '") + security_.identity + "' may not read " +
                             topic_name(t) + " here (its permissions)");
  if (!r) throw std::runtime_error(std::string("cannot create a reader on ") + topic_name(t));
  return r;
}

template <typename Msg>
Reader<Msg> FleetParticipant::filtered(TopicId t, const std::string& filter_class, const std::string& expression,
                                       bool keep_all) {
  auto* topic = participant_->create_contentfilteredtopic(
      std::string(topic_name(t)) + "/filtered_" + std::to_string(filters_++), topics_.at(t), expression, {},
      filter_class.c_str());
  if (!topic) throw std::runtime_error(std::string("cannot create a filtered topic on ") + topic_name(t));
  EndpointHealth* h = new_health();
  return Reader<Msg>(make_reader(topic, t, keep_all, h), h);
}

std::string FleetParticipant::register_gate(IdGate& gate, GateMode mode, TopicId t) {
  const std::string name = filter_factory_.add_gate(&gate, mode, topic_name(t));
  if (participant_->register_content_filter_factory(name.c_str(), &filter_factory_) != ReturnCode_t::RETCODE_OK)
    throw std::runtime_error("cannot register the content filter " + name);
  return name;
}

Reader<msg::AgentCommand> FleetParticipant::command_reader_for(const std::vector<std::string>& agent_ids) {
  // Secured, the partitions select: only these agents' command writers match (and a
  // content filter there lost a run's first samples, as the recorder's did).
  if (security_.enabled()) return reader<msg::AgentCommand>(TopicId::AgentCommand);
  return filtered<msg::AgentCommand>(TopicId::AgentCommand, kIdSetFilterClass, id_set_expression(agent_ids), false);
}

Reader<msg::AgentState> FleetParticipant::agent_state_reader(const std::string& id, Arrivals& arrivals, int tag) {
  if (!security_.enabled()) throw std::logic_error("agent_state_reader: per-agent state readers need security");
  // Unfiltered, a swarm's writer (granted the partitions of its 50 agents) delivered each
  // of its states to the 50 readers: 50 decryptions a state, and 49 of them taken for an
  // impostor's (the secured 200-agent fleet went stale).
  auto* topic = participant_->create_contentfilteredtopic(
      std::string(topic_name(TopicId::AgentState)) + "/filtered_" + std::to_string(filters_++),
      topics_.at(TopicId::AgentState), id_set_expression({id}), {}, kIdSetFilterClass);
  if (!topic) throw std::runtime_error("cannot create the filtered state topic of agent " + id);
  EndpointHealth* h = new_health();
  return Reader<msg::AgentState>(
      make_reader_in({agent_partition(id)}, topic, TopicId::AgentState, false, h, &arrivals, tag), h);
}

Reader<msg::AgentInfo> FleetParticipant::info_reader(IdGate& gate, GateMode mode) {
  return filtered<msg::AgentInfo>(TopicId::AgentInfo, register_gate(gate, mode, TopicId::AgentInfo), "gate", false);
}

Reader<msg::AgentState> FleetParticipant::state_reader(IdGate& gate) {
  const std::string filter = register_gate(gate, GateMode::AdmittedOnly, TopicId::AgentState);
  return filtered<msg::AgentState>(TopicId::AgentState, filter, "gate", false);
}

Reader<msg::GoalRequest> FleetParticipant::goal_reader(IdGate& gate) {
  const std::string filter = register_gate(gate, GateMode::AdmittedOnly, TopicId::GoalRequest);
  return filtered<msg::GoalRequest>(TopicId::GoalRequest, filter, "gate", false);
}

}  // namespace fleet::dds
