#include "process_group.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <thread>

namespace fleet {

namespace {
/// A waitpid status as one number: the exit code, or 128 + the signal that ended it.
int exit_status(int wstatus) { return WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : 128 + WTERMSIG(wstatus); }
}  // namespace

ProcessGroup::~ProcessGroup() { terminate_all(); }

ChildExit ProcessGroup::exit_of(pid_t pid) const {
  ChildExit e;
  e.pid = pid;
  if (const auto it = programs_.find(pid); it != programs_.end()) e.program = it->second;
  return e;
}

pid_t ProcessGroup::spawn(const std::vector<std::string>& argv, const std::string& log_path) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  // A log starts empty in this group (a rerun into the same --out-dir left the last
  // run's lines, and a verdict read from the log counted both); a process restarted
  // within the run appends to its predecessor's.
  const bool first = !log_path.empty() && logs_.insert(log_path).second;
  const int log_flags = O_WRONLY | O_CREAT | (first ? O_TRUNC : O_APPEND);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("cannot fork to start " + argv[0]);
  if (pid == 0) {
    // Children die with their launcher, even when it crashes: no orphans left on
    // the domain to disturb the next run.
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);
    if (!log_path.empty()) {
      const int fd = open(log_path.c_str(), log_flags, 0644);
      if (fd >= 0) {
        dup2(fd, STDOUT_FILENO);
        dup2(fd, STDERR_FILENO);
        close(fd);
      }
    }
    execv(args[0], args.data());
    _exit(127);
  }
  children_.push_back(pid);
  programs_[pid] = argv[0].substr(argv[0].find_last_of('/') + 1);
  return pid;
}

bool ProcessGroup::signal(pid_t pid, int sig) {
  if (std::find(children_.begin(), children_.end(), pid) == children_.end()) return false;
  return ::kill(pid, sig) == 0;
}

bool ProcessGroup::running(pid_t pid) {
  if (std::find(children_.begin(), children_.end(), pid) == children_.end()) return false;
  int status = 0;
  const pid_t r = waitpid(pid, &status, WNOHANG);
  if (r == pid) {
    children_.erase(std::find(children_.begin(), children_.end(), pid));
    return false;
  }
  return true;
}

std::vector<ChildExit> ProcessGroup::reap_exited() {
  std::vector<ChildExit> exits;
  for (auto it = children_.begin(); it != children_.end();) {
    int status = 0;
    if (waitpid(*it, &status, WNOHANG) != *it) {
      ++it;
      continue;
    }
    ChildExit e = exit_of(*it);
    e.status = exit_status(status);
    exits.push_back(e);
    it = children_.erase(it);
  }
  return exits;
}

int ProcessGroup::wait(pid_t pid, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (true) {
    int status = 0;
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) {
      children_.erase(std::remove(children_.begin(), children_.end(), pid), children_.end());
      return exit_status(status);
    }
    if (r < 0 || std::chrono::steady_clock::now() > end) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

std::vector<ChildExit> ProcessGroup::terminate_all(double grace_s) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<ChildExit> exits;
  for (pid_t pid : children_) {
    ::kill(pid, SIGTERM);
    exits.push_back(exit_of(pid));
  }
  auto reaped = [&](pid_t pid, int status) {
    for (ChildExit& e : exits)
      if (e.pid == pid) {
        e.status = exit_status(status);
        e.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      }
  };
  const auto end = t0 + std::chrono::duration<double>(grace_s);
  while (!children_.empty() && std::chrono::steady_clock::now() < end) {
    for (auto it = children_.begin(); it != children_.end();) {
      int status = 0;
      if (waitpid(*it, &status, WNOHANG) == *it) {
        reaped(*it, status);
        it = children_.erase(it);
      } else {
        ++it;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  for (pid_t pid : children_) {
    ::kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    reaped(pid, status);
    for (ChildExit& e : exits) e.killed = e.killed || e.pid == pid;
  }
  children_.clear();
  return exits;
}

std::string executable_dir() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return ".";
  std::string path(buf, static_cast<std::size_t>(n));
  return path.substr(0, path.find_last_of('/'));
}

}  // namespace fleet
