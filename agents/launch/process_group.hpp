#pragma once
// Child processes started with fork/exec and always reaped: the destructor
// terminates (SIGTERM, then SIGKILL after a grace period) whatever is still running.
#include <sys/types.h>

#include <map>
#include <set>
#include <string>
#include <vector>

namespace fleet {

/// How a child ended once terminate_all asked it to.
struct ChildExit {
  pid_t pid = 0;
  std::string program;  ///< argv[0]'s file name
  bool killed = false;  ///< still running after the grace period: SIGKILLed
  int status = -1;      ///< its exit code, or 128 + the signal that ended it
  double seconds = 0.0; ///< from SIGTERM until it was reaped
};

class ProcessGroup {
 public:
  ProcessGroup() = default;
  ~ProcessGroup();
  ProcessGroup(const ProcessGroup&) = delete;
  ProcessGroup& operator=(const ProcessGroup&) = delete;

  /// Starts argv[0] with the given arguments; output goes to `log_path` when not
  /// empty (emptied at its first spawn in this group, appended to by later ones).
  /// Throws std::runtime_error when it cannot start.
  pid_t spawn(const std::vector<std::string>& argv, const std::string& log_path = {});
  /// Sends `sig`; true when the process was still ours.
  bool signal(pid_t pid, int sig);
  /// Waits up to `timeout_s` for pid to exit; returns its exit status, or -1.
  int wait(pid_t pid, double timeout_s);
  /// SIGTERM to every child, then SIGKILL to those still alive after `grace_s`
  /// (each program bounds its own teardown well below it: fleet/dds/teardown_guard.hpp);
  /// says how each ended.
  std::vector<ChildExit> terminate_all(double grace_s = 15.0);
  bool running(pid_t pid);
  /// Reaps the children that have ended by themselves (a crash, an early exit).
  std::vector<ChildExit> reap_exited();

 private:
  std::vector<pid_t> children_;
  std::map<pid_t, std::string> programs_;  ///< every child spawned: argv[0]'s file name
  std::set<std::string> logs_;              ///< log files this group has written (later spawns append)
  ChildExit exit_of(pid_t pid) const;     ///< pid and program, nothing known yet of its end
};

/// Directory of the running executable (to find sibling programs).
std::string executable_dir();

}  // namespace fleet
