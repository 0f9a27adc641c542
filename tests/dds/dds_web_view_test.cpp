// The daemon's web view with a real fleet (domain 115, the page on 127.0.0.1:18115;
// /metrics on domain 133, port 18133):
// bad options refused before anything starts, a taken port named; and while a
// hundred page clients stream snapshots and bad goals are posted, the daemon keeps
// serving its agents: the run is still the in-process simulator's, bit for bit.
#include "dds_test_support.hpp"  // first: httplib.h defines macros Eigen's headers trip on
#include "fleet/sim/simulator.hpp"

#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <sstream>
#include <nlohmann/json.hpp>
#include <thread>

namespace fleet::test {
namespace {

int view_port() { return 18115 + domain_offset(); }

std::string token_file(const std::string& dir) { return write_file(dir + "/token", "web-view-test-token-0123\n"); }

TEST_F(DdsTest, BadWebViewOptionsAreRefusedBeforeAnythingStartsAndATakenPortIsNamed) {
  const std::string dir = scratch_dir("web_options");
  const std::string daemon = "fleet_daemon " + scenario_path("doorway") + " --domain " + std::to_string(test_domain(115));
  Exit e = run_program(daemon + " --http 127.0.0.1:http", dir + "/bad_port.log");
  EXPECT_EQ(e.code, 1) << e.output;
  EXPECT_NE(e.output.find("--http '127.0.0.1:http': expected HOST:PORT"), std::string::npos) << e.output;
  e = run_program(daemon + " --http 127.0.0.1:" + std::to_string(view_port()) + " --http-token-file " + dir + "/none",
                  dir + "/no_token.log");
  EXPECT_EQ(e.code, 1) << e.output;
  EXPECT_NE(e.output.find("/none: cannot be read"), std::string::npos) << e.output;
  write_file(dir + "/short", "abc\n");
  e = run_program(daemon + " --http :" + std::to_string(view_port()) + " --http-token-file " + dir + "/short",
                  dir + "/short_token.log");
  EXPECT_EQ(e.code, 1) << e.output;
  EXPECT_NE(e.output.find("16 characters or more"), std::string::npos) << e.output;
  // The operators' tokens file and HTTPS's files are checked as early.
  write_file(dir + "/tokens", "alice\n");
  e = run_program(daemon + " --http :" + std::to_string(view_port()) + " --http-tokens " + dir + "/tokens",
                  dir + "/bad_tokens.log");
  EXPECT_EQ(e.code, 1) << e.output;
  EXPECT_NE(e.output.find("--http-tokens " + dir + "/tokens, line 1: expected 'NAME TOKEN'"), std::string::npos)
      << e.output;
  e = run_program(daemon + " --http :" + std::to_string(view_port()) + " --http-cert " + dir + "/none.pem --http-key " +
                      dir + "/none.key",
                  dir + "/no_cert.log");
  EXPECT_EQ(e.code, 1) << e.output;
  EXPECT_NE(e.output.find("--http-cert " + dir + "/none.pem: cannot be read"), std::string::npos) << e.output;
  // The port is someone else's: named, exit 2 (the unit restarts it, docs/operations.md).
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  const int yes = 1;  // a listener of the port's last user may linger in TIME_WAIT
  ::setsockopt(s, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(view_port()));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  ASSERT_EQ(::listen(s, 1), 0);
  e = run_program(daemon + " --http 127.0.0.1:" + std::to_string(view_port()), dir + "/taken.log");
  ::close(s);
  EXPECT_EQ(e.code, 2) << e.output;
  EXPECT_NE(e.output.find("cannot listen on 127.0.0.1:" + std::to_string(view_port())), std::string::npos) << e.output;
}

// Bad goals through the web view: every one refused with its reason and status.
void post_bad_goals(const std::string& token) {
  httplib::Client c("127.0.0.1", view_port());
  auto post = [&](const std::string& body, const std::string& tok) {
    httplib::Headers h;
    if (!tok.empty()) h.emplace("Authorization", "Bearer " + tok);
    return c.Post("/api/goal", h, body, "application/json");
  };
  const std::string ok = R"({"agent":"a","x":3,"y":2})";
  auto r = post(ok, "");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 401) << r->body;
  EXPECT_EQ(post(ok, "not-the-token-not-the-token")->status, 401);
  r = post(R"({"agent":"a","x":"three","y":2})", token);
  EXPECT_EQ(r->status, 400) << r->body;
  EXPECT_NE(r->body.find("'x' must be a number"), std::string::npos) << r->body;
  r = post(R"({"agent":"a","x":300,"y":2})", token);
  EXPECT_EQ(r->status, 422) << r->body;
  EXPECT_NE(r->body.find("out of bounds"), std::string::npos) << r->body;
  r = post(R"({"agent":"nobody","x":3,"y":2})", token);
  EXPECT_EQ(r->status, 404) << r->body;
  EXPECT_NE(r->body.find("unknown agent id"), std::string::npos) << r->body;
  r = post(std::string(1 << 20, 'x'), token);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 413);
}

