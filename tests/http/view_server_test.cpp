// The web view's HTTP adapter in process, on a free loopback port: the API, the
// token, bad input, event streams for many clients at once, recorded runs.
#include "fleet/http/view_server.hpp"  // first: httplib.h defines macros Eigen's headers trip on

#include <gtest/gtest.h>
#include <httplib.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

namespace fleet::http {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kToken = "0123456789abcdef0123";

// What the daemon's loop does: decides goals, and publishes snapshots.
GoalOutcome decide(const std::string& id, const Vec2& g) {
  if (id != "a") return {GoalOutcome::Kind::UnknownAgent, "web goal 1 rejected: unknown agent id"};
  if (g.x() > 5.0) return {GoalOutcome::Kind::Rejected, "web goal 1 rejected: the goal is inside wall 'w'"};
  return {GoalOutcome::Kind::Accepted, "web goal 1 accepted: goal (1, 2)"};
}

class ViewServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("fleet_view_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_ / "web");
    fs::create_directories(dir_ / "runs");
    std::ofstream(dir_ / "web" / "index.html") << "<html>fleet</html>";
    std::ofstream(dir_ / "runs" / "doorway_s1.csv") << "t,agent,x,y,vx,vy,ux,uy,ux_nominal,uy_nominal,mode\n";
    std::ofstream(dir_ / "runs" / "doorway_s1_world.json") << R"({"name":"doorway"})";
    std::ofstream(dir_ / "runs" / "latency_a.csv") << "state_tick,latency_ms\n";
    std::ofstream(dir_ / "secret.csv") << "t,agent,x,y,\n";
  }
  void TearDown() override {
    server_.reset();
    fs::remove_all(dir_);
  }
  void start(int max_streams = 128, double goal_timeout = 2.0) {
    ViewServerOptions o;
    o.host = "127.0.0.1";
    o.port = 0;
    o.token = kToken;
    o.assets_dir = (dir_ / "web").string();
    o.runs_dir = (dir_ / "runs").string();
    o.max_streams = max_streams;
    o.goal_timeout_s = goal_timeout;
    server_ = std::make_unique<ViewServer>(view_, goals_, o);
  }
  void publish(std::uint64_t tick) {
    AgentView a;
    a.id = "a";
    a.position = Vec2(1.0, -2.0);
    a.radius = 0.2;
    a.mode = "navigating";
    a.goal = Vec2(3.0, 0.0);
    a.path = {Vec2(1.0, -2.0), Vec2(3.0, 0.0)};
    DiagnosticsView d;
    d.coordinator = "fleet_daemon@host-a";
    d.tick = tick;
    d.compute_ms = 0.5;
    view_.publish(tick, 0.05 * static_cast<double>(tick), {a}, d, 1e6 + static_cast<double>(tick));
  }
  httplib::Client client() {
    httplib::Client c("127.0.0.1", server_->port());
    c.set_read_timeout(5, 0);
    return c;
  }
  httplib::Result post_goal(const std::string& body, const std::string& token = kToken) {
    httplib::Headers h;
    if (!token.empty()) h.emplace("Authorization", "Bearer " + token);
    return client().Post("/api/goal", h, body, "application/json");
  }
  // Decides goals as the daemon's loop would, until stopped.
  std::thread daemon_loop(std::atomic<bool>& stop) {
    return std::thread([this, &stop] {
      while (!stop) {
        goals_.drain(decide);
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
    });
  }

  fs::path dir_;
  LiveView view_{R"({"name":"doorway","walls":[]})"};
  GoalInbox goals_;
  std::unique_ptr<ViewServer> server_;
};

TEST_F(ViewServerTest, ServesThePageTheWorldTheAgentsAndTheDiagnostics) {
  start();
  publish(7);
  auto c = client();
  auto page = c.Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_EQ(page->body, "<html>fleet</html>");
  EXPECT_EQ(c.Get("/api/world")->body, R"({"name":"doorway","walls":[]})");
  const json agents = json::parse(c.Get("/api/agents")->body);
  EXPECT_EQ(agents["tick"], 7);
  ASSERT_EQ(agents["agents"].size(), 1u);
  EXPECT_EQ(agents["agents"][0]["id"], "a");
  EXPECT_EQ(agents["agents"][0]["x"], 1.0);
  EXPECT_EQ(agents["agents"][0]["y"], -2.0);
  EXPECT_EQ(agents["agents"][0]["goal"], json::array({3.0, 0.0}));
  EXPECT_TRUE(agents["agents"][0]["pseudo_goal"].is_null());
  EXPECT_EQ(agents["agents"][0]["path"].size(), 2u);
  const json diagnostics = json::parse(c.Get("/api/diagnostics")->body);
  EXPECT_EQ(diagnostics["compute_ms"], 0.5);
  EXPECT_EQ(diagnostics["coordinator"], "fleet_daemon@host-a");
  EXPECT_EQ(diagnostics["secured"], false) << "the view must say that the fleet is open to anyone on the domain";
  const auto missing = c.Get("/api/nothing");
  EXPECT_EQ(missing->status, 404);
  EXPECT_NE(missing->body.find("no such resource"), std::string::npos);
}

TEST_F(ViewServerTest, AGoalNeedsTheTokenAndIsDecidedByTheDaemonsLoop) {
  start();
  std::atomic<bool> stop{false};
  std::thread loop = daemon_loop(stop);
  const std::string ok = R"({"agent":"a","x":1,"y":2})";
  auto r = post_goal(ok, "");
  EXPECT_EQ(r->status, 401);
  EXPECT_NE(json::parse(r->body)["reason"].get<std::string>().find("token"), std::string::npos);
  EXPECT_EQ(post_goal(ok, "wrong-token-wrong-token")->status, 401);
  r = post_goal(ok);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(json::parse(r->body)["accepted"], true);
  EXPECT_EQ(json::parse(r->body)["reason"], "web goal 1 accepted: goal (1, 2)");
  r = post_goal(R"({"agent":"a","x":9,"y":2})");
  EXPECT_EQ(r->status, 422);
  EXPECT_NE(json::parse(r->body)["reason"].get<std::string>().find("inside wall"), std::string::npos);
  r = post_goal(R"({"agent":"nobody","x":1,"y":2})");
  EXPECT_EQ(r->status, 404);
  EXPECT_NE(json::parse(r->body)["reason"].get<std::string>().find("unknown agent"), std::string::npos);
  stop = true;
  loop.join();
}

TEST_F(ViewServerTest, MalformedGoalsAreRefusedNamingWhatIsWrongAndNothingIsQueued) {
  start();
  const std::pair<std::string, std::string> cases[] = {
      {"not json", "JSON object"},
      {"[1, 2]", "JSON object"},
      {R"({"x":1,"y":2})", "'agent'"},
      {R"({"agent":"","x":1,"y":2})", "'agent'"},
      {R"({"agent":7,"x":1,"y":2})", "'agent'"},
      {R"({"agent":"a","x":"one","y":2})", "'x' must be a number"},
      {R"({"agent":"a","x":1})", "'y' is missing"},
      {R"({"agent":"a","x":1,"y":null})", "'y' must be a number"},
  };
  for (const auto& [body, why] : cases) {
    auto r = post_goal(body);
    ASSERT_TRUE(r) << body;
    EXPECT_EQ(r->status, 400) << body;
    EXPECT_NE(json::parse(r->body)["reason"].get<std::string>().find(why), std::string::npos) << body << ": " << r->body;
  }
  // A number beyond a double is a parse error or infinite: refused either way.
  EXPECT_EQ(post_goal(R"({"agent":"a","x":1e999,"y":2})")->status, 400);
  int queued = 0;
  goals_.drain([&](const std::string&, const Vec2&) { return ++queued, GoalOutcome{}; });
  EXPECT_EQ(queued, 0);
}

TEST_F(ViewServerTest, AHugeBodyIsRefusedAndAnUndecidedGoalTimesOutWithdrawn) {
  start(128, 0.2);
  const auto r = post_goal(std::string(1 << 20, ' '));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 413);
  // Nobody drains: the daemon did not answer in time, and the goal is not applied later.
  const auto late = post_goal(R"({"agent":"a","x":1,"y":2})");
  EXPECT_EQ(late->status, 504);
  int applied = 0;
  goals_.drain([&](const std::string&, const Vec2&) { return ++applied, GoalOutcome{}; });
  EXPECT_EQ(applied, 0);
}

