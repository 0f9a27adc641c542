// fleet_daemon --ros2-names at the wire level: a plain Fast DDS participant (what
// rmw_fastrtps is underneath a ROS 2 node) subscribes by ROS 2's conventions, topic
// "rt/fleet/agent_state" and type "fleet_msgs::msg::dds_::AgentState_", keyless, and
// must see the daemon's writers announced with exactly those names and get the same
// states the fleet's own topics carry. Domain 126. There is no ROS 2 on these
// machines: `ros2 topic echo` itself is not run (docs/interop.md).
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <map>
#include <mutex>
#include <set>

#include "FleetRos2Wire.h"
#include "FleetRos2WirePubSubTypes.h"
#include "dds_test_support.hpp"
#include "fleet/dds/ros2_mirror.hpp"

using namespace fleet;
using namespace fleet::test;
namespace edds = eprosima::fastdds::dds;
namespace r2 = fleet_msgs::msg::dds_;

namespace {

/// The writers other participants announce: topic -> (type name, keyed).
struct WriterLog : edds::DomainParticipantListener {
  void on_publisher_discovery(edds::DomainParticipant*, eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    if (info.status != eprosima::fastrtps::rtps::WriterDiscoveryInfo::DISCOVERED_WRITER) return;
    std::lock_guard<std::mutex> lock(m);
    writers[info.info.topicName().to_string()] = {info.info.typeName().to_string(),
                                                  info.info.topicKind() == eprosima::fastrtps::rtps::WITH_KEY};
  }
  std::mutex m;
  std::map<std::string, std::pair<std::string, bool>> writers;
};

/// A ROS 2 style subscriber: keyless reliable volatile readers of the mirrored topics.
struct Ros2Subscriber {
  explicit Ros2Subscriber(int domain) {
    auto* factory = edds::DomainParticipantFactory::get_instance();
    factory->load_profiles();
    participant = factory->create_participant(domain, factory->get_default_participant_qos(), &log,
                                              edds::StatusMask::none());
    if (!participant) return;
    sub = participant->create_subscriber(edds::SUBSCRIBER_QOS_DEFAULT);
    states = reader(fleet::dds::TopicId::AgentState, new r2::AgentState_PubSubType());
    statuses = reader(fleet::dds::TopicId::AgentStatus, new r2::AgentStatus_PubSubType());
    commands = reader(fleet::dds::TopicId::AgentCommand, new r2::AgentCommand_PubSubType());
    diagnostics = reader(fleet::dds::TopicId::Diagnostics, new r2::TickDiagnostics_PubSubType());
    world = reader(fleet::dds::TopicId::World, new r2::World_PubSubType(), /*transient_local=*/true);
  }
  ~Ros2Subscriber() {
    if (!participant) return;
    participant->delete_contained_entities();
    edds::DomainParticipantFactory::get_instance()->delete_participant(participant);
  }
  edds::DataReader* reader(fleet::dds::TopicId t, edds::TopicDataType* type_ptr, bool transient_local = false) {
    edds::TypeSupport type(type_ptr);
    type.register_type(participant);
    auto* topic = participant->create_topic(fleet::dds::ros2_topic_name(t), type.get_type_name(), edds::TOPIC_QOS_DEFAULT);
    edds::DataReaderQos q = edds::DATAREADER_QOS_DEFAULT;
    q.reliability().kind = edds::RELIABLE_RELIABILITY_QOS;
    q.history().kind = edds::KEEP_ALL_HISTORY_QOS;
    q.durability().kind = transient_local ? edds::TRANSIENT_LOCAL_DURABILITY_QOS : edds::VOLATILE_DURABILITY_QOS;
    return sub->create_datareader(topic, q);
  }
  template <typename T, typename F>
  static void drain(edds::DataReader* r, F&& f) {
    T m;
    edds::SampleInfo info;
    while (r && r->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK)
      if (info.valid_data) f(m);
  }
  void take() {
    drain<r2::AgentState_>(states, [&](const r2::AgentState_& m) {
      state[{m.agent_id(), m.tick()}] = {m.position().x(), m.position().y()};
    });
    drain<r2::AgentStatus_>(statuses, [&](const r2::AgentStatus_& m) { modes[m.agent_id()].insert(m.mode()); });
    drain<r2::AgentCommand_>(commands, [&](const r2::AgentCommand_& m) { ++commands_of[m.agent_id()]; });
    drain<r2::TickDiagnostics_>(diagnostics, [&](const r2::TickDiagnostics_& m) { last_tick = std::max(last_tick, m.tick()); });
    drain<r2::World_>(world, [&](const r2::World_& m) {
      world_name = m.name();
      walls = m.walls().size();
    });
  }
  WriterLog log;
  edds::DomainParticipant* participant = nullptr;
  edds::Subscriber* sub = nullptr;
  edds::DataReader *states = nullptr, *statuses = nullptr, *commands = nullptr, *diagnostics = nullptr,
                   *world = nullptr;
  std::map<std::pair<std::string, std::uint64_t>, Vec2> state;
  std::map<std::string, std::set<std::uint8_t>> modes;
  std::map<std::string, std::size_t> commands_of;
  std::uint64_t last_tick = 0;
  std::string world_name;
  std::size_t walls = 0;
};

}  // namespace

