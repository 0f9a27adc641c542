// Writes the generated part of the seed corpus: valid CDR samples of every wire type
// (serialized by the generated code, as a DataWriter would) and a few controller
// programs (the byte encoding of fuzz_controller.cpp). Run once after a change of
// FleetMsgs.idl or of that encoding:
//   fuzz_make_seeds tests/fuzz/corpus
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "FleetMsgsPubSubTypes.h"
#include "fleet/dds/convert.hpp"

namespace {

namespace fs = std::filesystem;
namespace msg = fleet::msg;
using Bytes = std::vector<std::uint8_t>;

void write(const fs::path& file, const Bytes& b) {
  fs::create_directories(file.parent_path());
  std::ofstream(file, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

// The selector byte of fuzz_wire.cpp, then the payload.
template <typename PubSub, typename T>
Bytes wire(std::uint8_t selector, T sample) {
  PubSub type;
  eprosima::fastrtps::rtps::SerializedPayload_t p(type.getSerializedSizeProvider(&sample)());
  if (!type.serialize(&sample, &p)) throw std::runtime_error("serialize failed");
  Bytes b{selector};
  b.insert(b.end(), p.data, p.data + p.length);
  return b;
}

void wire_seeds(const fs::path& dir) {
  fleet::WorldSpec w;
  w.bounds = {{-4.0, -3.0}, {4.0, 3.0}};
  w.walls.push_back({"upper", fleet::Polygon::thick_segment({0.0, 3.0}, {0.0, 0.4}, 0.2)});
  w.walls.push_back({"lower", fleet::Polygon::thick_segment({0.0, -3.0}, {0.0, -0.4}, 0.2)});
  w.walls.push_back({"pillar", fleet::Polygon({{2.0, 1.0}, {3.0, 1.0}, {2.5, 2.0}})});
  write(dir / "world_doorway", wire<msg::WorldPubSubType>(0, fleet::dds::world_to_msg("doorway", w, 0.05)));
  write(dir / "world_empty", wire<msg::WorldPubSubType>(0, fleet::dds::world_to_msg("open", {w.bounds, {}}, 0.05)));

  msg::AgentInfo info;
  info.agent_id("a");
  info.radius(0.2);
  info.max_accel(1.0);
  info.max_speed(0.5);
  write(dir / "agent_info", wire<msg::AgentInfoPubSubType>(1, info));
  info.agent_id(std::string(300, 'x'));  // over the generated key bound (long_keys.cmake)
  write(dir / "agent_info_long_id", wire<msg::AgentInfoPubSubType>(1, info));

  msg::AgentState st;
  st.agent_id("a");
  st.position(fleet::dds::to_msg({-2.0, 0.5}));
  st.velocity(fleet::dds::to_msg({0.3, -0.1}));
  st.stamp().sec(1700000000);
  st.stamp().nanosec(5000000);
  st.tick(42);
  st.command_lag(4294967295u);
  write(dir / "agent_state", wire<msg::AgentStatePubSubType>(2, st));

  msg::AgentCommand cmd;
  cmd.agent_id("b");
  cmd.acceleration(fleet::dds::to_msg({0.5, -0.25}));
  cmd.tick(43);
  cmd.mode(msg::MODE_BRAKING);
  cmd.state_tick(42);
  cmd.valid_through_tick(44);
  cmd.state_wait(-0.004);
  write(dir / "agent_command", wire<msg::AgentCommandPubSubType>(3, cmd));

  msg::GoalRequest goal;
  goal.agent_id("a");
  goal.request_id(7);
  goal.goal(fleet::dds::to_msg({2.0, -0.5}));
  write(dir / "goal_request", wire<msg::GoalRequestPubSubType>(4, goal));

  msg::AgentStatus status;
  status.agent_id("a");
  status.mode(msg::MODE_PERTURBING);
  status.tick(100);
  status.goal(fleet::dds::to_msg({2.0, -0.5}));
  status.has_pseudo_goal(true);
  status.pseudo_goal(fleet::dds::to_msg({0.5, 1.0}));
  status.reason("goal request 7 accepted: goal (2, -0.5)");
  write(dir / "agent_status", wire<msg::AgentStatusPubSubType>(5, status));

  msg::TickDiagnostics d;
  d.coordinator("fleet_daemon");
  d.tick(100);
  d.period(0.05);
  d.compute_ms(1.5);
  d.late_ms(0.2);
  d.agents_served(2);
  d.qp_components(1);
  d.qp_fast(1);
  d.ticks(101);
  d.on_time_ratio(1.0);
  d.max_margin_m(0.025);
  write(dir / "tick_diagnostics", wire<msg::TickDiagnosticsPubSubType>(6, d));
}

// fuzz_controller.cpp's encoding: coordinate(span) as kind 7 plus 16 bits over
// [-span, span]; positive(lo, hi) as kind 2 plus 16 bits over [lo, hi].
void coord(Bytes& b, double x, double span) {
  const auto v = static_cast<std::uint16_t>(std::lround((x + span) / (2.0 * span) * 65535.0));
  b.insert(b.end(), {7, static_cast<std::uint8_t>(v >> 8), static_cast<std::uint8_t>(v & 0xff)});
}
void positive(Bytes& b, double x, double lo, double hi) {
  const auto v = static_cast<std::uint16_t>(std::lround((x - lo) / (hi - lo) * 65535.0));
  b.insert(b.end(), {2, static_cast<std::uint8_t>(v >> 8), static_cast<std::uint8_t>(v & 0xff)});
}
void add_agent(Bytes& b, fleet::Vec2 start, fleet::Vec2 goal) {
  b.push_back(1);  // op 1: with a goal
  coord(b, start.x(), 4.0);
  coord(b, start.y(), 3.0);
  coord(b, goal.x(), 4.0);
  coord(b, goal.y(), 3.0);
  positive(b, 0.2, 0.05, 0.6);
  positive(b, 1.0, 0.1, 3.0);
  positive(b, 0.5, 0.1, 2.0);
}
void ticks(Bytes& b, int n) {
  for (int k = 0; k < n; ++k) b.insert(b.end(), {7, 0});  // op 7 (tick), agent byte
}

void controller_seeds(const fs::path& dir) {
  for (std::uint8_t method = 0; method < 4; ++method) {  // sbc, spgp, orca, nhttc
    Bytes b{static_cast<std::uint8_t>(method | 4)};         // the doorway
    add_agent(b, {-2.0, 0.5}, {2.0, -0.5});
    add_agent(b, {2.0, -0.5}, {-2.0, 0.5});
    ticks(b, 30);
    write(dir / ("doorway_swap_" + std::to_string(method)), b);
  }
  Bytes b{1};  // spgp, open world: one agent vanishes, comes back, another jumps away
  add_agent(b, {-2.0, 0.0}, {2.0, 0.0});
  add_agent(b, {2.0, 0.0}, {-2.0, 0.0});
  add_agent(b, {0.0, 2.0}, {0.0, -2.0});
  ticks(b, 10);
  b.insert(b.end(), {5, 1, 1});  // agent 1 becomes an obstacle
  b.insert(b.end(), {14, 1});    // op 6 | 8: its reach
  b.insert(b.end(), {0x40, 0x00});
  ticks(b, 5);
  // Agent 2's state from nowhere: x = 1e300 (kind 1), y = 0, a NaN velocity (kind 4).
  b.insert(b.end(), {2, 2, 1, 7, 0x80, 0x00, 4, 7, 0x80, 0x00});
  ticks(b, 5);
  b.insert(b.end(), {5, 1, 0});  // agent 1 is back
  ticks(b, 10);
  write(dir / "vanish_and_jump", b);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s CORPUS_DIR (tests/fuzz/corpus)\n", argv[0]);
    return 2;
  }
  wire_seeds(fs::path(argv[1]) / "wire");
  controller_seeds(fs::path(argv[1]) / "controller");
  return 0;
}
