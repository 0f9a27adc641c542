// The agent_id content filters of fleet_dds, without any DDS traffic: the id-set
// expression, reading the key from serialized samples, the daemon's id gate.
#include <gtest/gtest.h>

#include "FleetMsgsPubSubTypes.h"
#include "fleet/dds/id_filter.hpp"

using namespace fleet;
using eprosima::fastrtps::rtps::SerializedPayload_t;

namespace {
template <typename Msg, typename PubSub>
SerializedPayload_t serialized(Msg m) {
  PubSub type;
  SerializedPayload_t p(type.getSerializedSizeProvider(&m)());
  EXPECT_TRUE(type.serialize(&m, &p));
  return p;
}
}  // namespace

TEST(IdFilter, ExpressionRoundTripsAnyBytes) {
  const std::vector<std::string> ids{"a", "r12", "with:colon", "12:34", std::string("nul\0byte", 8), ""};
  const auto back = dds::parse_id_set_expression(dds::id_set_expression(ids));
  ASSERT_TRUE(back);
  EXPECT_EQ(*back, ids);
  EXPECT_FALSE(dds::parse_id_set_expression("3:ab"));   // shorter than its length
  EXPECT_FALSE(dds::parse_id_set_expression("x:ab"));   // no length
  EXPECT_TRUE(dds::parse_id_set_expression("")->empty());
}

TEST(IdFilter, ReadsTheKeyOfEveryKeyedType) {
  msg::AgentState st;
  st.agent_id("robot-7");
  st.tick(42);
  EXPECT_EQ(dds::agent_id_of(serialized<msg::AgentState, msg::AgentStatePubSubType>(st)), "robot-7");
  msg::AgentCommand c;
  c.agent_id("c");
  EXPECT_EQ(dds::agent_id_of(serialized<msg::AgentCommand, msg::AgentCommandPubSubType>(c)), "c");
  msg::GoalRequest g;
  g.agent_id(std::string(200, 'g'));
  EXPECT_EQ(dds::agent_id_of(serialized<msg::GoalRequest, msg::GoalRequestPubSubType>(g)), std::string(200, 'g'));
}

TEST(IdFilter, BigEndianAndMalformedPayloads) {
  // CDR big endian: 00 00 00 00, length 3 (with the NUL), "ab\0".
  SerializedPayload_t p(16);
  const unsigned char be[] = {0, 0, 0, 0, 0, 0, 0, 3, 'a', 'b', 0, 0};
  std::copy(std::begin(be), std::end(be), p.data);
  p.length = sizeof be;
  EXPECT_EQ(dds::agent_id_of(p), "ab");
  p.data[10] = 'x';  // no terminating NUL
  EXPECT_FALSE(dds::agent_id_of(p));
  p.data[7] = 200;  // longer than the payload
  EXPECT_FALSE(dds::agent_id_of(p));
  p.length = 6;  // too short for a key
  EXPECT_FALSE(dds::agent_id_of(p));
}

TEST(IdGate, ScenarioSlotsFirstThenJoinersUntilFull) {
  dds::IdGate gate(3);
  EXPECT_TRUE(gate.admit("a"));
  EXPECT_TRUE(gate.admit("b"));
  EXPECT_TRUE(gate.admit("a"));  // already has one
  EXPECT_TRUE(gate.admit("joiner"));
  EXPECT_FALSE(gate.admit("late"));
  EXPECT_FALSE(gate.admit(""));
  EXPECT_FALSE(gate.admit(std::string(dds::kMaxAgentIdLength + 1, 'x')));
  EXPECT_EQ(gate.size(), 3u);
  EXPECT_TRUE(gate.admitted("joiner"));
  EXPECT_FALSE(gate.admitted("late"));
}

TEST(IdGate, RefusalsAreReportedOncePerIdAndTopicAndBounded) {
  dds::IdGate gate(1);
  SerializedPayload_t p(8);
  for (int k = 0; k < 5; ++k) gate.refuse("ghost", dds::IdGate::Refusal::Unknown, "fleet/agent_state", p);
  gate.refuse("ghost", dds::IdGate::Refusal::Unknown, "fleet/goal_request", p);
  auto r = gate.take_refused();
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].topic, "fleet/agent_state");
  EXPECT_EQ(gate.refused_samples(), 6u);
  EXPECT_TRUE(gate.take_refused().empty());
  for (std::size_t k = 0; k < dds::IdGate::kMaxPending + 10; ++k)
    gate.refuse("g" + std::to_string(k), dds::IdGate::Refusal::Full, "fleet/agent_info", p);
  EXPECT_EQ(gate.take_refused().size(), dds::IdGate::kMaxPending);  // the rest only counted
  EXPECT_EQ(gate.refused_samples(), 6u + dds::IdGate::kMaxPending + 10);
}
