// DDS Security with real processes (ctest label "security"): credentials made by
// deploy/security/make-fleet-pki.sh into a scratch directory; a secured fleet is
// the in-process simulator's bit for bit, outsiders (no certificate, or one of
// another CA) receive nothing and change nothing, and one agent's certificate
// cannot speak for another agent nor read its commands.
#include <sys/wait.h>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <filesystem>
#include <functional>
#include <memory>
#include <sstream>

#include "FleetMsgsPubSubTypes.h"
#include "dds_test_support.hpp"
#include "fleet/dds/convert.hpp"
#include "fleet/dds/security.hpp"
#include "fleet/sim/simulator.hpp"

using namespace fleet;
using namespace fleet::test;
namespace edds = eprosima::fastdds::dds;

namespace {

/// A fleet's credentials for the doorway's agents (a, b) in `dir`, made by the
/// project's script; `extra` adds its options.
std::string make_pki(const std::string& dir, const std::string& extra = "") {
  const std::string cmd = std::string(FLEET_MAKE_PKI) + " " + dir + " --agents 'a b' " + extra + " >" + dir +
                          ".log 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd << "; see " << dir << ".log";
  return dir;
}


/// What a test does around a secured run: before it starts, at every poll of the
/// recorder while it runs (a lockstep run is over in seconds), and once every agent
/// has arrived, with the fleet still up.
struct Hooks {
  std::function<void(FleetRun&)> before, each, after;
};

/// Runs `name` in lockstep to the end, secured with `pki`, and returns the record.
RunRecord secured_run(const std::string& name, int domain, const std::string& pki, const std::string& logs,
                      const Hooks& hooks = {}) {
  const Scenario s = load_scenario(scenario_path(name));
  FleetRunOptions o = options(scenario_path(name), domain, logs);
  o.security_dir = pki;
  o.watchdog = 2.0;  // as the other lockstep-equality tests: ctest -j2 load must not stall it
  o.daemon_args = {"--lockstep-timeout", "1.5"};
  FleetRun run(s, o);
  if (hooks.before) hooks.before(run);
  run.start_all();
  EXPECT_TRUE(run.poll_until([&] {
    if (hooks.each) hooks.each(run);
    return run.all_arrived();
  }, 240.0)) << "logs in " << logs;
  RunRecord r = run.record(run.settle());
  EXPECT_EQ(run.missing_ticks(), 0u);
  if (hooks.after) hooks.after(run);
  run.shutdown();
  return r;
}

void expect_in_process_run(const std::string& name, const RunRecord& r) {
  const Scenario s = load_scenario(scenario_path(name));
  Simulator sim(s, SimulatorOptions{});
  const RunRecord& local = sim.run();
  EXPECT_TRUE(same_trajectories(r, local));
}

/// A participant that forges every kind of sample its permissions (if any) let it
/// publish, for agents a and b, and counts what it receives of the fleet's: states
/// other than the forged ones (the agents' positions) and the fleet's map (its world
/// is named "doorway"; the outsiders' daemons serve a copy named "intruder", and the
/// outsiders match each other).
bool forged(const msg::AgentState& s) {
  return s.position().y() == 0.0 && (s.position().x() == 1.0 || s.position().x() == 1.5);
}

struct Forger {
  explicit Forger(int domain, fleet::dds::Security sec = {})
      : p(domain, "forger", fleet::dds::kDefaultCapacity, std::move(sec)),
        commands(p.secured() ? fleet::dds::Writer<msg::AgentCommand>() : p.command_writer()),
        states(p.secured() ? fleet::dds::Writer<msg::AgentState>() : p.state_writer()),
        goals(p.goal_writer()),
        seen_states(p.state_recorder()),
        seen_world(p.world_reader()) {}

