// Fuzz target: every wire type from raw CDR bytes. The first input byte picks the
// type (World, AgentInfo, AgentState, AgentCommand, GoalRequest, AgentStatus,
// TickDiagnostics); the rest is the serialized payload as a DataReader hands it to
// the generated *PubSubType::deserialize (encapsulation header first). A payload that
// deserializes must then
//   - serialize again, and read back to the same bytes (what we relay is what we read);
//   - give a stable instance key, also for ids over the IDL key bound (long_keys.cmake);
//   - agree with agent_id_of (the daemon's id gate parses the key string itself);
//   - pass the conversions into the core: world_from_msg either throws
//     std::invalid_argument or gives a world whose wall index answers queries.
// Nothing here opens a socket or creates a participant.
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "FleetMsgsPubSubTypes.h"
#include "fleet/dds/convert.hpp"
#include "fleet/dds/id_filter.hpp"
#include "fleet/dynamics/double_integrator.hpp"
#include "fuzz_check.hpp"

namespace {

using eprosima::fastrtps::rtps::InstanceHandle_t;
using eprosima::fastrtps::rtps::SerializedPayload_t;
namespace msg = fleet::msg;

template <typename PubSub, typename T>
std::vector<unsigned char> serialize(PubSub& type, T& sample) {
  SerializedPayload_t out(type.getSerializedSizeProvider(&sample)());
  FUZZ_CHECK(type.serialize(&sample, &out), "a deserialized sample does not serialize again");
  return {out.data, out.data + out.length};
}

template <typename PubSub, typename T>
bool deserialize(PubSub& type, const unsigned char* data, std::size_t size, T& sample) {
  SerializedPayload_t in(static_cast<std::uint32_t>(size == 0 ? 1 : size));
  if (size > 0) std::memcpy(in.data, data, size);
  in.length = static_cast<std::uint32_t>(size);
  return type.deserialize(&in, &sample);
}

template <typename PubSub, typename T>
InstanceHandle_t key_of(PubSub& type, T& sample, bool force_md5) {
  InstanceHandle_t h;
  FUZZ_CHECK(type.getKey(&sample, &h, force_md5), "getKey failed");
  return h;
}

// The core-side reading of each type: what the daemon, agents and launcher do with it.
void into_core(const msg::World& m) {
  fleet::WorldSpec w;
  try {
    w = fleet::dds::world_from_msg(m);
  } catch (const std::invalid_argument&) {
    return;  // refused, with its reason: fine
  }
  FUZZ_CHECK(fleet::is_finite(w.bounds.min) && fleet::is_finite(w.bounds.max), "non-finite bounds accepted");
  FUZZ_CHECK(w.walls.size() == m.walls().size(), "walls lost in conversion");
  const fleet::WallMap walls = w.wall_map();
  const fleet::Vec2 centre = 0.5 * (w.bounds.min + w.bounds.max);
  const double c = walls.clearance(centre, 1.0);
  FUZZ_CHECK(!(c > 1.0), "clearance %g beyond its range", c);
  for (const fleet::WallSpec& wall : w.walls) {
    FUZZ_CHECK(fleet::is_simple(wall.shape.vertices()), "a non-simple wall accepted");
    walls.segment_clearance(centre, wall.shape.vertices().front(), 1.0);
  }
  // And back: the daemon publishes what it loaded this way. A clockwise wall comes
  // back counter-clockwise (as the IDL asks), and from then on unchanged.
  const fleet::WorldSpec again = fleet::dds::world_from_msg(fleet::dds::world_to_msg(m.name(), w, m.control_period()));
  for (std::size_t k = 0; k < w.walls.size(); ++k)
    FUZZ_CHECK(again.walls[k].shape.vertices() == w.walls[k].shape.vertices(), "wall %zu changed over a round trip", k);
}
void into_core(const msg::AgentInfo&) {}
void into_core(const msg::AgentState& m) {
  const fleet::AgentState s{fleet::dds::from_msg(m.position()), fleet::dds::from_msg(m.velocity())};
  const fleet::msg::Vector2 back = fleet::dds::to_msg(s.position);
  const double sent[2] = {m.position().x(), m.position().y()}, got[2] = {back.x(), back.y()};
  FUZZ_CHECK(std::memcmp(sent, got, sizeof sent) == 0, "Vector2 conversion is not exact");
  FUZZ_CHECK(std::isfinite(fleet::dds::to_seconds(m.stamp())), "a stamp that is not a finite time");
}
void into_core(const msg::AgentCommand& m) { (void)fleet::dds::from_msg(m.acceleration()); }
void into_core(const msg::GoalRequest& m) { (void)fleet::dds::from_msg(m.goal()); }
void into_core(const msg::AgentStatus& m) { (void)fleet::dds::from_msg(m.pseudo_goal()); }
void into_core(const msg::TickDiagnostics&) {}

const std::string& key_string(const msg::World& m) { return m.name(); }
const std::string& key_string(const msg::TickDiagnostics& m) { return m.coordinator(); }
template <typename T>
const std::string& key_string(const T& m) { return m.agent_id(); }

template <typename PubSub, typename T>
void fuzz_one(const unsigned char* data, std::size_t size) {
  PubSub type;
  T sample;
  if (!deserialize(type, data, size, sample)) return;  // refused: what a reader drops
  const std::vector<unsigned char> bytes = serialize(type, sample);
  T again;
  FUZZ_CHECK(deserialize(type, bytes.data(), bytes.size(), again), "our own serialization is refused");
  FUZZ_CHECK(serialize(type, again) == bytes, "serialize(deserialize(bytes)) is not stable");
  if (type.m_isGetKeyDefined) {
    const InstanceHandle_t k = key_of(type, sample, false);
    FUZZ_CHECK(k == key_of(type, again, false), "the key changed over a round trip");
    FUZZ_CHECK(k == key_of(type, sample, false), "getKey is not deterministic");
    key_of(type, sample, true);
    SerializedPayload_t p(static_cast<std::uint32_t>(size == 0 ? 1 : size));
    if (size > 0) std::memcpy(p.data, data, size);
    p.length = static_cast<std::uint32_t>(size);
    if (const auto id = fleet::dds::agent_id_of(p))
      FUZZ_CHECK(*id == key_string(sample), "agent_id_of read '%s', deserialize '%s'", id->c_str(),
                 key_string(sample).c_str());
  }
  into_core(sample);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const unsigned char* payload = data + 1;
  const std::size_t n = size - 1;
  switch (data[0] % 7) {
    case 0: fuzz_one<msg::WorldPubSubType, msg::World>(payload, n); break;
    case 1: fuzz_one<msg::AgentInfoPubSubType, msg::AgentInfo>(payload, n); break;
    case 2: fuzz_one<msg::AgentStatePubSubType, msg::AgentState>(payload, n); break;
    case 3: fuzz_one<msg::AgentCommandPubSubType, msg::AgentCommand>(payload, n); break;
    case 4: fuzz_one<msg::GoalRequestPubSubType, msg::GoalRequest>(payload, n); break;
    case 5: fuzz_one<msg::AgentStatusPubSubType, msg::AgentStatus>(payload, n); break;
    case 6: fuzz_one<msg::TickDiagnosticsPubSubType, msg::TickDiagnostics>(payload, n); break;
  }
  return 0;
}
