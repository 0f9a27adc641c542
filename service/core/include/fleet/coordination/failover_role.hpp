#pragma once
// Which of a fleet's daemons commands it, decided alike by each from what it hears
// (docs/wire-protocol.md, "Standby"): the others' tick diagnostics (who commands, in
// which term) and the robots' states (the highest term whose commands they received).
//
// One daemon commands at a time, in a term. A standby that hears no commander for
// `takeover_after` starts the next term and commands. A commander steps down when it
// hears one of a higher term (an equal one: the name that sorts first keeps it), and
// when robots have received commands of a higher term than its own. A SIGSTOPped or
// starved primary that was replaced reads its successor's diagnostics before its next
// tick and steps down then; what it sends before that is weaker than its successor's
// (below), so no robot takes it.
//
// The DDS ownership strength follows the term: 2 term + 1 commanding, 2 term standing
// by. The agents' readers take only the strongest live writer's commands, so they take
// none of a standby's, and a replaced commander that comes back is weaker than its
// successor; the robots also refuse commands of a term below the highest they received.
// Times are seconds of one monotonic clock.
#include <algorithm>
#include <cstdint>
#include <map>
#include <string>

namespace fleet {

struct FailoverParams {
  /// s without the commander's diagnostics before a standby takes over. Diagnostics come
  /// every period (50 ms); 1.4 periods: the standby takes over at the second of its ticks
  /// (on the commander's grid) that hears nothing, so the robots go at most 3 periods
  /// between commands; a commander only misses it by overrunning a whole period.
  double takeover_after = 0.07;
  /// s a daemon listens after its start before it may take over (as a standby, or a
  /// primary that met its successor): discovery must have found the commander, and the
  /// robots' reports must have settled every plan sent before it started (docs/math.md, A3).
  double startup_grace = 3.0;
  /// s before the end of its period after which a commander sends nothing more for that
  /// tick (may_send): the daemons' clocks and their link's delay, within this.
  double send_margin = 0.005;
  /// update(): a steady stream of the commander's diagnostics, s, and the ticks no robot
  /// may have reported a command in before a takeover after any other silence.
  double steady_after = 1.0;
  std::uint64_t unheard_ticks = 10;
  /// update(): periods within which a robot's state must have been received (any robot;
  /// at least takeover_after).
  double heard_robots_within = 2.0;
  double period = 0.05;  ///< the control period, s (the scenario's)
};

enum class FailoverEvent { None, TookOver, SteppedDown };

class FailoverRole {
 public:
  /// `name`: this daemon's (unique in the fleet); `primary`: it commands from the start,
  /// in term 1, unless it hears otherwise.
  FailoverRole(std::string name, bool primary, FailoverParams params = {});