TEST_F(ViewServerTest, AHundredPageClientsStreamSnapshotsWhileTheApiAnswers) {
  start();
  publish(1);
  constexpr int kClients = 100;
  std::atomic<int> done{0};
  std::vector<std::thread> clients;
  for (int i = 0; i < kClients; ++i)
    clients.emplace_back([this, &done] {
      httplib::Client c("127.0.0.1", server_->port());
      c.set_read_timeout(20, 0);
      std::string got;
      int events = 0;
      c.Get("/api/events", [&](const char* data, size_t n) {
        got.append(data, n);
        for (std::size_t at; (at = got.find("\n\n")) != std::string::npos; got.erase(0, at + 2))
          events += got.compare(0, 15, "event: snapshot") == 0;
        return events < 3;  // then it goes away
      });
      if (events >= 3) ++done;
    });
  std::uint64_t tick = 1;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (done < kClients && std::chrono::steady_clock::now() < until) {
    publish(++tick);
    const auto r = client().Get("/api/agents");  // the API still answers beside the open streams
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 200);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  for (auto& t : clients) t.join();
  EXPECT_EQ(done, kClients);
  // Every stream's worker is free again once its client left.
  for (int i = 0; i < 100 && server_->open_streams() > 0; ++i) {
    publish(++tick);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_EQ(server_->open_streams(), 0);
}

TEST_F(ViewServerTest, StreamsBeyondTheLimitAreRefusedWith503) {
  start(2);
  std::atomic<bool> release{false};
  std::atomic<int> open{0};
  std::vector<std::thread> held;
  for (int i = 0; i < 2; ++i)
    held.emplace_back([&] {
      httplib::Client c("127.0.0.1", server_->port());
      c.Get("/api/events", [&](const char*, size_t) {
        ++open;
        return !release.load();
      });
    });
  for (int i = 0; i < 200 && server_->open_streams() < 2; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_EQ(server_->open_streams(), 2);
  const auto third = client().Get("/api/events");
  ASSERT_TRUE(third);
  EXPECT_EQ(third->status, 503);
  release = true;
  for (int i = 0; i < 100 && open < 2; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  server_.reset();  // ends the held streams
  for (auto& t : held) t.join();
}

TEST_F(ViewServerTest, RecordedRunsAreListedAndServedButNothingOutsideTheirDirectory) {
  start();
  auto c = client();
  EXPECT_EQ(json::parse(c.Get("/api/runs")->body)["runs"], json::array({"doorway_s1"}));
  EXPECT_EQ(c.Get("/api/runs/doorway_s1/world.json")->body, R"({"name":"doorway"})");
  const auto csv = c.Get("/api/runs/doorway_s1/trajectory.csv");
  EXPECT_EQ(csv->status, 200);
  EXPECT_EQ(csv->body.rfind("t,agent,x,y", 0), 0u);
  EXPECT_EQ(c.Get("/api/runs/..%2Fsecret/trajectory.csv")->status, 404);
  EXPECT_EQ(c.Get("/api/runs/../secret/trajectory.csv")->status, 404);
  EXPECT_EQ(c.Get("/api/runs/nothing/trajectory.csv")->status, 404);
  EXPECT_FALSE(RunLibrary::plain_name(".hidden"));
  EXPECT_FALSE(RunLibrary::plain_name("a/b"));
  EXPECT_TRUE(RunLibrary::plain_name("doorway_dds_spgp_s1"));
}

// httplib's own socket options would let a second server share the port (SO_REUSEPORT).
TEST_F(ViewServerTest, ASecondServerOnTheSamePortIsRefusedNotShared) {
  start();
  ViewServerOptions o;
  o.port = server_->port();
  o.token = kToken;
  LiveView other_view("{}");
  GoalInbox other_goals;
  try {
    ViewServer second(other_view, other_goals, o);
    ADD_FAILURE() << "a second server bound port " << o.port;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot listen on 127.0.0.1:" + std::to_string(o.port)), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(client().Get("/api/world")->status, 200);  // the first still serves
}

TEST(ListenAddress, HostAndPortAreParsedAndNonsenseIsNamed) {
  std::string host;
  int port = 0;
  parse_listen_address("127.0.0.1:8080", host, port);
  EXPECT_EQ(host, "127.0.0.1");
  EXPECT_EQ(port, 8080);
  parse_listen_address("9000", host, port);
  EXPECT_EQ(host, "127.0.0.1");
  EXPECT_EQ(port, 9000);
  for (const char* bad : {"127.0.0.1:", "127.0.0.1:http", "127.0.0.1:70000", "127.0.0.1:80x"})
    EXPECT_THROW(parse_listen_address(bad, host, port), std::invalid_argument) << bad;
  EXPECT_EQ(random_token().size(), 32u);
  EXPECT_NE(random_token(), random_token());
}

// Issue 23: tasks through the web view's API, decided by the daemon's loop (here a
// stand-in that accepts stops left of x = 5 and lists what it accepted).
TEST(ViewServerTasks, AreAddedListedAndCancelledWithTheTokenAndBadBodiesAreRefusedByName) {
  LiveView view{R"({"name":"doorway","walls":[]})"};
  GoalInbox goals;
  TaskInbox tasks{8, "task requests"};
  ViewServerOptions o;
  o.port = 0;
  o.token = kToken;
  o.goal_timeout_s = 2.0;
  ViewServer server(view, goals, o, nullptr, &tasks);
  std::vector<Task> accepted;
  std::atomic<bool> stop{false};
  std::thread loop([&] {
    while (!stop) {
      tasks.drain([&](const TaskCall& c) {
        if (c.kind == TaskCall::Kind::List) {
          json list = json::array();
          for (const Task& t : accepted) list.push_back({{"id", t.id}, {"stops", t.stops.size()}});
          return TaskOutcome{TaskOutcome::Kind::Accepted, "", list.dump()};
        }
        if (c.kind == TaskCall::Kind::Cancel)
          return TaskOutcome{TaskOutcome::Kind::Rejected, "web task request 2 rejected: no task '" + c.id + "'", ""};
        for (const TaskStop& s : c.task.stops)
          if (s.position.x() > 5.0) return TaskOutcome{TaskOutcome::Kind::Rejected, "rejected: stop inside a wall", ""};
        accepted.push_back(c.task);
        return TaskOutcome{TaskOutcome::Kind::Accepted, "accepted: task '" + c.task.id + "' queued", ""};
      });
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  });
  httplib::Client c("127.0.0.1", server.port());
  c.set_read_timeout(5, 0);
  httplib::Headers auth{{"Authorization", "Bearer " + kToken}};
  auto post = [&](const std::string& path, const std::string& body, const httplib::Headers& h) {
    return c.Post(path.c_str(), h, body, "application/json");
  };
  const std::string ok = R"({"id":"p1","stops":[[1,2],[3,-2,1.5]],"repeat":true,"agent":"a","priority":2})";
  EXPECT_EQ(post("/api/tasks", ok, {})->status, 401);
  auto r = post("/api/tasks", ok, auth);
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(json::parse(r->body)["reason"], "accepted: task 'p1' queued");
  ASSERT_EQ(accepted.size(), 1u);
  EXPECT_EQ(accepted[0].stops[1].position, Vec2(3, -2));
  EXPECT_EQ(accepted[0].stops[1].dwell_s, 1.5);
  EXPECT_TRUE(accepted[0].repeat);
  EXPECT_EQ(accepted[0].agent, "a");
  EXPECT_EQ(accepted[0].priority, 2);
  r = post("/api/tasks", R"({"stops":[[1,2]]})", auth);
  ASSERT_EQ(r->status, 200);
  EXPECT_EQ(json::parse(r->body)["id"].get<std::string>().rfind("web-", 0), 0u) << "an id is made up";
  EXPECT_EQ(post("/api/tasks", R"({"stops":[[9,2]]})", auth)->status, 422);
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"[1,2]", "the body must be a JSON object"},
      {R"({"stops":[]})", "'stops' must be an array of 1 to 100 stops"},
      {R"({"stops":[[1]]})", "stop 1 must be [x, y] or [x, y, dwell]"},
      {R"({"stops":[[1,2],[1,"y"]]})", "stop 2: y must be a finite number"},
      {R"({"stops":[[1,2,1e999]]})", "the body must be a JSON object"},
      {R"({"stops":[[1,2]],"repeat":"yes"})", "'repeat' must be true or false"},
      {R"({"stops":[[1,2]],"agent":7})", "'agent' must be a string"},
      {R"({"stops":[[1,2]],"priority":1.5})", "'priority' must be an integer"},
  };
  for (const auto& [body, reason] : bad) {
    r = post("/api/tasks", body, auth);
    EXPECT_EQ(r->status, 400) << body;
    EXPECT_NE(r->body.find(reason), std::string::npos) << body << ": " << r->body;
  }
  EXPECT_EQ(accepted.size(), 2u) << "no bad body reached the loop";
  const auto list = c.Get("/api/tasks");
  ASSERT_EQ(list->status, 200);
  EXPECT_EQ(json::parse(list->body).size(), 2u);
  r = post("/api/tasks/zz/cancel", "{}", auth);
  EXPECT_EQ(r->status, 422);
  EXPECT_EQ(json::parse(r->body)["reason"], "web task request 2 rejected: no task 'zz'");
  EXPECT_EQ(post("/api/tasks/zz/cancel", "{}", {})->status, 401);
  stop = true;
  loop.join();
}

TEST(ViewServerTasks, AServerWithoutATaskInboxSaysSo) {
  LiveView view{R"({"name":"doorway","walls":[]})"};
  GoalInbox goals;
  ViewServerOptions o;
  o.port = 0;
  o.token = kToken;
  ViewServer server(view, goals, o);
  httplib::Client c("127.0.0.1", server.port());
  const auto r = c.Get("/api/tasks");
  EXPECT_EQ(r->status, 404);
  EXPECT_NE(r->body.find("this daemon takes no tasks"), std::string::npos);
}

}  // namespace
}  // namespace fleet::http