  void forge() {
    for (const char* id : {"a", "b"}) {
      msg::AgentCommand c;
      c.agent_id(id);
      c.acceleration(fleet::dds::to_msg(Vec2(50.0, 0.0)));
      c.tick(k);
      c.valid_through_tick(k + 1000);
      commands.write(c);
      msg::AgentState st;
      st.agent_id(id);
      st.position(fleet::dds::to_msg(Vec2(1.0, 0.0)));
      st.tick(k);
      states.write(st);
      msg::GoalRequest g;
      g.agent_id(id);
      g.request_id(static_cast<std::uint32_t>(900 + k));
      g.goal(fleet::dds::to_msg(Vec2(-2.0, 0.0)));
      goals.write(g);
    }
    ++k;
    msg::AgentState s;
    msg::World w;
    while (seen_states.take(s)) received += forged(s) ? 0 : 1;
    while (seen_world.take(w)) received += w.name() == "doorway" ? 1 : 0;
  }

  fleet::dds::FleetParticipant p;
  fleet::dds::Writer<msg::AgentCommand> commands;
  fleet::dds::Writer<msg::AgentState> states;
  fleet::dds::Writer<msg::GoalRequest> goals;
  fleet::dds::Reader<msg::AgentState> seen_states;
  fleet::dds::Reader<msg::World> seen_world;
  std::uint64_t k = 0;
  std::size_t received = 0;
};

/// A raw reader of fleet/agent_command in `partition` with agent-a's credentials
/// (bypassing FleetParticipant's roles): what an agent's compromised key could try.
struct RawCommandReader {
  RawCommandReader(int domain, const std::string& pki, const std::string& partition) {
    auto* factory = edds::DomainParticipantFactory::get_instance();
    factory->load_profiles();
    edds::DomainParticipantQos qos = factory->get_default_participant_qos();
    fleet::dds::apply_security(qos, fleet::dds::Security{pki, "agent-a", fleet::dds::Role::Agents, {"a"}});
    participant = factory->create_participant(domain, qos);
    if (!participant) return;
    edds::TypeSupport type(new msg::AgentCommandPubSubType());
    type.register_type(participant);
    auto* topic = participant->create_topic("fleet/agent_command", type.get_type_name(), edds::TOPIC_QOS_DEFAULT);
    edds::SubscriberQos sq = edds::SUBSCRIBER_QOS_DEFAULT;
    sq.partition().push_back(partition.c_str());
    auto* sub = participant->create_subscriber(sq);
    reader = sub->create_datareader(topic, fleet::dds::reader_qos(fleet::dds::TopicId::AgentCommand, 10));
  }
  ~RawCommandReader() {
    if (!participant) return;
    participant->delete_contained_entities();
    edds::DomainParticipantFactory::get_instance()->delete_participant(participant);
  }
  /// Commands taken so far, per agent id.
  std::map<std::string, std::size_t> take() {
    msg::AgentCommand c;
    edds::SampleInfo info;
    while (reader && reader->take_next_sample(&c, &info) == ReturnCode_t::RETCODE_OK)
      if (info.valid_data) ++seen[c.agent_id()];
    return seen;
  }
  edds::DomainParticipant* participant = nullptr;
  edds::DataReader* reader = nullptr;
  std::map<std::string, std::size_t> seen;
};

}  // namespace

