#include "fleet/dds/ros2_mirror.hpp"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <algorithm>
#include <stdexcept>

#include "FleetRos2Wire.h"
#include "FleetRos2WirePubSubTypes.h"

namespace fleet::dds {

namespace edds = eprosima::fastdds::dds;
namespace r2 = fleet_msgs::msg::dds_;

std::string ros2_topic_name(TopicId t) { return std::string("rt/") + topic_name(t); }

std::string ros2_type_name(TopicId t) {
  switch (t) {
    case TopicId::AgentState: return "fleet_msgs::msg::dds_::AgentState_";
    case TopicId::AgentCommand: return "fleet_msgs::msg::dds_::AgentCommand_";
    case TopicId::AgentStatus: return "fleet_msgs::msg::dds_::AgentStatus_";
    case TopicId::Diagnostics: return "fleet_msgs::msg::dds_::TickDiagnostics_";
    case TopicId::World: return "fleet_msgs::msg::dds_::World_";
    default: return "";
  }
}

namespace {
r2::Vector2_ to_ros2(const msg::Vector2& v) {
  r2::Vector2_ out;
  out.x(v.x());
  out.y(v.y());
  return out;
}
std::uint8_t to_ros2(msg::AgentMode m) { return static_cast<std::uint8_t>(m); }
}  // namespace

struct Ros2Mirror::Endpoints {
  edds::DomainParticipant* participant = nullptr;
  edds::Publisher* publisher = nullptr;
  edds::DataWriter *states = nullptr, *commands = nullptr, *statuses = nullptr, *diagnostics = nullptr,
                   *world = nullptr;

  edds::DataWriter* writer(TopicId t, edds::TypeSupport type, int depth) {
    type->auto_fill_type_information(false);  // as on the fleet's own topics (fleet_participant.cpp)
    if (type.register_type(participant) != ReturnCode_t::RETCODE_OK)
      throw std::runtime_error("ROS 2 mirror: cannot register type " + ros2_type_name(t));
    edds::Topic* topic = participant->create_topic(ros2_topic_name(t), type.get_type_name(), edds::TOPIC_QOS_DEFAULT);
    if (!topic) throw std::runtime_error("ROS 2 mirror: cannot create topic " + ros2_topic_name(t));
    edds::DataWriterQos q = edds::DATAWRITER_QOS_DEFAULT;
    q.reliability().kind = edds::RELIABLE_RELIABILITY_QOS;
    q.history().kind = edds::KEEP_LAST_HISTORY_QOS;
    const bool map = t == TopicId::World;  // late joiners (a tool started later) get the map
    q.history().depth = map ? 1 : depth;
    q.durability().kind = map ? edds::TRANSIENT_LOCAL_DURABILITY_QOS : edds::VOLATILE_DURABILITY_QOS;
    q.resource_limits().max_instances = 1;
    q.resource_limits().max_samples_per_instance = q.history().depth;
    q.resource_limits().max_samples = q.history().depth;
    q.resource_limits().allocated_samples = std::min(q.history().depth, 16);
    edds::DataWriter* w = publisher->create_datawriter(topic, q);
    if (!w) throw std::runtime_error("ROS 2 mirror: cannot create a writer on " + ros2_topic_name(t));
    return w;
  }
};

Ros2Mirror::Ros2Mirror(FleetParticipant& participant, int depth) : e_(std::make_unique<Endpoints>()) {
  if (participant.secured())
    throw std::runtime_error("--ros2-names cannot be combined with --security: the fleet's permissions grant no "
                             "rt/ topic (docs/interop.md)");
  e_->participant = participant.native();
  e_->publisher = e_->participant->create_publisher(edds::PUBLISHER_QOS_DEFAULT);
  if (!e_->publisher) throw std::runtime_error("ROS 2 mirror: cannot create a publisher");
  depth = std::clamp(depth, 1, 1024);
  e_->states = e_->writer(TopicId::AgentState, edds::TypeSupport(new r2::AgentState_PubSubType()), depth);
  e_->commands = e_->writer(TopicId::AgentCommand, edds::TypeSupport(new r2::AgentCommand_PubSubType()), depth);
  e_->statuses = e_->writer(TopicId::AgentStatus, edds::TypeSupport(new r2::AgentStatus_PubSubType()), depth);
  e_->diagnostics = e_->writer(TopicId::Diagnostics, edds::TypeSupport(new r2::TickDiagnostics_PubSubType()), 4);
  e_->world = e_->writer(TopicId::World, edds::TypeSupport(new r2::World_PubSubType()), 1);
}

Ros2Mirror::~Ros2Mirror() {
  // The writers, topics and publisher go with the participant's delete_contained_entities.
}

void Ros2Mirror::publish(const msg::AgentState& m) {
  r2::AgentState_ out;
  out.agent_id(m.agent_id());
  out.position(to_ros2(m.position()));
  out.velocity(to_ros2(m.velocity()));
  out.stamp().sec(m.stamp().sec());
  out.stamp().nanosec(m.stamp().nanosec());
  out.tick(m.tick());
  out.command_lag(m.command_lag());
  e_->states->write(&out);
}

void Ros2Mirror::publish(const msg::AgentCommand& m) {
  r2::AgentCommand_ out;
  out.agent_id(m.agent_id());
  out.acceleration(to_ros2(m.acceleration()));
  out.tick(m.tick());
  out.mode(to_ros2(m.mode()));
  out.state_tick(m.state_tick());
  out.valid_through_tick(m.valid_through_tick());
  out.state_wait(m.state_wait());
  e_->commands->write(&out);
}

void Ros2Mirror::publish(const msg::AgentStatus& m) {
  r2::AgentStatus_ out;
  out.agent_id(m.agent_id());
  out.mode(to_ros2(m.mode()));
  out.tick(m.tick());
  out.goal(to_ros2(m.goal()));
  out.has_pseudo_goal(m.has_pseudo_goal());
  out.pseudo_goal(to_ros2(m.pseudo_goal()));
  out.reason(m.reason());
  e_->statuses->write(&out);
}

void Ros2Mirror::publish(const msg::TickDiagnostics& m) {
  r2::TickDiagnostics_ out;
  out.coordinator(m.coordinator());
  out.tick(m.tick());
  out.period(m.period());
  out.compute_ms(m.compute_ms());
  out.late_ms(m.late_ms());
  out.agents_served(m.agents_served());
  out.stale_agents(m.stale_agents());
  out.qp_components(m.qp_components());
  out.qp_fast(m.qp_fast());
  out.qp_ipopt(m.qp_ipopt());
  out.fallbacks(m.fallbacks());
  out.ticks(m.ticks());
  out.overruns(m.overruns());
  out.on_time_ratio(m.on_time_ratio());
  out.oldest_state_ms(m.oldest_state_ms());
  out.max_margin_m(m.max_margin_m());
  e_->diagnostics->write(&out);
}

void Ros2Mirror::publish(const msg::World& m) {
  r2::World_ out;
  out.name(m.name());
  out.bounds_min(to_ros2(m.bounds_min()));
  out.bounds_max(to_ros2(m.bounds_max()));
  for (const msg::Wall& w : m.walls()) {
    r2::Wall_ wall;
    for (const msg::Vector2& v : w.vertices()) wall.vertices().push_back(to_ros2(v));
    out.walls().push_back(wall);
  }
  out.control_period(m.control_period());
  e_->world->write(&out);
}

}  // namespace fleet::dds
