// Round-trip tests for the fastddsgen-generated wire types in FleetMsgs.idl.
//
// Every type is serialized through its generated XPubSubType into a
// SerializedPayload_t sized by getSerializedSizeProvider, deserialized into a
// sample pre-filled with different values, and compared field by field.

#include "FleetMsgs.h"
#include "FleetMsgsPubSubTypes.h"

#include <fastdds/rtps/common/InstanceHandle.h>
#include <fastdds/rtps/common/SerializedPayload.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace {

using eprosima::fastrtps::rtps::InstanceHandle_t;
using eprosima::fastrtps::rtps::SerializedPayload_t;
using namespace fleet::msg;

constexpr uint64_t kBigTick = (uint64_t{1} << 40) + 3;

Vector2 vec(double x, double y)
{
    Vector2 v;
    v.x(x);
    v.y(y);
    return v;
}

void expectVecEq(const Vector2& expected, const Vector2& actual)
{
    EXPECT_EQ(expected.x(), actual.x());
    EXPECT_EQ(expected.y(), actual.y());
}

// Serializes `in` with PubSub, deserializes into `out` (which the caller
// pre-fills with values that differ from `in`).
template <typename PubSub, typename T>
void roundTrip(const T& in, T& out)
{
    PubSub type;
    T source = in;  // serialize() takes a non-const void*
    const uint32_t size = type.getSerializedSizeProvider(&source)();
    ASSERT_GT(size, 4u) << "size must cover encapsulation plus data";

    SerializedPayload_t payload(size);
    ASSERT_TRUE(type.serialize(&source, &payload));
    EXPECT_GT(payload.length, 4u);
    EXPECT_LE(payload.length, size);

    ASSERT_TRUE(type.deserialize(&payload, &out));
}

// Keyed types: same agent_id -> same handle regardless of the other data;
// different agent_id -> different handle.
template <typename PubSub, typename T>
void expectKeyedByAgentId(const T& a, const T& same_id_other_data, const T& other_id)
{
    ASSERT_EQ(a.agent_id(), same_id_other_data.agent_id());
    ASSERT_NE(a, same_id_other_data) << "samples must differ beyond the key";
    ASSERT_NE(a.agent_id(), other_id.agent_id());

    PubSub type;
    EXPECT_TRUE(type.m_isGetKeyDefined);

    T s1 = a;
    T s2 = same_id_other_data;
    T s3 = other_id;
    InstanceHandle_t h1;
    InstanceHandle_t h2;
    InstanceHandle_t h3;
    ASSERT_TRUE(type.getKey(&s1, &h1));
    ASSERT_TRUE(type.getKey(&s2, &h2));
    ASSERT_TRUE(type.getKey(&s3, &h3));

    EXPECT_TRUE(h1.isDefined());
    EXPECT_TRUE(h3.isDefined());
    EXPECT_EQ(h1, h2);
    EXPECT_NE(h1, h3);

    // The handle is a pure function of the key: recomputing gives the same.
    InstanceHandle_t h1_again;
    ASSERT_TRUE(type.getKey(&s1, &h1_again, true));
    EXPECT_EQ(h1, h1_again);
}

template <typename PubSub, typename T>
void expectUnkeyed(T sample)
{
    PubSub type;
    EXPECT_FALSE(type.m_isGetKeyDefined);
    InstanceHandle_t h;
    EXPECT_FALSE(type.getKey(&sample, &h));
}

std::string longReason()
{
    std::string s;
    for (int i = 0; i < 40; ++i)
    {
        s += "deadlock #" + std::to_string(i) + ": pseudo goal chosen; ";
    }
    return s;  // well over the 255 characters fastddsgen assumes for bounds
}

Wall makeWall(int index, int n_vertices)
{
    Wall w;
    for (int k = 0; k < n_vertices; ++k)
    {
        w.vertices().push_back(vec(-10.5 + index * 3.25 + k * 0.125,
                                   7.75 - index * 1.5 - k * 0.0625));
    }
    return w;
}

World makeWorld()
{
    World w;
    w.name("warehouse-north/level-2");
    w.bounds_min(vec(-25.5, -12.25));
    w.bounds_max(vec(40.0, 18.75));
    for (int i = 0; i < 5; ++i)
    {
        w.walls().push_back(makeWall(i, 3 + i));
    }
    w.control_period(0.05);
    return w;
}