TEST(Credentials, MissingExpiredForeignAndUnsignedFilesAreNamed) {
  const std::string dir = scratch_dir("sec_credentials");
  const std::string pki = make_pki(dir + "/pki", "--expired agent-b");
  const std::string other = make_pki(dir + "/other");
  auto error_of = [](const fleet::dds::Security& s) {
    try {
      fleet::dds::check_credentials(s);
      return std::string("accepted");
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
  };
  using fleet::dds::Role;
  EXPECT_EQ(error_of({pki, "agent-a", Role::Agents, {"a"}}), "accepted");
  EXPECT_NE(error_of({pki, "agent-b", Role::Agents, {"b"}}).find("certificate expired"), std::string::npos);
  EXPECT_NE(error_of({pki, "agent-zed", Role::Agents, {"zed"}}).find("no such identity"), std::string::npos);
  EXPECT_NE(error_of({dir + "/nowhere", "daemon", Role::Daemon, {}}).find("not a directory"), std::string::npos);
  EXPECT_NE(error_of({pki, "daemon", Role::Agents, {"a*"}}).find("cannot be secured"), std::string::npos);
  // A certificate of another CA put into this fleet's directory.
  std::filesystem::copy_file(other + "/identities/agent-a/cert.pem", pki + "/identities/agent-a/cert.pem",
                             std::filesystem::copy_options::overwrite_existing);
  EXPECT_NE(error_of({pki, "agent-a", Role::Agents, {"a"}}).find("not accepted by the fleet's identity CA"),
            std::string::npos);
  // Permissions signed by another permissions CA, and an unsigned one.
  std::filesystem::copy_file(other + "/identities/daemon/permissions.p7s", pki + "/identities/daemon/permissions.p7s",
                             std::filesystem::copy_options::overwrite_existing);
  EXPECT_NE(error_of({pki, "daemon", Role::Daemon, {}}).find("signature not made by"), std::string::npos);
  std::filesystem::copy_file(pki + "/identities/operator-launcher/permissions.xml",
                             pki + "/identities/operator-launcher/permissions.p7s",
                             std::filesystem::copy_options::overwrite_existing);
  EXPECT_NE(error_of({pki, "operator-launcher", Role::Operator, {}}).find("not a signed S/MIME document"),
            std::string::npos);
  std::filesystem::remove(pki + "/governance.p7s");
  EXPECT_NE(error_of({pki, "operator-launcher", Role::Operator, {}}).find("governance.p7s: missing"),
            std::string::npos);
}

TEST_F(DdsTest, ProgramsRefuseToStartWithAnExpiredCertificateOrAnUnsecurableOption) {
  const std::string dir = scratch_dir("sec_expired");
  const std::string pki = make_pki(dir + "/pki", "--expired agent-b --expired daemon");
  const Exit agent = run_program("fleet_agent --id b --domain " + std::to_string(test_domain(121)) +
                                     " --security " + pki, dir + "/agent.log");
  EXPECT_EQ(agent.code, 2) << agent.output;
  EXPECT_NE(agent.output.find("identities/agent-b/cert.pem: certificate expired on"), std::string::npos) << agent.output;
  const Exit daemon = run_program("fleet_daemon " + scenario_path("doorway") + " --domain " +
                                      std::to_string(test_domain(121)) + " --security " + pki, dir + "/daemon.log");
  EXPECT_EQ(daemon.code, 2) << daemon.output;
  EXPECT_NE(daemon.output.find("identities/daemon/cert.pem: certificate expired on"), std::string::npos)
      << daemon.output;
  // Valid credentials, but the ROS 2 mirror's rt/ topics are in no permissions document.
  const std::string good = make_pki(dir + "/good");
  const Exit ros2 = run_program("fleet_daemon " + scenario_path("doorway") + " --domain " +
                                    std::to_string(test_domain(121)) + " --security " + good + " --ros2-names",
                                dir + "/daemon_ros2.log");
  EXPECT_EQ(ros2.code, 2) << ros2.output;
  EXPECT_NE(ros2.output.find("--ros2-names cannot be combined with --security"), std::string::npos) << ros2.output;
}

// With outsiders on the domain the whole time: a participant without a certificate
// forging commands, states and goals, a second daemon without one, a second daemon,
// an agent and an operator with certificates of another CA. None receives
// anything, and the run is the in-process simulator's, bit for bit (which also
// makes it the unsecured run's: LockstepRunEqualsTheInProcessSimulator).
TEST_F(DdsTest, SecuredLockstepRunIsTheSimulatorsDespiteOutsiders) {
  const std::string dir = scratch_dir("sec_outsiders");
  const std::string pki = make_pki(dir + "/pki");
  const std::string foreign = make_pki(dir + "/foreign");
  const int domain = test_domain(122);
  std::string copy = read_text(scenario_path("doorway"));
  copy.replace(copy.find("name: doorway"), 13, "name: intruder");
  const std::string intruder = write_file(dir + "/intruder.yaml", copy);
  ProcessGroup outsiders;
  outsiders.spawn({std::string(FLEET_BIN_DIR) + "/fleet_daemon", intruder, "--domain", std::to_string(domain),
                   "--lockstep"},
                  dir + "/plain_daemon.log");
  outsiders.spawn({std::string(FLEET_BIN_DIR) + "/fleet_daemon", intruder, "--domain", std::to_string(domain),
                   "--lockstep", "--security", foreign},
                  dir + "/foreign_daemon.log");
  Forger plain(domain);
  Forger outsider(domain, fleet::dds::Security{foreign, "operator-launcher", fleet::dds::Role::Operator, {}});
  fleet::dds::FleetParticipant foreign_a(domain, "foreign_a", fleet::dds::kDefaultCapacity,
                                  fleet::dds::Security{foreign, "agent-a", fleet::dds::Role::Agents, {"a"}});
  auto foreign_states = foreign_a.state_writer();
  // Agent a's stolen certificate and key, with permissions of the thief's own CA that
  // grant it everything: it authenticates, and its permissions are refused.
  const std::string mixed = dir + "/mixed";
  std::filesystem::create_directories(mixed + "/identities/agent-a");
  for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
           {pki + "/identity_ca.pem", mixed + "/identity_ca.pem"},
           {pki + "/identities/agent-a/cert.pem", mixed + "/identities/agent-a/cert.pem"},
           {pki + "/identities/agent-a/key.pem", mixed + "/identities/agent-a/key.pem"},
           {foreign + "/permissions_ca.pem", mixed + "/permissions_ca.pem"},
           {foreign + "/governance.p7s", mixed + "/governance.p7s"},
           {foreign + "/identities/agent-a/permissions.p7s", mixed + "/identities/agent-a/permissions.p7s"}})
    std::filesystem::copy_file(from, to);
  fleet::dds::FleetParticipant thief(domain, "thief_a", fleet::dds::kDefaultCapacity,
                                     fleet::dds::Security{mixed, "agent-a", fleet::dds::Role::Agents, {"a"}});
  auto thief_states = thief.state_writer();
  Hooks hooks;
  hooks.each = [&](FleetRun&) {
    plain.forge();
    outsider.forge();
    msg::AgentState st;
    st.agent_id("a");
    st.position(fleet::dds::to_msg(Vec2(1.5, 0.0)));
    st.tick(plain.k);
    foreign_states.write(st);
    thief_states.write(st);
  };
  hooks.after = [&](FleetRun& run) {
    for (int i = 0; i < 25; ++i) {  // and a while longer, with the fleet at rest
      hooks.each(run);
      run.poll(0.02);
    }
  };
  const RunRecord r = secured_run("doorway", 122, pki, dir, hooks);
  EXPECT_GT(plain.k, 20u) << "the forgers hardly ran: the test proves little";
  EXPECT_EQ(plain.received, 0u) << "a participant without a certificate received the fleet's samples";
  EXPECT_EQ(outsider.received, 0u) << "a participant of another CA received the fleet's samples";
  expect_in_process_run("doorway", r);
  for (const char* log : {"/plain_daemon.log", "/foreign_daemon.log"}) {
    const std::string text = read_text(dir + log);
    EXPECT_EQ(text.find("deadlocked"), std::string::npos) << log << " commanded the fleet: " << text;
  }
  // The knocking leaves a trace (issue 25): the secured daemon names the participants it
  // refused, and counts them.
  const std::string daemon = read_text(dir + "/daemon.log");
  EXPECT_NE(daemon.find("failed authentication (no certificate of this fleet's CA"), std::string::npos) << daemon;
  EXPECT_EQ(daemon.find("DDS Security: 0 remote participants failed authentication"), std::string::npos) << daemon;
  EXPECT_NE(daemon.find("remote participants failed authentication"), std::string::npos) << daemon;
  // ... and the thief, whose permissions Fast DDS refused (its security log, watched).
  EXPECT_NE(daemon.find("DDS Security refused a remote participant: Error validating remote permissions"),
            std::string::npos)
      << daemon;
  EXPECT_EQ(daemon.find(" 0 more were refused by their permissions"), std::string::npos) << daemon;
  EXPECT_NE(daemon.find("more were refused by their permissions"), std::string::npos) << daemon;
}

