#pragma once
// fleet_ctl's subcommands; each returns the process's exit code (below) and throws
// UsageError for bad input, anything else for a DDS failure.
#include <atomic>
#include <cstdint>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "fleet/dds/teardown_guard.hpp"
#include "fleet_view.hpp"

namespace fleet::ctl {

enum ExitCode : int {
  kExitOk = 0,
  kExitRejected = 1,  ///< the daemon rejected the goal or task request
  kExitUsage = 2,     ///< bad usage or input: nothing was sent
  kExitNoAnswer = 3,  ///< no daemon within --wait, or no answer within --timeout
  kExitFailure = 4,   ///< DDS or credentials failure
};

struct GoalArgs {
  std::string id, x, y;  ///< as typed: checked before anything is sent
  double timeout = 5.0;  ///< s for the daemon's answer, once it is found
};

struct TaskAddArgs {
  std::vector<std::string> stops;  ///< "X,Y" or "X,Y,DWELL", as typed
  std::string id, agent;           ///< id "": one is made up
  int priority = 0;
  bool repeat = false;
  double timeout = 5.0;
};

struct WatchArgs {
  bool json = false;        ///< one JSON object per line even on a terminal
  std::uint64_t count = 0;  ///< lines (or redraws) after which to exit; 0: until signalled
  double interval = 1.0;    ///< s between diagnostics lines (the daemon sends one per tick)
};

int run_agents(const CtlOptions& o, bool json, bool all, const std::atomic<bool>& stop);
int run_goal(const CtlOptions& o, const GoalArgs& g, const std::atomic<bool>& stop);
int run_watch(const CtlOptions& o, const WatchArgs& w, const std::atomic<bool>& stop);
int run_task_add(const CtlOptions& o, const TaskAddArgs& a, const std::atomic<bool>& stop);
int run_task_cancel(const CtlOptions& o, const std::string& id, double timeout, const std::atomic<bool>& stop);
int run_task_list(const CtlOptions& o, bool json, const std::atomic<bool>& stop);
int run_world(const CtlOptions& o, bool json, const std::atomic<bool>& stop);

/// Waits for the daemon; on failure says so on stderr (exit kExitNoAnswer).
bool found_daemon(FleetView& view, const CtlOptions& o);

/// Runs `body` (returning the exit code) on a view of the fleet, then tears the view's
/// DDS participant down within a bound (fleet/dds/teardown_guard.hpp): what the
/// command printed is out first, and a Fast DDS teardown deadlock ends the process
/// with the command's own exit code.
template <class Body>
int with_view(const CtlOptions& o, const std::atomic<bool>& stop, Body body) {
  std::optional<dds::TeardownGuard> teardown;  // outlives the view
  FleetView view(o, stop);
  const int rc = body(view);
  std::cout.flush();
  teardown.emplace("fleet_ctl", dds::kTeardownSeconds, rc);
  return rc;
}

}  // namespace fleet::ctl