void expectWorldEq(const World& expected, const World& actual)
{
    EXPECT_EQ(expected.name(), actual.name());
    expectVecEq(expected.bounds_min(), actual.bounds_min());
    expectVecEq(expected.bounds_max(), actual.bounds_max());
    EXPECT_EQ(expected.control_period(), actual.control_period());
    ASSERT_EQ(expected.walls().size(), actual.walls().size());
    for (size_t i = 0; i < expected.walls().size(); ++i)
    {
        const auto& ev = expected.walls()[i].vertices();
        const auto& av = actual.walls()[i].vertices();
        ASSERT_EQ(ev.size(), av.size()) << "wall " << i;
        for (size_t k = 0; k < ev.size(); ++k)
        {
            SCOPED_TRACE("wall " + std::to_string(i) + " vertex " + std::to_string(k));
            expectVecEq(ev[k], av[k]);
        }
    }
}

AgentStatus makeStatus()
{
    AgentStatus s;
    s.agent_id("robot-07");
    s.mode(MODE_PERTURBING);
    s.tick(kBigTick);
    s.goal(vec(-3.5, 12.125));
    s.has_pseudo_goal(true);
    s.pseudo_goal(vec(-1.0e-3, -7.0625));
    s.reason(longReason());
    return s;
}

void expectStatusEq(const AgentStatus& e, const AgentStatus& a)
{
    EXPECT_EQ(e.agent_id(), a.agent_id());
    EXPECT_EQ(e.mode(), a.mode());
    EXPECT_EQ(e.tick(), a.tick());
    expectVecEq(e.goal(), a.goal());
    EXPECT_EQ(e.has_pseudo_goal(), a.has_pseudo_goal());
    expectVecEq(e.pseudo_goal(), a.pseudo_goal());
    EXPECT_EQ(e.reason(), a.reason());
}

// ---------------------------------------------------------------- round trips

TEST(IdlRoundTrip, Vector2)
{
    const Vector2 in = vec(-1234.5678, 9.87654321e-9);
    Vector2 out = vec(1.0, 2.0);
    ASSERT_NO_FATAL_FAILURE((roundTrip<Vector2PubSubType>(in, out)));
    expectVecEq(in, out);
}

TEST(IdlRoundTrip, Time)
{
    Time in;
    in.sec(-42);
    in.nanosec(999999999u);
    Time out;
    out.sec(7);
    out.nanosec(1u);
    ASSERT_NO_FATAL_FAILURE((roundTrip<TimePubSubType>(in, out)));
    EXPECT_EQ(-42, out.sec());
    EXPECT_EQ(999999999u, out.nanosec());
}

TEST(IdlRoundTrip, AgentInfo)
{
    AgentInfo in;
    in.agent_id("robot-alpha-0001");
    in.radius(0.35);
    in.max_accel(-2.5);  // nonsensical but must survive the wire unchanged
    in.max_speed(1.75);
    AgentInfo out;
    out.agent_id("other");
    out.radius(9.0);
    out.max_accel(9.0);
    out.max_speed(9.0);
    ASSERT_NO_FATAL_FAILURE((roundTrip<AgentInfoPubSubType>(in, out)));
    EXPECT_EQ("robot-alpha-0001", out.agent_id());
    EXPECT_EQ(0.35, out.radius());
    EXPECT_EQ(-2.5, out.max_accel());
    EXPECT_EQ(1.75, out.max_speed());
}

TEST(IdlRoundTrip, AgentState)
{
    AgentState in;
    in.agent_id("robot-12");
    in.position(vec(-17.25, 3.0625));
    in.velocity(vec(0.5, -1.125));
    Time stamp;
    stamp.sec(-3);
    stamp.nanosec(123456789u);
    in.stamp(stamp);
    in.tick(kBigTick);
    AgentState out;
    out.agent_id("x");
    out.tick(5);
    ASSERT_NO_FATAL_FAILURE((roundTrip<AgentStatePubSubType>(in, out)));
    EXPECT_EQ("robot-12", out.agent_id());
    expectVecEq(in.position(), out.position());
    expectVecEq(in.velocity(), out.velocity());
    EXPECT_EQ(-3, out.stamp().sec());
    EXPECT_EQ(123456789u, out.stamp().nanosec());
    EXPECT_EQ(kBigTick, out.tick());
}

TEST(IdlRoundTrip, AgentCommand)
{
    AgentCommand in;
    in.agent_id("robot-3");
    in.acceleration(vec(-0.75, 2.5e-4));
    in.tick(std::numeric_limits<uint64_t>::max());
    in.mode(MODE_BRAKING);
    AgentCommand out;
    out.agent_id("y");
    out.tick(1);
    out.mode(MODE_IDLE);
    ASSERT_NO_FATAL_FAILURE((roundTrip<AgentCommandPubSubType>(in, out)));
    EXPECT_EQ("robot-3", out.agent_id());
    expectVecEq(in.acceleration(), out.acceleration());
    EXPECT_EQ(std::numeric_limits<uint64_t>::max(), out.tick());
    EXPECT_EQ(MODE_BRAKING, out.mode());
}