TEST_F(DdsTest, Ros2NamesMirrorTheFleetOnKeylessRtTopicsWithRosidlTypeNames) {
  const std::string name = "doorway";
  const Scenario s = load_scenario(scenario_path(name));
  FleetRunOptions o = options(scenario_path(name), 126, scratch_dir("ros2_names"));
  o.watchdog = 2.0;
  o.daemon_args = {"--ros2-names", "--lockstep-timeout", "1.5"};
  Ros2Subscriber ros(o.domain);
  ASSERT_NE(ros.participant, nullptr);
  RunRecord rec;
  {
    FleetRun run(s, o);
    run.start_all();
    EXPECT_TRUE(run.poll_until(
        [&] {
          ros.take();
          return run.all_arrived();
        },
        240.0))
        << "not every agent arrived; logs in " << o.log_dir;
    rec = run.record(run.settle());
    // The daemon declares an arrival a tick or so after the recorder sees it there.
    run.poll_until(
        [&] {
          ros.take();
          for (const AgentSpec& a : s.agents)
            if (!ros.modes[a.id].count(3)) return false;
          return true;
        },
        20.0);
    run.shutdown();
  }
  // The daemon announced every mirrored writer with ROS 2's names, keyless.
  for (const auto t : {fleet::dds::TopicId::AgentState, fleet::dds::TopicId::AgentCommand, fleet::dds::TopicId::AgentStatus,
                       fleet::dds::TopicId::Diagnostics, fleet::dds::TopicId::World}) {
    std::lock_guard<std::mutex> lock(ros.log.m);
    const auto it = ros.log.writers.find(fleet::dds::ros2_topic_name(t));
    ASSERT_NE(it, ros.log.writers.end()) << fleet::dds::ros2_topic_name(t) << " never announced";
    EXPECT_EQ(it->second.first, fleet::dds::ros2_type_name(t));
    EXPECT_FALSE(it->second.second) << fleet::dds::ros2_topic_name(t) << " is keyed; ROS 2 topics are not";
  }
  EXPECT_EQ(fleet::dds::ros2_topic_name(fleet::dds::TopicId::AgentState), "rt/fleet/agent_state");
  EXPECT_EQ(fleet::dds::ros2_type_name(fleet::dds::TopicId::AgentState), "fleet_msgs::msg::dds_::AgentState_");
  // The same data as the fleet's own topics: every recorded state is on the mirror,
  // at its tick (the mirror writes what the daemon accepted; KEEP_ALL readers here).
  ASSERT_EQ(rec.agents.size(), s.agents.size());
  std::size_t compared = 0;
  for (std::size_t i = 0; i < s.agents.size(); ++i) {
    const std::string& id = s.agents[i].id;
    for (std::size_t k = 1; k < rec.agents[i].position.size(); ++k) {
      const auto it = ros.state.find({id, static_cast<std::uint64_t>(k)});
      if (it == ros.state.end()) continue;
      EXPECT_EQ(it->second, rec.agents[i].position[k]) << id << " tick " << k;
      ++compared;
    }
    EXPECT_GT(ros.commands_of[id], 100u) << id;
    EXPECT_TRUE(ros.modes[id].count(3)) << id << " never reported ARRIVED (3) on rt/fleet/agent_status";
  }
  EXPECT_GT(compared, 0.9 * static_cast<double>(rec.agents[0].position.size() + rec.agents[1].position.size()));
  EXPECT_GT(ros.last_tick, 100u);
  EXPECT_EQ(ros.world_name, s.name);
  EXPECT_EQ(ros.walls, s.world.walls.size());
}
