#pragma once
// Fixtures for the DDS integration tests: each test owns a domain id (so ctest -j
// cannot cross-talk), real daemon and agent processes, and cleans up after itself.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "fleet/dds/profiles.hpp"
#include "fleet/scenario/scenario_loader.hpp"
#include "fleet_run.hpp"

namespace fleet::test {

/// Every DDS test process (and, by inheritance, the daemon and agents it starts)
/// keeps its traffic on this host: UDP on 127.0.0.1, no
/// multicast on the LAN. Set at static initialisation, before any participant;
/// a profile the user chose with FASTRTPS_DEFAULT_PROFILES_FILE wins.
inline const std::string kTestProfile = dds::use_profile_unless_set(dds::local_host_profile());

inline std::string scenario_path(const std::string& name) {
  return std::string(FLEET_SCENARIO_DIR) + "/" + name + ".yaml";
}

/// Added to every test's domain id (FLEET_TEST_DOMAIN_OFFSET, default 0): two
/// checkouts that run the DDS suite on one machine at once must use different
/// offsets (ids stay within 0-232: the tests use 101-139, 170-174 (netfault) and 175-187, and
/// TCP ports 18000 + domain for the web view; -100 moves them to 1-87), or their fleets meet.
inline int domain_offset() {
  const char* v = std::getenv("FLEET_TEST_DOMAIN_OFFSET");
  return v ? std::atoi(v) : 0;
}
inline int test_domain(int id) { return id + domain_offset(); }

/// A scratch directory for logs and generated scenario files (per domain offset,
/// so that parallel checkouts do not share it either).
inline std::string scratch_dir(const std::string& test) {
  const int offset = domain_offset();
  const std::string dir = std::filesystem::temp_directory_path().string() + "/fleet_dds_" +
                          (offset ? std::to_string(offset) + "_" : std::string()) + test;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::string write_file(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
  return path;
}

/// The whole of a text file (a process's log); empty when it cannot be read.
inline std::string read_text(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

#ifdef FLEET_BIN_DIR
struct Exit {
  int code;            ///< the exit code; -1 when killed by a signal
  std::string output;  ///< stdout and stderr
};
/// Runs "PROGRAM ARGS..." (a program of the build, words split by the shell) to its
/// end, its output into `log`.
inline Exit run_program(const std::string& args, const std::string& log) {
  const int rc = std::system((std::string(FLEET_BIN_DIR) + "/" + args + " >" + log + " 2>&1").c_str());
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, read_text(log)};
}
#endif

/// Shared-memory segments of killed processes are left in /dev/shm; remove them
/// (fleet programs use none, but a plain Fast DDS participant of a test may).
inline void clean_shared_memory() {
  if (std::system("command -v fastdds >/dev/null 2>&1") == 0)
    (void)std::system("fastdds shm clean >/dev/null 2>&1");
}

/// Every DDS test cleans the shared-memory segments its processes may leave.
class DdsTest : public ::testing::Test {
 protected:
  void TearDown() override { clean_shared_memory(); }
};

/// Whether a run over DDS drove every agent exactly as the in-process simulator did:
/// the same number of ticks (the record ends where the simulator's does) and the same
/// positions, bit for bit; the first difference is named. `min_ticks` guards against
/// comparing two runs that barely started.
inline ::testing::AssertionResult same_trajectories(const RunRecord& dds, const RunRecord& local,
                                                    std::size_t min_ticks = 100) {
  if (dds.agents.size() != local.agents.size())
    return ::testing::AssertionFailure() << dds.agents.size() << " agents recorded, " << local.agents.size()
                                         << " simulated";
  for (std::size_t i = 0; i < local.agents.size(); ++i) {
    const auto& a = dds.agents[i].position;
    const auto& b = local.agents[i].position;
    if (a.size() != b.size())
      return ::testing::AssertionFailure() << "agent " << i << ": " << a.size() << " ticks recorded, " << b.size()
                                           << " simulated";
    if (a.size() < min_ticks)
      return ::testing::AssertionFailure() << "agent " << i << ": only " << a.size() << " ticks";
    for (std::size_t k = 0; k < a.size(); ++k)
      if (!(a[k] == b[k]))
        return ::testing::AssertionFailure() << "agent " << i << " tick " << k << ": (" << a[k].x() << ", "
                                             << a[k].y() << ") recorded, (" << b[k].x() << ", " << b[k].y()
                                             << ") simulated";
  }
  return ::testing::AssertionSuccess();
}

#ifdef FLEET_BIN_DIR
/// Once both agents of a real-time run are ticking: `fleet_ctl goal a -3 2` (its output
/// must say accepted), for the tests of accepted goals that outlive a daemon.
inline ::testing::AssertionResult send_accepted_goal(FleetRun& run, int domain, const std::string& dir) {
  if (!run.poll_until([&] { return run.latest_tick(0) >= 10 && run.latest_tick(1) >= 10; }, 60.0))
    return ::testing::AssertionFailure() << "the agents did not tick; logs in " << dir;
  const Exit goal = run_program("fleet_ctl goal a -3 2 --domain " + std::to_string(test_domain(domain)),
                                dir + "/ctl_goal.log");
  if (goal.code != 0 || goal.output.find(" accepted: goal (-3, 2)") == std::string::npos)
    return ::testing::AssertionFailure() << "fleet_ctl goal: exit " << goal.code << ": " << goal.output;
  return ::testing::AssertionSuccess();
}
#endif

/// Agent i's status says arrived, and its newest recorded state is within 5 cm of `goal`.
inline bool arrived_at(const FleetRun& run, const Scenario& s, std::size_t i, const Vec2& goal) {
  const msg::AgentStatus* st = run.status(s.agents[i].id);
  return st && st->mode() == msg::MODE_ARRIVED && (run.latest(i).position - goal).norm() < 0.05;
}

inline FleetRunOptions options(const std::string& file, int domain, const std::string& logs,
                               bool lockstep = true) {
  FleetRunOptions o;
  o.scenario_file = file;
  o.domain = test_domain(domain);
  o.lockstep = lockstep;
  o.log_dir = logs;
  return o;
}

}  // namespace fleet::test