  /// Another daemon's diagnostics of its tick `tick`, heard at `now`.
  void heard(const std::string& name, bool commanding, std::uint32_t term, std::uint64_t tick, double now);
  /// The highest term the robots' states say they received (Coordinator::robots_term).
  void robots_at(std::uint32_t term) { robots_term_ = std::max(robots_term_, term); }
  /// When (s) this daemon last received a robot's state saying the robot received a
  /// command in the step before it (Coordinator::robots_commanded_at).
  void robots_commanded(double at) { robots_commanded_ = std::max(robots_commanded_, at); }
  /// When (s) this daemon last received any robot's state (Coordinator::robots_heard_at).
  /// A standby that has heard no robot for `heard_robots_within` does not take over: no
  /// state says whether someone commands them (a daemon just resumed from a stop as long
  /// as the participant lease hears neither its peer nor the robots until rediscovery),
  /// and it could only command them from stale states.
  void robots_heard(double at) { robots_heard_ = std::max(robots_heard_, at); }
  /// This daemon could hear nothing for `seconds` until `now` (its process was stopped or
  /// not scheduled: CoordinatorNode measures its loop's wall time that was not its CPU
  /// time). That is no silence of the commander's: it is not counted, and after it the
  /// standby listens at least half a takeover_after (its DDS threads deliver what came
  /// meanwhile) before it may take over. Without this, a standby stopped for 0.3 s took
  /// command from a live primary on every resume ("no diagnostics ... for 0.34 s").
  void deaf_for(double seconds, double now);
  /// Decides, once a tick before its commands are sent: takes over, steps down or neither.
  /// `now`: the tick's scheduled time T_k, or later (never an early start: a standby
  /// decides on the grid both daemons share, which may_send relies on). A standby does
  /// not take over while a robot's state received within the last 0.75 periods says it
  /// received a command in the step before: someone commands the robots, heard or not (a
  /// daemon it cannot hear, after a partition or a SIGSTOP longer than the participant
  /// lease, whose commands it has not seen either). A commander that died after tick j
  /// leaves the states that reach the standby just before T_{j+2} without one, so the
  /// takeover at j + 2 is not delayed. That fast path needs a silence that ends a steady
  /// second of the commander's diagnostics; any other (a daemon that just stepped down or
  /// resumed, a partition) waits until no such state has come for `unheard_ticks`
  /// periods: under loss some robot's state can miss its command by chance, all of them
  /// over 10 periods cannot.
  FailoverEvent update(double now);
  /// Whether a commander may still send the commands of the tick due at `due` (period
  /// `period`) at `now`. A standby decides at the grid's ticks, so it cannot have taken
  /// over before the next tick, due + period, if it heard this one's predecessor: commands
  /// sent before then (less send_margin) are ones it will have seen when it certifies its
  /// first plans. A tick that overran (a stall, SIGSTOP) sends nothing (fenced: its robots
  /// keep their plans, and a successor may already command them), and neither does any
  /// later one until every live peer has been heard from a tick after it: the peer says
  /// whether it took over meanwhile. Alone (no peer ever heard): always.
  bool may_send(std::uint64_t tick, double due, double period, double now);
  /// Lockstep: whether every daemon standing by that was heard within `window` s has run
  /// tick `tick` (its diagnostics of it). A lockstep commander sends a tick's commands
  /// only then, up to `window`: the robots step on them, so a standby that had not yet
  /// taken that tick's states would find them overwritten by the next tick's, and compute
  /// another run than the commander's (docs/wire-protocol.md, "Standby").
  bool standbys_reached(std::uint64_t tick, double now, double window) const;
  /// Whether any other daemon was ever heard.
  bool heard_any() const { return !peers_.empty(); }
  /// Ticks whose commands may_send withheld, so far.
  std::uint64_t fenced_ticks() const { return fenced_ticks_; }

  const FailoverParams& params() const { return params_; }
  bool commanding() const { return commanding_; }
  std::uint32_t term() const { return term_; }
  /// The ownership strength of this daemon's command writers.
  std::uint32_t strength() const { return 2 * term_ + (commanding_ ? 1 : 0); }
  /// Why the last event happened ("no diagnostics from 'a' for 0.21 s", ...).
  const std::string& why() const { return why_; }
  /// Who commands as far as this daemon knows: itself, a peer heard commanding within
  /// takeover_after, or "" (nobody heard).
  std::string commander(double now) const;

 private:
  struct Peer {
    bool commanding = false;
    std::uint32_t term = 0;
    std::uint64_t tick = 0;
    double at = 0.0;
  };
  bool live(const Peer& p, double now) const { return now - p.at <= params_.takeover_after; }
  /// A live peer that commands with a better claim than ours (nullptr: none).
  const std::pair<const std::string, Peer>* stronger_commander(double now) const;
  std::uint32_t highest_term() const;

  std::string name_;
  FailoverParams params_;
  bool commanding_;
  std::uint32_t term_;
  std::uint32_t robots_term_ = 0;
  double robots_commanded_ = -1e18;
  double robots_heard_ = -1e18;
  std::map<std::string, Peer> peers_;
  double started_ = -1.0;
  double commander_heard_ = -1e18;  ///< s a commander was last heard (or this one stepped down)
  double stream_since_ = 0.0;       ///< s since which its diagnostics came without a gap
  bool fenced_ = false;             ///< a tick of ours overran: wait for the peers' word
  std::uint64_t fenced_tick_ = 0, fenced_ticks_ = 0;
  double fenced_at_ = 0.0;
  std::string why_;
};

}  // namespace fleet
