#pragma once
// Content filters on agent_id (the key, first member of every keyed fleet type),
// evaluated on the serialized sample without deserializing it.
//
// * A fixed id set (`kIdSetFilterClass`): the expression lists the ids. Every
//   FleetParticipant registers the factory, so a fleet writer evaluates it for the
//   reader before sending (writer-side filtering): an agent's command reader, or a
//   swarm's for its agents, receives only its own commands.
// * An IdGate: a set that changes at run time (the daemon's admitted agents).
//   Its filter class is private to one process, so remote writers do not know it
//   and the filtering happens in the reader, before a sample takes an instance:
//   an id that has no slot can never take one from an agent that has.
#include <fastdds/dds/topic/IContentFilter.hpp>
#include <fastdds/dds/topic/IContentFilterFactory.hpp>

#include <cstdint>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <unordered_set>
#include <vector>

namespace fleet::dds {

/// Class name of the fixed id-set filter.
inline constexpr const char* kIdSetFilterClass = "FLEET_AGENT_IDS";

/// The expression of a fixed id-set filter: each id as "<length>:<bytes>", so any
/// byte may appear in an id.
std::string id_set_expression(const std::vector<std::string>& ids);
/// Inverse of id_set_expression; nullopt when malformed.
std::optional<std::vector<std::string>> parse_id_set_expression(const std::string& expression);

/// The agent_id of a serialized fleet sample (CDR, either endianness: the
/// encapsulation header, then the key string); nullopt when it cannot be read.
std::optional<std::string> agent_id_of(const eprosima::fastrtps::rtps::SerializedPayload_t& payload);

/// Longest agent id served (bytes). Fast DDS's generated key code takes at most 255.
inline constexpr std::size_t kMaxAgentIdLength = 200;

/// The agent ids a daemon serves: at most `capacity`, thread-safe (filters run on
/// Fast DDS's receive threads while the daemon's loop admits and releases).
class IdGate {
 public:
  explicit IdGate(std::size_t capacity) : capacity_(capacity) {}

  enum class Refusal {
    Unknown,  ///< no slot, and the sample cannot give it one (a state, a goal)
    Full,     ///< an announcement, but every slot is taken
    Invalid,  ///< an announcement of an empty id or one over kMaxAgentIdLength bytes
  };
  struct Refused {
    std::string id;
    Refusal why;
    std::string topic;                   ///< the filtered topic's name
    std::vector<unsigned char> payload;  ///< the refused sample, serialized (to quote it)
  };

  std::size_t capacity() const { return capacity_; }
  /// Gives `id` a slot if it has none and one is free; true when it has one now.
  /// Ids that are empty or over kMaxAgentIdLength bytes never get one.
  bool admit(const std::string& id);
  bool admitted(const std::string& id) const;
  std::size_t size() const;
  /// Notes that a sample of `id` was filtered out. Kept for take_refused(), once
  /// per id and topic, at most kMaxPending (the rest are only counted).
  void refuse(const std::string& id, Refusal why, const std::string& topic,
              const eprosima::fastrtps::rtps::SerializedPayload_t& payload);
  /// Ids refused since the last call.
  std::vector<Refused> take_refused();
  /// Samples refused so far.
  std::uint64_t refused_samples() const;

  static constexpr std::size_t kMaxPending = 256;

 private:
  mutable std::mutex m_;
  std::size_t capacity_;
  std::unordered_set<std::string> ids_;
  std::vector<Refused> pending_;
  std::set<std::pair<std::string, std::string>> pending_ids_;
  std::uint64_t refused_samples_ = 0;
};

/// How a gate filter treats an id without a slot.
enum class GateMode {
  AdmitNew,      ///< give it one if free (announcements: the way to join)
  AdmittedOnly,  ///< refuse it (states, goals of ids that never joined)
};

/// Factory for the fixed id-set class and, under their own names, gate filters.
class IdFilterFactory : public eprosima::fastdds::dds::IContentFilterFactory {
 public:
  /// Registers a gate filter for `topic` under a class name private to this
  /// process; returns that name.
  std::string add_gate(IdGate* gate, GateMode mode, const std::string& topic);

  ReturnCode_t create_content_filter(const char* filter_class_name, const char* type_name,
                                     const eprosima::fastdds::dds::TopicDataType* data_type,
                                     const char* filter_expression, const ParameterSeq& filter_parameters,
                                     eprosima::fastdds::dds::IContentFilter*& filter_instance) override;
  ReturnCode_t delete_content_filter(const char* filter_class_name,
                                     eprosima::fastdds::dds::IContentFilter* filter_instance) override;

 private:
  struct GateClass {
    std::string name;
    IdGate* gate;
    GateMode mode;
    std::string topic;
  };
  std::mutex m_;
  std::vector<GateClass> gates_;
};

}  // namespace fleet::dds
