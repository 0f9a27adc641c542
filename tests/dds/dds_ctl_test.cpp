// fleet_ctl against a real lockstep daemon and agents: the real binary, run as a
// subprocess (its output in files, its exit code, a timeout, never left running).
// Domains 127-129; the tests hold one ctest resource lock, so they never share one.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <memory>
#include <sstream>
#include <thread>

#include "dds_test_support.hpp"

using namespace fleet;
using namespace fleet::test;

namespace {

using Clock = std::chrono::steady_clock;

struct CtlResult {
  int code = -1;  ///< exit code; 128 + signal when killed
  std::string out, err;
  double seconds = 0.0;
};

/// One fleet_ctl process: started at construction, killed (if still running) and
/// reaped at destruction.
class CtlProcess {
 public:
  CtlProcess(const std::string& dir, int domain, std::vector<std::string> args) {
    static int serial = 0;
    const std::string base = dir + "/ctl_" + std::to_string(++serial);
    out_path_ = base + ".out";
    err_path_ = base + ".err";
    args.insert(args.begin(), {std::string(FLEET_BIN_DIR) + "/fleet_ctl", "--domain", std::to_string(domain)});
    // Everything the child needs is prepared before fork: after it, only exec-safe calls.
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    start_ = Clock::now();
    pid_ = fork();
    if (pid_ == 0) {
      const int out = open(out_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int err = open(err_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (out < 0 || err < 0 || dup2(out, 1) < 0 || dup2(err, 2) < 0) _exit(126);
      execv(argv[0], argv.data());
      _exit(127);
    }
  }
  ~CtlProcess() {
    if (pid_ <= 0) return;
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
  }
  CtlProcess(const CtlProcess&) = delete;
  CtlProcess& operator=(const CtlProcess&) = delete;

  pid_t pid() const { return pid_; }
  std::string out() const { return read_text(out_path_); }

  /// Waits for the exit (polling `run`'s recorder meanwhile, so that it keeps up with
  /// the lockstep fleet); kills it after `timeout_s`.
  CtlResult wait(double timeout_s, FleetRun* run) {
    CtlResult r;
    int status = 0;
    while (waitpid(pid_, &status, WNOHANG) == 0) {
      if (std::chrono::duration<double>(Clock::now() - start_).count() > timeout_s) {
        kill(pid_, SIGKILL);
        waitpid(pid_, &status, 0);
        break;
      }
      if (run)
        run->poll(0.01);
      else
        std::this_thread::sleep_for(std::chrono::milliseconds(5));  // no event to wait on for a child
    }
    pid_ = -1;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.seconds = std::chrono::duration<double>(Clock::now() - start_).count();
    r.out = read_text(out_path_);
    r.err = read_text(err_path_);
    return r;
  }

 private:
  pid_t pid_ = -1;
  std::string out_path_, err_path_;
  Clock::time_point start_;
};

std::string describe(const CtlResult& r) {
  return "exit " + std::to_string(r.code) + " after " + std::to_string(r.seconds) + " s\nstdout: " + r.out +
         "\nstderr: " + r.err;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

class CtlTest : public DdsTest {
 protected:
  /// The doorway fleet in lockstep on domain `id`, run until both agents have arrived:
  /// the daemon has no --max-time, so it goes on serving them (at rest) until shutdown.
  void start_fleet(int id, const std::string& name) {
    domain_ = test_domain(id);
    dir_ = scratch_dir("ctl_" + name);
    scenario_ = load_scenario(scenario_path("doorway"));
    FleetRunOptions o = options(scenario_path("doorway"), id, dir_);
    // fleet_ctl shares the 2 cores with a daemon and agents that tick as fast as they
    // can: wide margins keep an agent that is starved for a moment from being held stale.
    o.watchdog = 2.0;
    o.daemon_args = {"--lockstep-timeout", "1.5"};
    run_ = std::make_unique<FleetRun>(scenario_, o);
    run_->start_all();
    ASSERT_TRUE(run_->poll_until([&] { return run_->all_arrived(); }, 60.0)) << "logs in " << dir_;
  }

  CtlResult ctl(const std::vector<std::string>& args, double timeout_s = 20.0) {
    CtlProcess p(dir_, domain_, args);
    return p.wait(timeout_s, run_.get());
  }

  /// Whether agent i comes to rest within the goal tolerance of `goal`.
  bool reaches(std::size_t i, const Vec2& goal, double timeout_s) {
    return run_->poll_until([&] {
      const AgentState s = run_->latest(i);
      return (s.position - goal).norm() <= scenario_.controller.goal_tolerance && s.velocity.norm() < 1e-3;
    }, timeout_s);
  }

  void TearDown() override {
    if (run_) run_->shutdown();
    DdsTest::TearDown();
  }

  int domain_ = 0;
  std::string dir_;
  Scenario scenario_;
  std::unique_ptr<FleetRun> run_;
};

}  // namespace

TEST_F(CtlTest, GoalIsAcceptedAndTheAgentReachesIt) {
  start_fleet(127, "accepted");
  // a has arrived at (2, -0.5), right of the doorway wall; (3, -2) is in the open.
  const CtlResult r = ctl({"goal", "a", "3", "-2"});
  EXPECT_EQ(r.code, 0) << describe(r);
  EXPECT_TRUE(contains(r.out, " accepted: goal (3, -2)")) << describe(r);
  EXPECT_TRUE(r.out.rfind("goal request ", 0) == 0) << describe(r);
  EXPECT_TRUE(reaches(0, Vec2(3, -2), 30.0)) << "logs in " << dir_;
  ASSERT_TRUE(run_->poll_until([&] {
    const msg::AgentStatus* s = run_->status("a");
    return s && s->mode() == msg::MODE_ARRIVED && s->goal().x() == 3 && s->goal().y() == -2;
  }, 10.0));
  const CtlResult agents = ctl({"agents", "--json"});
  EXPECT_EQ(agents.code, 0) << describe(agents);
  EXPECT_TRUE(contains(agents.out, R"({"id":"a","mode":"arrived",)")) << describe(agents);
  EXPECT_TRUE(contains(agents.out, R"("goal":[3.0,-2.0])")) << describe(agents);
}

TEST_F(CtlTest, GoalInsideAWallIsRejectedWithTheDaemonsReason) {
  start_fleet(128, "wall");
  // (0, 2) is inside wall_upper (x in [-0.1, 0.1], y in [0.3, 3]).
  const CtlResult r = ctl({"goal", "a", "0", "2"});
  EXPECT_EQ(r.code, 1) << describe(r);
  EXPECT_TRUE(contains(r.out, " rejected: goal (0, 2) is inside a wall or out of bounds")) << describe(r);
  // The rejected goal leaves the agent where it was sent before.
  const msg::AgentStatus* s = run_->status("a");
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->goal().x(), 2.0);
  EXPECT_EQ(s->goal().y(), -0.5);
}

TEST_F(CtlTest, GoalForAnUnknownIdIsRejected) {
  start_fleet(129, "unknown");
  const CtlResult r = ctl({"goal", "ghost", "1", "1"});
  EXPECT_EQ(r.code, 1) << describe(r);
  EXPECT_TRUE(contains(r.out, " rejected: unknown agent id")) << describe(r);
  // A rejected id is no agent: listed only with --all.
  const CtlResult plain = ctl({"agents"});
  EXPECT_EQ(plain.code, 0) << describe(plain);
  EXPECT_FALSE(contains(plain.out, "ghost")) << describe(plain);
  const CtlResult all = ctl({"agents", "--all"});
  EXPECT_EQ(all.code, 0) << describe(all);
  EXPECT_TRUE(contains(all.out, "ghost")) << describe(all);
}

TEST_F(CtlTest, BadInputExitsTwoAndSendsNothing) {
  start_fleet(127, "bad_input");
  const std::vector<std::pair<std::vector<std::string>, std::string>> bad = {
      {{"goal", "a", "abc", "1"}, "X must be a number"},
      {{"goal", "a", "1", "2.5x"}, "Y must be a number"},
      {{"goal", "a", " 1", "0"}, "X must be a number"},
      {{"goal", "a", "0x10", "0"}, "X must be a number"},
      {{"goal", "a", "nan", "1"}, "X must be a finite number"},
      {{"goal", "a", "1", "inf"}, "Y must be a finite number"},
      {{"goal", "a", "1", "--", "-inf"}, "Y must be a finite number"},
      {{"goal", "a", "1e999", "0"}, "X must be a finite number"},
      {{"goal", "", "1", "1"}, "ID must be 1-200 bytes"},
      {{"goal", std::string(201, 'x'), "1", "1"}, "ID must be 1-200 bytes"},
      {{"goal", "a", "1"}, "Y is required"},
      {{"goal", "a", "1", "1", "--timeout", "soon"}, "--timeout"},
  };
  for (const auto& [args, message] : bad) {
    const CtlResult r = ctl(args);
    EXPECT_EQ(r.code, 2) << args[2] << ": " << describe(r);
    EXPECT_TRUE(contains(r.err, message)) << "expected '" << message << "': " << describe(r);
    EXPECT_TRUE(r.out.empty()) << describe(r);
    EXPECT_LT(r.seconds, 2.0) << "input is checked before DDS is joined: " << describe(r);
  }
  // The daemon logs each goal it hears of: a good one now is the first.
  const CtlResult good = ctl({"goal", "b", "3", "2"});
  EXPECT_EQ(good.code, 0) << describe(good);
  run_->shutdown();  // the daemon's log complete
  const std::string log = read_text(dir_ + "/daemon.log");
  const std::size_t first = log.find("goal request ");
  ASSERT_NE(first, std::string::npos) << log;
  EXPECT_EQ(log.find("goal request ", first + 1), std::string::npos)
      << "more goals than one reached the daemon: " << log;
}

// Issue 23: tasks through fleet_ctl. The daemon's reasons come back with exit 1; a
// robot doing a task refuses an operator's goal until the task is cancelled.
TEST_F(CtlTest, TasksAreAddedListedAndCancelledWithTheDaemonsReasons) {
  start_fleet(129, "tasks");
  const CtlResult bad_wall = ctl({"task", "add", "--id", "w", "--stop", "0,2"});
  EXPECT_EQ(bad_wall.code, 1) << describe(bad_wall);
  EXPECT_TRUE(contains(bad_wall.out, " rejected: task 'w', stop 1: (0, 2) is inside or against a wall"))
      << describe(bad_wall);
  const CtlResult bad_agent = ctl({"task", "add", "--id", "g", "--stop", "3,2", "--agent", "ghost"});
  EXPECT_EQ(bad_agent.code, 1) << describe(bad_agent);
  EXPECT_TRUE(contains(bad_agent.out, " rejected: agent 'ghost' is not in the fleet")) << describe(bad_agent);
  const CtlResult add = ctl({"task", "add", "--id", "patrol", "--agent", "a", "--repeat", "--stop", "3,-2,0.5",
                             "--stop", "3,2,0.5"});
  EXPECT_EQ(add.code, 0) << describe(add);
  EXPECT_TRUE(contains(add.out, " accepted: task 'patrol' queued")) << describe(add);
  const CtlResult again = ctl({"task", "add", "--id", "patrol", "--stop", "3,2"});
  EXPECT_EQ(again.code, 1) << describe(again);
  EXPECT_TRUE(contains(again.out, " rejected: task 'patrol' exists already")) << describe(again);
  CtlResult list;
  EXPECT_TRUE(run_->poll_until([&] {
    list = ctl({"task", "list", "--json"});
    return contains(list.out, R"("id":"patrol")") && contains(list.out, R"("laps":1)");
  }, 60.0)) << "a did not go round the patrol once: " << describe(list);
  EXPECT_TRUE(contains(list.out, R"("state":"active")")) << describe(list);
  EXPECT_TRUE(contains(list.out, R"("agent":"a")")) << describe(list);
  const CtlResult goal = ctl({"goal", "a", "-3", "2"});
  EXPECT_EQ(goal.code, 1) << describe(goal);
  EXPECT_TRUE(contains(goal.out, " rejected: agent 'a' is doing task 'patrol' (cancel the task first)"))
      << describe(goal);
  const CtlResult cancel = ctl({"task", "cancel", "patrol"});
  EXPECT_EQ(cancel.code, 0) << describe(cancel);
  EXPECT_TRUE(contains(cancel.out, " accepted: task 'patrol' cancelled")) << describe(cancel);
  const CtlResult twice = ctl({"task", "cancel", "patrol"});
  EXPECT_EQ(twice.code, 1) << describe(twice);
  EXPECT_TRUE(contains(twice.out, " rejected: task 'patrol' has already ended (cancelled)")) << describe(twice);
  const CtlResult table = ctl({"task", "list"});
  EXPECT_EQ(table.code, 0) << describe(table);
  EXPECT_TRUE(contains(table.out, "patrol")) << describe(table);
  EXPECT_TRUE(contains(table.out, "cancelled by task request ")) << describe(table);
  EXPECT_TRUE(contains(table.out, "1 task\n")) << describe(table);
  // a drives home (its start), then takes goals again.
  EXPECT_TRUE(reaches(0, scenario_.agents[0].start, 30.0)) << "logs in " << dir_;
  EXPECT_EQ(ctl({"goal", "a", "-3", "2"}).code, 0);
}

TEST_F(CtlTest, TaskBadInputExitsTwoAndSendsNothing) {
  start_fleet(127, "task_input");
  const std::vector<std::pair<std::vector<std::string>, std::string>> bad = {
      {{"task", "add"}, "--stop is required"},
      {{"task", "add", "--stop", "1"}, "--stop 1 must be X,Y or X,Y,DWELL"},
      {{"task", "add", "--stop", "1,2,3,4"}, "--stop 1 must be X,Y or X,Y,DWELL"},
      {{"task", "add", "--stop", "1,2", "--stop", "a,2"}, "--stop 2 X must be a number"},
      {{"task", "add", "--stop", "1,nan"}, "--stop 1 Y must be a finite number"},
      {{"task", "add", "--stop", "1,2,-1"}, "--stop 1 DWELL must be >= 0 s"},
      {{"task", "add", "--stop", "1,2", "--agent", std::string(201, 'x')}, "ID must be 1-200 bytes"},
      {{"task", "cancel"}, "ID is required"},
      {{"task"}, "A subcommand is required"},
  };
  for (const auto& [args, message] : bad) {
    const CtlResult r = ctl(args);
    EXPECT_EQ(r.code, 2) << args.size() << ": " << describe(r);
    EXPECT_TRUE(contains(r.err, message)) << "expected '" << message << "': " << describe(r);
    EXPECT_TRUE(r.out.empty()) << describe(r);
    EXPECT_LT(r.seconds, 2.0) << "input is checked before DDS is joined: " << describe(r);
  }
  run_->shutdown();
  EXPECT_EQ(read_text(dir_ + "/daemon.log").find("task request "), std::string::npos)
      << "a task request reached the daemon";
}

TEST_F(CtlTest, AgentsWorldAndWatchShowTheFleet) {
  start_fleet(128, "views");
  const CtlResult table = ctl({"agents"});
  EXPECT_EQ(table.code, 0) << describe(table);
  const std::vector<std::string> rows = lines_of(table.out);
  ASSERT_EQ(rows.size(), 2 + scenario_.agents.size()) << describe(table);
  EXPECT_EQ(rows.back().rfind("commanded by fleet_daemon@", 0), 0u) << describe(table);
  EXPECT_TRUE(contains(rows.back(), "; DDS Security off: anyone on domain 128 can command this fleet"))
      << describe(table);
  EXPECT_EQ(rows[0].rfind("ID  ", 0), 0u) << describe(table);
  for (std::size_t i = 0; i < scenario_.agents.size(); ++i) {
    EXPECT_EQ(rows[i + 1].rfind(scenario_.agents[i].id + " ", 0), 0u) << describe(table);
    EXPECT_TRUE(contains(rows[i + 1], " arrived ")) << describe(table);
  }
  EXPECT_TRUE(contains(rows[1], "(2.00, -0.50)")) << describe(table);  // a's position and goal

  const CtlResult json = ctl({"agents", "--json"});
  EXPECT_EQ(json.code, 0) << describe(json);
  EXPECT_EQ(json.out.rfind("[{\"id\":\"a\"", 0), 0u) << describe(json);
  EXPECT_TRUE(contains(json.out, "{\"id\":\"b\"")) << describe(json);

  const CtlResult world = ctl({"world"});
  EXPECT_EQ(world.code, 0) << describe(world);
  EXPECT_TRUE(contains(world.out, "world 'doorway': bounds (-4.00, -3.00) to (4.00, 3.00)")) << describe(world);
  EXPECT_TRUE(contains(world.out, "2 walls")) << describe(world);
  EXPECT_TRUE(contains(world.out, "wall 2: (0.100, 0.300) (0.100, 3.000) (-0.100, 3.000) (-0.100, 0.300)"))
      << describe(world);
  const CtlResult world_json = ctl({"world", "--json"});
  EXPECT_EQ(world_json.code, 0) << describe(world_json);
  // The shape of the daemon's web API /api/world (fleet/report/world_json.hpp).
  EXPECT_EQ(world_json.out.rfind(R"({"name":"doorway","dt":)", 0), 0u) << describe(world_json);
  EXPECT_TRUE(contains(world_json.out, R"("bounds":{"min":[-4.0,-3.0],"max":[4.0,3.0]},)")) << describe(world_json);
  EXPECT_TRUE(contains(world_json.out, R"("walls":[[[0.1,-3.0],[0.1,-0.3],[-0.1,-0.3],[-0.1,-3.0]],)"))
      << describe(world_json);

  const CtlResult watch = ctl({"watch", "--json", "--count", "3"});
  EXPECT_EQ(watch.code, 0) << describe(watch);
  const std::vector<std::string> events = lines_of(watch.out);
  ASSERT_EQ(events.size(), 3u) << describe(watch);
  for (const std::string& e : events) {
    EXPECT_TRUE(e.rfind(R"({"type":"status",)", 0) == 0 || e.rfind(R"({"type":"diagnostics",)", 0) == 0) << e;
    EXPECT_EQ(e.back(), '}') << e;
  }
}

TEST_F(CtlTest, WatchStopsCleanlyOnSigint) {
  start_fleet(129, "sigint");
  CtlProcess p(dir_, domain_, {"watch"});  // piped: JSON lines
  ASSERT_TRUE(run_->poll_until([&] { return contains(p.out(), "\n"); }, 15.0)) << "no line from watch";
  kill(p.pid(), SIGINT);
  const CtlResult r = p.wait(10.0, run_.get());
  EXPECT_EQ(r.code, 0) << describe(r);
}

// No fleet on the domain at all: every command gives up after --wait with exit 3.
TEST_F(CtlTest, WithoutADaemonEveryCommandExitsThree) {
  dir_ = scratch_dir("ctl_no_daemon");
  domain_ = test_domain(128);
  for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
           {"agents"}, {"goal", "a", "1", "1"}, {"watch", "--count", "1"}, {"world"}}) {
    std::vector<std::string> a = args;
    a.insert(a.end(), {"--wait", "0.5"});
    const CtlResult r = ctl(a);
    EXPECT_EQ(r.code, 3) << args[0] << ": " << describe(r);
    EXPECT_TRUE(contains(r.err, "no fleet daemon on DDS domain " + std::to_string(domain_))) << describe(r);
    EXPECT_TRUE(r.out.empty()) << describe(r);
  }
}
