#pragma once
// Fast DDS 2.9.1 can deadlock while a participant is deleted as remote participants
// leave (upstream eProsima/Fast-DDS issue 6502: ResourceEvent::unregister_timer waits
// for the event thread, which waits in PDP::check_remote_participant_liveliness for
// the PDP mutex a receive thread holds while it too unregisters a timer), and a
// writer with a large history takes seconds to delete when a reader still lags (its
// ~StatefulWriter releases each sample under the writer's lock, while the event
// thread's periodic heartbeat rebuilds the GAPs of the ever holier history). A program
// that has written everything it owes arms this guard before it tears DDS down: if
// the teardown has not finished within the bound, the guard says so on stderr and
// ends the process with the exit code it was given. It uses _exit: destructors and
// atexit handlers would wait on the same locks.
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

namespace fleet::dds {

/// Seconds a program gives its DDS teardown (a healthy one takes well under one;
/// launchers give their children three times as long before SIGKILL).
constexpr double kTeardownSeconds = 5.0;

class TeardownGuard {
 public:
  /// Armed from now: `seconds` of wall time for everything until this guard is destroyed
  /// (the environment's FLEET_TEARDOWN_SECONDS, when set, replaces it: time to attach gdb).
  /// Flushes stdout and stderr first: what was printed is out before any teardown.
  TeardownGuard(std::string program, double seconds, int exit_code);
  ~TeardownGuard();  ///< disarms it
  TeardownGuard(const TeardownGuard&) = delete;
  TeardownGuard& operator=(const TeardownGuard&) = delete;

 private:
  std::mutex mutex_;
  std::condition_variable done_;
  bool finished_ = false;
  std::thread watch_;
};

}  // namespace fleet::dds