// Agent a's certificate (a compromised robot): it may not publish a state for b, nor
// read b's commands, nor send goals or commands; what it tries is refused and the
// run is the simulator's.
TEST_F(DdsTest, AnAgentsCertificateCannotSpeakForAnotherNorReadItsCommands) {
  const std::string dir = scratch_dir("sec_isolation");
  const std::string pki = make_pki(dir + "/pki");
  const int domain = test_domain(123);
  const fleet::dds::Security as_b{pki, "agent-a", fleet::dds::Role::Agents, {"b"}};
  fleet::dds::FleetParticipant rogue_b(domain, "rogue_b", fleet::dds::kDefaultCapacity, as_b);
  EXPECT_THROW(rogue_b.state_writer(), std::runtime_error) << "agent-a published in b's partition";
  EXPECT_THROW(rogue_b.command_reader_for("b"), std::runtime_error) << "agent-a read b's partition";
  auto make_rogue = [&] {
    return std::make_unique<fleet::dds::FleetParticipant>(
        domain, "rogue_a", fleet::dds::kDefaultCapacity,
        fleet::dds::Security{pki, "agent-a", fleet::dds::Role::Agents, {"a"}});
  };
  std::unique_ptr<fleet::dds::FleetParticipant> rogue = make_rogue();
  EXPECT_THROW(rogue->goal_writer(), std::runtime_error) << "an agent may not send goals";
  EXPECT_THROW(rogue->command_writer(), std::runtime_error) << "only the daemon may publish commands";
  // In its own partition, claiming b: the daemon refuses it by the writer's partition.
  // Made once the run is under way: the launcher starts the daemon when its recorder
  // has matched as many state writers as the fleet has agents.
  fleet::dds::Writer<msg::AgentState> states;
  auto mine = std::make_unique<RawCommandReader>(domain, pki, fleet::dds::agent_partition("a"));
  RawCommandReader all(domain, pki, fleet::dds::kEveryAgentPartition);
  ASSERT_NE(mine->reader, nullptr);
  std::string b_reason;
  Hooks hooks;
  auto next_write = std::chrono::steady_clock::now();
  hooks.each = [&](FleetRun& run) {
    if (!states.get()) states = rogue->state_writer();
    if (std::chrono::steady_clock::now() >= next_write) {  // 100 a second, whatever the poll rate
      next_write += std::chrono::milliseconds(10);
      msg::AgentState st;
      st.agent_id("b");
      st.position(fleet::dds::to_msg(Vec2(-2.0, -0.4)));
      st.tick(run.latest_tick(1) + 1);
      states.write(st);
    }
    if (const auto* s = run.status("b")) b_reason = s->reason();
    mine->take();
    all.take();
  };
  const auto refused = [&] { return b_reason.find("not in the partition") != std::string::npos; };
  hooks.after = [&](FleetRun& run) {  // the lockstep fleet keeps ticking at its goals
    // A Fast DDS 2.9.1 authentication handshake can stall for good under load
    // (docs/security.md, "Tests"): a rogue the daemon has not heard, or a raw reader
    // that got none of a's commands, in 8 s joins again with a new participant, up to
    // five times (three were not enough once under ctest -j2, beside the fleet_ctl tests).
    for (int join = 1;; ++join) {
      if (run.poll_until([&] {
            hooks.each(run);
            return refused() && mine->seen["a"] > 20;
          }, 8.0) || join == 5)
        return;
      if (!refused()) {
        states = {};
        rogue = make_rogue();
      }
      if (mine->seen["a"] <= 20) {
        const auto seen = mine->seen;  // what it read stays counted (b's must stay 0)
        mine = std::make_unique<RawCommandReader>(domain, pki, fleet::dds::agent_partition("a"));
        mine->seen = seen;
      }
    }
  };
  const RunRecord r = secured_run("doorway", 123, pki, dir, hooks);
  EXPECT_NE(b_reason.find("state for 'b' rejected: its writer is not in the partition agent/b"), std::string::npos)
      << b_reason;
  EXPECT_GT(mine->seen["a"], 20u) << "the raw reader did not get a's own commands: the test proves nothing";
  EXPECT_EQ(mine->seen["b"], 0u) << "agent a's certificate read b's commands";
  EXPECT_TRUE(all.reader == nullptr || all.seen.empty()) << "a reader in agent/* with a's certificate got commands";
  expect_in_process_run("doorway", r);
  // Counted, not only logged (fleet/diagnostics' refused_impostor_samples; the totals at stop).
  const std::string daemon = read_text(dir + "/daemon.log");
  EXPECT_NE(daemon.find("refused: "), std::string::npos) << daemon;
  EXPECT_EQ(daemon.find("refused: 0 samples from writers outside the agent's partition"), std::string::npos) << daemon;
}