TEST_F(DdsTest, AHundredPageClientsAndBadGoalsLeaveTheLockstepRunTheSimulators) {
  const Scenario s = load_scenario(scenario_path("doorway"));
  const std::string dir = scratch_dir("web_clients");
  FleetRunOptions o = options(scenario_path("doorway"), 115, dir);
  o.daemon_args = {"--http", "127.0.0.1:" + std::to_string(view_port()), "--http-token-file", token_file(dir),
                   "--lockstep-pace", "80"};  // about 6 s: long enough for the clients to be served during it
  FleetRun run(s, o);
  run.start_all();
  ASSERT_TRUE(run.poll_until([&] { return run.latest_tick(0) >= 5; }, 60.0)) << "logs in " << dir;
  std::atomic<int> served{0};
  std::vector<std::thread> clients;
  for (int i = 0; i < 100; ++i)
    clients.emplace_back([&served] {
      httplib::Client c("127.0.0.1", view_port());
      c.set_read_timeout(20, 0);
      std::string got;
      int snapshots = 0;
      c.Get("/api/events", [&](const char* data, size_t n) {
        got.append(data, n);
        for (std::size_t at; (at = got.find("\n\n")) != std::string::npos; got.erase(0, at + 2))
          snapshots += got.compare(0, 15, "event: snapshot") == 0 && got.find("\"agents\"") != std::string::npos;
        return snapshots < 2;
      });
      if (snapshots >= 2) ++served;
    });
  post_bad_goals("web-view-test-token-0123");
  for (auto& t : clients) t.join();
  EXPECT_EQ(served, 100);
  // The two refused tokens are in the daemon's diagnostics (fleet/diagnostics, which the
  // page reads back): a later tick's sample counts them.
  int refused = -1;
  ASSERT_TRUE(run.poll_until([&] {
    httplib::Client c("127.0.0.1", view_port());
    const auto d = c.Get("/api/diagnostics");
    if (!d || d->status != 200) return false;
    const auto j = nlohmann::json::parse(d->body, nullptr, false);
    refused = j.is_object() ? j.value("refused_web_requests", -1) : -1;
    return refused == 2;
  }, 20.0)) << "refused_web_requests " << refused;
  ASSERT_TRUE(run.poll_until([&] { return run.all_arrived(); }, 120.0)) << "logs in " << dir;
  const RunRecord r = run.record(run.settle());
  run.shutdown();
  Simulator sim(s, SimulatorOptions{});
  EXPECT_TRUE(same_trajectories(r, sim.run()));
}

/// The value of the sample line `name` (with its labels) in a /metrics text; -1 when absent.
double metric(const std::string& text, const std::string& name) {
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);)
    if (l.size() > name.size() && l.compare(0, name.size(), name) == 0 && l[name.size()] == ' ')
      return std::stod(l.substr(name.size() + 1));
  return -1.0;
}

// Issue 22, item 5: Prometheus scrapes the daemon's figures during a real-time run.
TEST_F(DdsTest, PrometheusScrapesTheDaemonsFiguresDuringARun) {
  const std::string file = scenario_path("doorway_8");
  const Scenario s = load_scenario(file);
  const std::string dir = scratch_dir("metrics");
  const int port = 18133 + domain_offset();
  FleetRunOptions o = options(file, 133, dir, /*lockstep=*/false);
  o.daemon_args = {"--http", "127.0.0.1:" + std::to_string(port), "--http-token-file", token_file(dir),
                   "--journal", dir + "/goals.sqlite", "--name", "fleet_daemon@metrics-test"};
  FleetRun run(s, o);
  run.start_all();
  ASSERT_TRUE(run.poll_until([&] { return run.latest_tick(0) >= 20; }, 60.0)) << "logs in " << dir;
  httplib::Client c("127.0.0.1", port);
  auto scrape = [&] {
    auto r = c.Get("/metrics");
    EXPECT_TRUE(r && r->status == 200);
    return r ? r->body : std::string();
  };
  const std::string first = scrape();
  EXPECT_NE(first.find("fleet_daemon_info{daemon=\"fleet_daemon@metrics-test\",role=\"primary\",world=\"doorway_8\",domain=\"" +
                       std::to_string(test_domain(133)) + "\",mode=\"real-time\",secured=\"false\",journal=\"true\"} 1"),
            std::string::npos)
      << first;
  EXPECT_GT(metric(first, "fleet_ticks_total"), 0.0) << first;
  EXPECT_EQ(metric(first, "fleet_agents_served"), 8.0) << first;
  EXPECT_GT(metric(first, "fleet_tick_compute_seconds_count"), 0.0) << first;
  EXPECT_EQ(metric(first, "fleet_tick_compute_seconds_bucket{le=\"+Inf\"}"),
            metric(first, "fleet_tick_compute_seconds_count"));
  EXPECT_EQ(metric(first, "fleet_goal_journal_writes_total"), 0.0) << first;
  // A goal from the page is journaled: the next scrapes count it.
  httplib::Headers h{{"Authorization", "Bearer web-view-test-token-0123"}};
  auto g = c.Post("/api/goal", h, R"({"agent":"a1","x":2.5,"y":1.5})", "application/json");
  ASSERT_TRUE(g);
  EXPECT_EQ(g->status, 200) << g->body;
  EXPECT_TRUE(run.poll_until([&] { return metric(scrape(), "fleet_goal_journal_writes_total") == 1.0; }, 5.0));
  const std::string later = scrape();
  EXPECT_GT(metric(later, "fleet_ticks_total"), metric(first, "fleet_ticks_total")) << later;
  EXPECT_GE(metric(later, "fleet_qp_components_total{path=\"fast\"}"),
            metric(first, "fleet_qp_components_total{path=\"fast\"}"));
  EXPECT_EQ(metric(later, "fleet_safety_violations_total"), 0.0) << later;
  run.shutdown();
}

}  // namespace
}  // namespace fleet::test