TEST(IdlRoundTrip, EveryAgentModeValue)
{
    const AgentMode modes[] = {MODE_IDLE,    MODE_NAVIGATING, MODE_PERTURBING,
                               MODE_ARRIVED, MODE_BRAKING,    MODE_STALE,
                               MODE_REJECTED};
    for (AgentMode m : modes)
    {
        SCOPED_TRACE(static_cast<int>(m));
        AgentCommand in;
        in.agent_id("robot-mode");
        in.mode(m);
        AgentCommand out;
        out.mode(m == MODE_IDLE ? MODE_REJECTED : MODE_IDLE);
        ASSERT_NO_FATAL_FAILURE((roundTrip<AgentCommandPubSubType>(in, out)));
        EXPECT_EQ(m, out.mode());
    }
    // The enumerators keep their declaration order on the wire.
    EXPECT_EQ(0, static_cast<int>(MODE_IDLE));
    EXPECT_EQ(4, static_cast<int>(MODE_BRAKING));
    EXPECT_EQ(6, static_cast<int>(MODE_REJECTED));
}

TEST(IdlRoundTrip, GoalRequest)
{
    GoalRequest in;
    in.agent_id("robot-99");
    in.request_id(0xFFFFFFF0u);
    in.goal(vec(-8.5, -0.001));
    GoalRequest out;
    out.agent_id("z");
    out.request_id(3);
    out.goal(vec(1.0, 1.0));
    ASSERT_NO_FATAL_FAILURE((roundTrip<GoalRequestPubSubType>(in, out)));
    EXPECT_EQ("robot-99", out.agent_id());
    EXPECT_EQ(0xFFFFFFF0u, out.request_id());
    expectVecEq(in.goal(), out.goal());
}

TEST(IdlRoundTrip, TaskRequestWithEveryStopItMayCarry)
{
    TaskRequest in;
    in.requester("fleet_ctl@host/123/ab");
    in.request_id(77);
    in.action(TASK_ADD);
    in.task_id("patrol-1");
    for (int k = 0; k < 100; ++k) {
        TaskStop s;
        s.position(vec(0.5 * k, -0.25 * k));
        s.dwell(k % 3);
        in.stops().push_back(s);
    }
    in.repeat(true);
    in.priority(-4);
    in.agent_id("r7");
    TaskRequest out;
    out.action(TASK_CANCEL);
    ASSERT_NO_FATAL_FAILURE((roundTrip<TaskRequestPubSubType>(in, out)));
    EXPECT_EQ(out.requester(), in.requester());
    EXPECT_EQ(out.request_id(), 77u);
    EXPECT_EQ(out.action(), TASK_ADD);
    EXPECT_EQ(out.task_id(), "patrol-1");
    ASSERT_EQ(out.stops().size(), 100u);
    expectVecEq(in.stops()[99].position(), out.stops()[99].position());
    EXPECT_EQ(out.stops()[98].dwell(), 2.0);
    EXPECT_TRUE(out.repeat());
    EXPECT_EQ(out.priority(), -4);
    EXPECT_EQ(out.agent_id(), "r7");
}

TEST(IdlRoundTrip, TaskReplyAndTaskStatus)
{
    TaskReply r;
    r.requester("feeder/1/3");
    r.request_id(9);
    r.task_id("t1");
    r.accepted(false);
    r.reason(std::string(300, 'x'));
    TaskReply r2;
    ASSERT_NO_FATAL_FAILURE((roundTrip<TaskReplyPubSubType>(r, r2)));
    EXPECT_EQ(r2.reason(), r.reason());
    EXPECT_FALSE(r2.accepted());
    TaskStatus s;
    s.task_id("t1");
    s.state(TASK_CANCELLED);
    s.agent_id("r3");
    s.stop(2);
    s.stops(3);
    s.target(vec(4.5, -1.0));
    s.laps(kBigTick);
    s.accepted_at(12.5);
    s.assigned_at(-1.0);
    s.finished_at(99.25);
    s.stalled(true);
    s.reason("unreachable from r3");
    TaskStatus s2;
    ASSERT_NO_FATAL_FAILURE((roundTrip<TaskStatusPubSubType>(s, s2)));
    EXPECT_EQ(s2.state(), TASK_CANCELLED);
    EXPECT_EQ(s2.laps(), kBigTick);
    EXPECT_EQ(s2.assigned_at(), -1.0);
    EXPECT_TRUE(s2.stalled());
    EXPECT_EQ(s2.reason(), "unreachable from r3");
    expectVecEq(s.target(), s2.target());
}

