#pragma once
// The participant lease every fleet program announces, and what a process that was
// stopped must do about it (docs/wire-protocol.md, "Participant lease"). Seconds.
//
// A peer drops a participant it has heard nothing from for a lease. A process stopped
// (SIGSTOP, a paused VM, a starved host) for about as long is dropped by its peers, but
// its own lease timers did not run: resumed, it may take their queued packets for signs
// of life and keep them. Fast DDS 2.9 then never rediscovers the pair: the side that
// dropped announces itself afresh, the side that kept it ignores the new announcements'
// acknowledgements and heartbeats as old, and no endpoint matches again (eProsima/Fast-DDS
// #155, #457). Seen over DDS: a daemon resumed after 2 s never heard two of its eight
// robots again, and they never received its commands. A process that may have been
// dropped therefore leaves and joins again as a new participant, which every peer
// discovers from scratch.
#include <condition_variable>
#include <mutex>
#include <thread>

namespace fleet {

/// s a peer keeps a silent participant before dropping it.
inline constexpr double kParticipantLease = 2.0;
/// s between a participant's announcements of itself.
inline constexpr double kLeaseAnnouncement = 0.5;

/// Whether a process that did not run for `stopped_s` may have been dropped by its
/// peers: they heard nothing from it for up to one announcement period more (its last
/// one may have gone just before the stop), and a lease check of theirs may come a
/// period early of that; a stop this long is rejoined after.
inline bool may_have_been_dropped(double stopped_s) {
  return stopped_s >= kParticipantLease - 2.0 * kLeaseAnnouncement;
}

/// Whether this process was stopped: a thread of its own that sleeps `period` at a time
/// and measures how much later than asked it woke up. A stopped process (SIGSTOP, a
/// paused VM, a host that schedules none of its threads) wakes it late by the stop; a
/// main thread that is merely blocked (a DDS call waiting on a lock, a slow disk) or busy
/// does not, so it is no reason to rejoin (a loop's own unrun time was: a secured
/// 200-agent fleet's daemon and swarms, blocked 1-1.6 s in discovery at the start,
/// rejoined for nothing).
class StopWatcher {
 public:
  explicit StopWatcher(double period = 0.1);
  ~StopWatcher();
  StopWatcher(const StopWatcher&) = delete;
  StopWatcher& operator=(const StopWatcher&) = delete;
  /// s of the longest late wake-up since the last call (0: none).
  double take();

 private:
  void watch();
  double period_;
  std::mutex m_;
  std::condition_variable cv_;
  bool stop_ = false;
  double longest_ = 0.0;
  std::thread thread_;
};

/// The time a loop's process did not run: between two calls, the wall time that was
/// neither the thread's CPU time nor a wait it asked for (it was stopped, or not
/// scheduled). Seconds of any one monotonic clock and of the thread's CPU clock.
class UnrunTime {
 public:
  UnrunTime(double wall, double cpu) : wall_(wall), cpu_(cpu) {}
  /// s not run since the last call; `asked_wait`: s the loop asked to wait meanwhile.
  double take(double wall, double cpu, double asked_wait) {
    const double unrun = (wall - wall_) - (cpu - cpu_) - asked_wait;
    wall_ = wall;
    cpu_ = cpu;
    return unrun;
  }

 private:
  double wall_, cpu_;
};

}  // namespace fleet