// A swarm's certificate is granted the partitions of all its agents, so its one state
// writer matches every one of their readers in the daemon. Each state must reach its own
// agent's reader only: unfiltered, each was delivered to all of them (a decryption per
// reader) and the others refused it as an impostor's (4051 false refusals in the first
// minute of the secured 200-agent warehouse in 4 swarms, whose agents went stale).
TEST_F(DdsTest, ASecuredSwarmsStatesReachTheirOwnAgentsReadersOnly) {
  const std::string dir = scratch_dir("sec_swarm");
  std::ostringstream y;  // 20 agents on a grid, each driving 1 m: nothing but the service is measured
  y << "name: grid20\nworld:\n  bounds: {min: [-1, -1], max: [26, 3]}\n"
       "agent_defaults: {radius: 0.2, max_accel: 1.0, max_speed: 0.5}\nagents:\n";
  for (int i = 0; i < 20; ++i)
    y << "  - {id: g" << i << ", start: [" << (i % 10) * 2.5 << ", " << (i / 10) * 1.2 << "], goal: ["
      << (i % 10) * 2.5 + 1.0 << ", " << (i / 10) * 1.2 << "]}\n";
  y << "run: {time_limit: 30, seed: 1}\n";
  const std::string file = write_file(dir + "/grid20.yaml", y.str());
  // The swarms' identities hold the scenario's agents alone, split as the launcher splits them.
  const std::string pki = dir + "/pki";
  const std::string cmd = std::string(FLEET_MAKE_PKI) + " " + pki + " --scenario " + file + " --swarms 2 >" + pki +
                          ".log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const Scenario s = load_scenario(file);
  FleetRunOptions o = options(file, 139, dir, /*lockstep=*/false);
  o.swarm = 2;
  o.security_dir = pki;
  {
    FleetRun run(s, o);
    run.start_all();
    EXPECT_TRUE(run.poll_until([&] { return run.all_arrived(); }, 90.0)) << "logs in " << dir;
    run.shutdown();
  }
  const std::string daemon = read_text(dir + "/daemon.log");
  EXPECT_EQ(daemon.find("not in the partition"), std::string::npos) << "a swarm's own state was refused: " << daemon;
  EXPECT_NE(daemon.find("refused: 0 samples from writers outside the agent's partition"), std::string::npos) << daemon;
}