TEST(IdlRoundTrip, AgentStatusWithLongReason)
{
    const AgentStatus in = makeStatus();
    ASSERT_GT(in.reason().size(), 1000u);
    AgentStatus out;
    out.agent_id("q");
    out.mode(MODE_IDLE);
    out.reason("stale");
    ASSERT_NO_FATAL_FAILURE((roundTrip<AgentStatusPubSubType>(in, out)));
    expectStatusEq(in, out);
}

TEST(IdlRoundTrip, AgentStatusEmptyReason)
{
    AgentStatus in = makeStatus();
    in.reason("");
    in.has_pseudo_goal(false);
    in.mode(MODE_ARRIVED);
    AgentStatus out = makeStatus();  // non-empty reason that must be replaced
    ASSERT_NO_FATAL_FAILURE((roundTrip<AgentStatusPubSubType>(in, out)));
    expectStatusEq(in, out);
    EXPECT_TRUE(out.reason().empty());
}

TEST(IdlRoundTrip, Wall)
{
    const Wall in = makeWall(2, 7);
    Wall out = makeWall(0, 2);
    ASSERT_NO_FATAL_FAILURE((roundTrip<WallPubSubType>(in, out)));
    ASSERT_EQ(7u, out.vertices().size());
    for (size_t k = 0; k < in.vertices().size(); ++k)
    {
        expectVecEq(in.vertices()[k], out.vertices()[k]);
    }
}

TEST(IdlRoundTrip, WallEmpty)
{
    const Wall in;
    Wall out = makeWall(1, 4);
    ASSERT_NO_FATAL_FAILURE((roundTrip<WallPubSubType>(in, out)));
    EXPECT_TRUE(out.vertices().empty());
}

TEST(IdlRoundTrip, WorldWithSeveralWalls)
{
    const World in = makeWorld();
    World out;
    out.name("placeholder");
    out.walls().push_back(makeWall(9, 1));
    ASSERT_NO_FATAL_FAILURE((roundTrip<WorldPubSubType>(in, out)));
    ASSERT_NO_FATAL_FAILURE(expectWorldEq(in, out));
}

TEST(IdlRoundTrip, WorldEmptyNameAndWalls)
{
    World in;
    in.bounds_min(vec(-1.0, -2.0));
    in.bounds_max(vec(3.0, 4.0));
    in.control_period(0.1);
    World out = makeWorld();
    ASSERT_NO_FATAL_FAILURE((roundTrip<WorldPubSubType>(in, out)));
    ASSERT_NO_FATAL_FAILURE(expectWorldEq(in, out));
    EXPECT_TRUE(out.name().empty());
    EXPECT_TRUE(out.walls().empty());
}

TEST(IdlRoundTrip, WorldWithAnEmptyWallAmongOthers)
{
    World in = makeWorld();
    in.walls().insert(in.walls().begin() + 2, Wall());
    World out;
    ASSERT_NO_FATAL_FAILURE((roundTrip<WorldPubSubType>(in, out)));
    ASSERT_NO_FATAL_FAILURE(expectWorldEq(in, out));
    ASSERT_GT(out.walls().size(), 2u);
    EXPECT_TRUE(out.walls()[2].vertices().empty());
}

// fastddsgen sizes unbounded sequences as 100 elements for its static bound;
// a bigger world must still fit because the payload is sized per sample.
TEST(IdlRoundTrip, WorldLargerThanGeneratedBounds)
{
    World in = makeWorld();
    in.walls().clear();
    for (int i = 0; i < 150; ++i)
    {
        in.walls().push_back(makeWall(i, 4 + (i % 3) * 60));
    }
    World out;
    ASSERT_NO_FATAL_FAILURE((roundTrip<WorldPubSubType>(in, out)));
    ASSERT_NO_FATAL_FAILURE(expectWorldEq(in, out));
}

// The serialized bytes really carry the data: corrupting one byte of a
// vertex must change the deserialized value.
TEST(IdlRoundTrip, CorruptedPayloadIsDetectedByComparison)
{
    WallPubSubType type;
    Wall in = makeWall(0, 3);
    SerializedPayload_t payload(type.getSerializedSizeProvider(&in)());
    ASSERT_TRUE(type.serialize(&in, &payload));
    payload.data[payload.length - 1] ^= 0x40;  // last byte of the last double
    Wall out;
    ASSERT_TRUE(type.deserialize(&payload, &out));
    ASSERT_EQ(3u, out.vertices().size());
    EXPECT_NE(in.vertices()[2].y(), out.vertices()[2].y());
    EXPECT_EQ(in.vertices()[0].x(), out.vertices()[0].x());
}

// ------------------------------------------------------------------ keys

TEST(IdlKeys, AgentInfo)
{
    AgentInfo a;
    a.agent_id("robot-1");
    a.radius(0.3);
    AgentInfo b = a;
    b.radius(0.9);
    b.max_speed(-4.0);
    AgentInfo c = a;
    c.agent_id("robot-2");
    expectKeyedByAgentId<AgentInfoPubSubType>(a, b, c);
}

TEST(IdlKeys, AgentState)
{
    AgentState a;
    a.agent_id("robot-1");
    a.tick(1);
    AgentState b = a;
    b.tick(kBigTick);
    b.position(vec(-5.0, 6.0));
    AgentState c = a;
    c.agent_id("robot-10");
    expectKeyedByAgentId<AgentStatePubSubType>(a, b, c);
}

TEST(IdlKeys, AgentCommand)
{
    AgentCommand a;
    a.agent_id("robot-1");
    a.mode(MODE_NAVIGATING);
    AgentCommand b = a;
    b.mode(MODE_BRAKING);
    b.acceleration(vec(-2.0, 0.0));
    AgentCommand c = a;
    c.agent_id("robot-1 ");  // trailing space is a different agent
    expectKeyedByAgentId<AgentCommandPubSubType>(a, b, c);
}

TEST(IdlKeys, GoalRequest)
{
    GoalRequest a;
    a.agent_id("robot-1");
    a.request_id(1);
    GoalRequest b = a;
    b.request_id(2);
    b.goal(vec(3.0, -3.0));
    GoalRequest c = a;
    c.agent_id("");
    expectKeyedByAgentId<GoalRequestPubSubType>(a, b, c);
}

TEST(IdlKeys, AgentStatus)
{
    AgentStatus a = makeStatus();
    AgentStatus b = a;
    b.reason("");
    b.mode(MODE_STALE);
    b.tick(0);
    AgentStatus c = a;
    c.agent_id("robot-08");
    expectKeyedByAgentId<AgentStatusPubSubType>(a, b, c);
}

TEST(IdlKeys, UnkeyedTypesHaveNoKey)
{
    expectUnkeyed<Vector2PubSubType>(vec(1.0, 2.0));
    expectUnkeyed<TimePubSubType>(Time());
    expectUnkeyed<WallPubSubType>(makeWall(0, 3));
    expectUnkeyed<WorldPubSubType>(makeWorld());
}

// ------------------------------------------------------------ malformed bytes

// A sample Fast CDR refuses with BadParamException (a bad encapsulation header, a
// boolean byte other than 0 or 1) is refused by deserialize(), not thrown through the
// reader: it killed the process (idl/long_keys.cmake; tests/fuzz/regressions/wire/).
TEST(IdlMalformed, BadParamBytesAreRefusedNotThrown)
{
    AgentStatusPubSubType type;
    AgentStatus in = makeStatus();
    SerializedPayload_t payload(type.getSerializedSizeProvider(&in)());
    ASSERT_TRUE(type.serialize(&in, &payload));
    AgentStatus out;
    ASSERT_TRUE(type.deserialize(&payload, &out));
    // has_pseudo_goal follows agent_id, mode, tick and goal: find its byte by flipping it.
    SerializedPayload_t flipped(payload.max_size);
    flipped.length = payload.length;
    std::copy(payload.data, payload.data + payload.length, flipped.data);
    in.has_pseudo_goal(false);
    SerializedPayload_t off(type.getSerializedSizeProvider(&in)());
    ASSERT_TRUE(type.serialize(&in, &off));
    std::size_t at = 0;
    while (at < off.length && off.data[at] == payload.data[at]) ++at;
    ASSERT_LT(at, off.length);
    ASSERT_EQ(1, payload.data[at]);
    flipped.data[at] = 2;
    EXPECT_FALSE(type.deserialize(&flipped, &out));

    for (const unsigned char bad : {0x29, 0xff})
    {
        std::copy(payload.data, payload.data + payload.length, flipped.data);
        flipped.data[0] = bad;  // the encapsulation's first byte is always 0
        EXPECT_FALSE(type.deserialize(&flipped, &out)) << int(bad);
    }
}

}  // namespace
