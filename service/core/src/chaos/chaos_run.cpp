#include "fleet/chaos/chaos_run.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <memory>
#include <queue>
#include <random>
#include <sstream>
#include <stdexcept>

#include "fleet/coordination/failover_role.hpp"
#include "fleet/random/derive_seed.hpp"
#include "fleet/realtime/agent_loop.hpp"
#include "fleet/realtime/participant_lease.hpp"
#include "fleet/sim/simulator.hpp"

namespace fleet {

namespace {

using Rng = std::mt19937_64;

double uniform(Rng& r) { return std::uniform_real_distribution<double>(0.0, 1.0)(r); }
bool chance(Rng& r, double p) { return p > 0.0 && uniform(r) < p; }
double exponential(Rng& r, double mean) {
  return mean > 0.0 ? std::exponential_distribution<double>(1.0 / mean)(r) : 0.0;
}
/// Pareto(scale, shape), at most `max`: a heavy tail of rare long ones.
double pareto(Rng& r, double scale, double shape, double max) {
  const double u = std::max(1e-12, 1.0 - uniform(r));
  return std::min(max, scale / std::pow(u, 1.0 / shape));
}

// Random streams, one per purpose (derive_seed keeps them independent).
constexpr std::uint64_t kUplinkStream = 1ULL << 20;
constexpr std::uint64_t kDownlinkStream = 2ULL << 20;
constexpr std::uint64_t kAgentCpuStream = 3ULL << 20;
constexpr std::uint64_t kDaemonCpuStream = 4ULL << 20;
constexpr std::uint64_t kCrashStream = 5ULL << 20;
constexpr std::uint64_t kClockStream = 6ULL << 20;
// The standby's: its CPU, its links to each agent process, and the daemons' link.
constexpr std::uint64_t kStandbyCpuStream = 7ULL << 20;
constexpr std::uint64_t kStandbyUplinkStream = 8ULL << 20;
constexpr std::uint64_t kStandbyDownlinkStream = 9ULL << 20;
constexpr std::uint64_t kPeerStream = 10ULL << 20;
// kParticipantLease (participant_lease.hpp): s a dead daemon's writer stays matched at
// the agents' readers.
/// s two daemons that dropped each other's participants take to hear each other again.
constexpr double kRediscovery = 2.0;

/// Disjoint time intervals [begin, end) during which something is off (a stall, a
/// loss burst, a partition), sorted.
struct Intervals {
  std::vector<std::pair<double, double>> spans;

  /// A process stopped during an interval resumes at its end.
  double resume(double t) const {
    for (const auto& [b, e] : spans) {
      if (t < b) break;
      if (t < e) t = e;
    }
    return t;
  }
  bool contains(double t) const {
    for (const auto& [b, e] : spans) {
      if (t < b) return false;
      if (t < e) return true;
    }
    return false;
  }
  /// When a computation of `cpu` seconds started at `start` ends, paused during intervals.
  double finish(double start, double cpu) const {
    double t = resume(start), left = cpu;
    for (const auto& [b, e] : spans) {
      if (e <= t) continue;
      if (t + left <= b) break;
      left -= std::max(0.0, b - t);
      t = e;
    }
    return t + left;
  }
  /// Starts at `rate` per second over [0, horizon), each lasting draw(rng).
  template <typename Draw>
  static Intervals poisson(Rng& rng, double rate, double horizon, Draw draw) {
    Intervals out;
    if (!(rate > 0.0)) return out;
    double t = exponential(rng, 1.0 / rate);
    while (t < horizon) {
      const double d = draw();
      out.spans.push_back({t, t + d});
      t += d + exponential(rng, 1.0 / rate);
    }
    return out;
  }
};

/// One direction of one agent process's link: loss (independent, bursts, partitions),
/// delay. One path: packets keep their order (a later one never arrives first), as they
/// do on one socket; processes on different paths reorder against each other.
class Channel {
 public:
  Channel(const ChannelModel& m, const Intervals* partitions, std::uint64_t seed, double horizon)
      : m_(m), partitions_(partitions), rng_(seed) {
    bursts_ = Intervals::poisson(rng_, m.loss.burst_rate, horizon,
                                 [&] { return std::min(m_.loss.burst_max, exponential(rng_, m_.loss.burst_mean)); });
  }
  /// Arrival times of a packet sent at `t` (none, one, or two with a duplicate).
  int send(double t, double arrivals[2]) {
    int n = 0;
    const int copies = chance(rng_, m_.duplicate) ? 2 : 1;
    for (int c = 0; c < copies; ++c) {
      const bool lost = partitions_->contains(t) ||
                        (bursts_.contains(t) ? chance(rng_, m_.loss.burst_loss) : chance(rng_, m_.loss.loss));
      double d = m_.delay.base + exponential(rng_, m_.delay.jitter_mean);
      if (chance(rng_, m_.delay.tail)) d += exponential(rng_, m_.delay.tail_mean);
      d = std::min(d, m_.delay.max);
      if (lost) continue;
      last_arrival_ = std::max(last_arrival_, t + d);
      arrivals[n++] = last_arrival_;
    }
    return n;
  }

 private:
  ChannelModel m_;
  const Intervals* partitions_;
  Rng rng_;
  Intervals bursts_;
  double last_arrival_ = 0.0;
};

/// A newest-wins (best-effort, KEEP_LAST) reader: per writer it drops what is not
/// newer than the last sample received (as DDS does), per instance it keeps `depth`.
template <typename Msg>
class Inbox {
 public:
  Inbox(std::size_t instances, std::size_t depth) : pending_(instances), depth_(depth) {}
  void deliver(std::size_t instance, std::uint64_t writer, std::uint64_t seq, const Msg& m) {
    std::uint64_t& last = last_seq_[writer];
    if (seq <= last) return;  // older than one already received from that writer, or a copy
    last = seq;
    std::deque<std::pair<std::uint64_t, Msg>>& q = pending_[instance];
    q.push_back({order_++, m});
    if (q.size() > depth_) q.pop_front();
  }
  /// Every waiting sample, in the order they arrived.
  void take(std::vector<Msg>& out) {
    taken_.clear();
    for (auto& q : pending_) {
      for (auto& p : q) taken_.push_back(std::move(p));
      q.clear();
    }
    std::sort(taken_.begin(), taken_.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    out.clear();
    for (auto& p : taken_) out.push_back(std::move(p.second));
  }
  void forget_writers() { last_seq_.clear(); }
  /// A new process: nothing received before it started.
  void clear() {
    for (auto& q : pending_) q.clear();
    last_seq_.clear();
  }

 private:
  std::vector<std::deque<std::pair<std::uint64_t, Msg>>> pending_;
  std::size_t depth_;
  std::map<std::uint64_t, std::uint64_t> last_seq_;
  std::uint64_t order_ = 1;
  std::vector<std::pair<std::uint64_t, Msg>> taken_;
};

enum class Kind : std::uint8_t { DaemonWake, AgentWake, StateArrive, CommandArrive, DaemonCrash, DaemonRestart,
                                 AgentCrash, AgentRestart, Check, PeerArrive, DaemonRejoin };

struct Event {
  double t;
  std::uint64_t order;
  Kind kind;
  std::uint32_t who;
  std::uint64_t arg;  ///< a wake's generation, or a message index
  bool operator>(const Event& o) const { return t != o.t ? t > o.t : order > o.order; }
};

struct StateInFlight {
  std::size_t robot;
  std::uint64_t writer, seq;
  StateReport report;
};
struct CommandInFlight {
  std::size_t robot, process;
  std::uint64_t writer, seq;
  CommandIn command;
  std::size_t daemon = 0;
  std::uint32_t strength = 0;  ///< its writer's ownership strength when sent
};
/// From one daemon to the other: its diagnostics of a tick, or a command it sent.
struct PeerInFlight {
  std::size_t to;
  bool is_command = false;
  std::string name;
  bool commanding = false;
  std::uint32_t term = 0;
  std::uint64_t tick = 0;
  double due = 0.0;  ///< the tick's T_k (one virtual clock)
  CommandIn command;
  bool is_status = false;  ///< the commander's status of an agent (its SPGP state)
  AgentStatusReport status;
};

class ChaosWorld {
 public:
  ChaosWorld(const Scenario& s, const ChaosOptions& o);
  ChaosResult run();

 private:
  struct Daemon {
    Daemon(std::size_t robots, std::uint64_t cpu_seed) : cpu(cpu_seed), inbox(robots, 1) {}
    std::unique_ptr<Coordinator> core;
    std::unique_ptr<FailoverRole> role;  ///< with a standby
    std::string name;
    bool alive = true;
    std::uint64_t incarnation = 1;
    std::uint64_t gen = 0;
    double waiting_until = -1.0;  ///< waiting for states until then (an arrival wakes it)
    double busy_until = 0.0;
    std::uint64_t seq = 0;  ///< its command writer's sequence numbers
    std::size_t replay = 0;
    Rng cpu;
    Intervals stalls;
    Inbox<StateReport> inbox;
    std::vector<std::size_t> peer_inbox;  ///< PeerInFlight indices arrived, not yet taken
    double died = -1.0;                   ///< s it crashed (its writer lingers at the readers)
    /// Its controller's SPGP state (perturbing towards which pseudo-goal, or not) for each
    /// robot, after each of its last ticks: a standby's is compared with the commander's.
    std::map<std::uint64_t, std::vector<Vec2>> perturbations;
    bool commanding() const { return !role || role->commanding(); }
    std::uint32_t strength() const { return role ? role->strength() : 0; }
  };
  /// Whether the robots follow daemon d: it commands, and no live daemon is stronger (a
  /// restarted primary believes it commands until it hears its successor; the robots'
  /// readers drop its commands meanwhile).
  bool followed(std::size_t d) const {
    if (!daemons_[d].alive || !daemons_[d].commanding()) return false;
    for (std::size_t e = 0; e < daemons_.size(); ++e)
      if (e != d && daemons_[e].alive && daemons_[e].strength() > daemons_[d].strength()) return false;
    return true;
  }
  /// Which daemon's commands a robot's reader takes (EXCLUSIVE ownership: the strongest
  /// live writer; a dead one's until its participant lease runs out).
  struct Owner {
    bool any = false;
    std::size_t daemon = 0;
    std::uint32_t strength = 0;
  };
  struct Process {
    std::size_t from = 0, to = 0;  ///< robots [from, to)
    std::unique_ptr<AgentLoop> loop;
    bool alive = true;             ///< false: crashed, its robots drive on their own
    std::uint64_t incarnation = 1;
    double offset = 0.0, rate = 1.0;  ///< its clock: local = rate t + offset
    Intervals stalls;
    Rng cpu;
    std::uint64_t gen = 0;
    double waiting_until = -1.0;
    std::uint64_t seq = 0;
    std::unique_ptr<Inbox<CommandIn>> inbox;
    double start = 0.0;
  };

  void push(double t, Kind k, std::uint32_t who, std::uint64_t arg = 0) {
    queue_.push({t, order_++, k, who, arg});
  }
  double daemon_wake_delay(Daemon& d);
  double agent_wake_delay(Process& p);
  void schedule_daemon(std::size_t d, double t, bool waiting, double until);
  void schedule_agent(std::size_t p, double t, bool waiting, double until);
  void daemon_wake(std::size_t d, double t, std::uint64_t gen);
  /// With a standby: what the other daemon's diagnostics and commands said, taken at `t`.
  void hear_peer(std::size_t d, double t);
  void send_to_peer(std::size_t from, double t, PeerInFlight m);
  /// Whether robot i's reader takes a command from daemon `d` of `strength` at `t`.
  bool owned_by(std::size_t i, std::size_t d, std::uint32_t strength, double t);
  void agent_wake(std::size_t p, double t, std::uint64_t gen);
  void start_daemon(std::size_t d, double t);
  void start_process(std::size_t p, double t);
  void send_states(std::size_t p, double t);
  void record_truth(const Process& p);
  bool all_arrived() const;
  /// Every robot's true state is on a future the daemon holds for it (its ticks aligned).
  void check_futures(const Coordinator& core);
  double local(const Process& p, double t) const { return p.rate * t + p.offset; }
  double virtual_time(const Process& p, double local_t) const { return (local_t - p.offset) / p.rate; }
  void finish(ChaosResult& r);
  /// With a standby: records daemon d's SPGP state after its tick k and, while it stands
  /// by, counts the robots it disagrees with the commander on at that tick.
  void compare_controllers(std::size_t d, std::uint64_t k);
  std::vector<std::uint64_t> disagreeing_;  ///< per robot: ticks in a row the daemons' SPGP states differ

  Scenario scenario_;
  ChaosOptions o_;
  double dt_, horizon_;
  WallMap walls_;
  std::priority_queue<Event, std::vector<Event>, std::greater<Event>> queue_;
  std::uint64_t order_ = 0;
  Intervals partitions_, peer_outages_;
  Intervals primary_links_;  ///< when the primary's links to the robots are down: partitions, long stops
  std::vector<Intervals> process_links_;  ///< per agent process: primary_links_ and one-sided drops
  std::vector<double> rejoin_at_;         ///< s the primary rejoins as a new participant
  Rng crash_rng_;
  std::vector<Channel> up_, down_;  ///< per agent process, to and from daemon 0
  std::vector<Channel> up2_, down2_;  ///< ... and the standby (daemon 1)
  std::vector<Channel> peer_;         ///< daemon 0 -> 1, 1 -> 0
  std::vector<Daemon> daemons_;       ///< the primary, and the standby if any
  std::vector<PeerInFlight> peer_msgs_;
  std::vector<Owner> owner_;          ///< robot -> its reader's current owner
  std::vector<double> last_command_;  ///< robot -> s its reader last took a command (-1: never)
  std::vector<Process> procs_;
  std::vector<std::size_t> process_of_;      ///< robot -> process
  std::vector<std::map<std::uint64_t, AgentState>> truth_;  ///< robot -> tick -> its own state
  std::vector<AgentState> robot_state_;      ///< robot -> newest state (survives process restarts)
  std::vector<std::uint64_t> robot_tick_;
  std::vector<StateInFlight> states_;
  std::vector<CommandInFlight> commands_;
  std::vector<StateOut> out_;
  std::vector<StateReport> taken_states_;
  std::vector<CommandIn> taken_commands_;
  ChaosResult result_;
  std::uint64_t plans_sent_ = 0, plans_refused_ = 0;
  double arrived_at_ = -1.0;
  bool done_ = false;
};

ChaosWorld::ChaosWorld(const Scenario& s, const ChaosOptions& o)
    : scenario_(s),
      o_(o),
      dt_(s.controller.dt),
      horizon_(o.time_limit > 0.0 ? o.time_limit : s.run.time_limit),
      walls_(s.world.enclosed_wall_map()),
      crash_rng_(derive_seed(o.seed, kCrashStream)) {
  o_.coordinator.lockstep = false;
  const FaultProfile& f = o_.faults;
  for (const auto& [at, length] : f.partitions) partitions_.spans.push_back({at, at + length});
  std::sort(partitions_.spans.begin(), partitions_.spans.end());
  const CpuModel& dc = f.daemon_cpu;
  const std::size_t n = s.agents.size();
  for (std::size_t d = 0; d < (o_.standby ? 2u : 1u); ++d) {
    Daemon& dm = daemons_.emplace_back(n, derive_seed(o.seed, d == 0 ? kDaemonCpuStream : kStandbyCpuStream));
    dm.name = d == 0 ? "primary" : "standby";
    dm.stalls = Intervals::poisson(dm.cpu, dc.stall_rate, horizon_,
                                   [&] { return pareto(dm.cpu, dc.stall_min, dc.stall_shape, dc.stall_max); });
  }
  // A stop the test chooses (SIGSTOP, then SIGCONT): the primary's CPU does nothing meanwhile.
  // One as long as the participant lease loses the daemons to each other: each drops the
  // other's participant, and they hear each other again only after rediscovery (seen
  // over DDS: 1.5-4 s without the other's diagnostics after a 2 s SIGSTOP).
  // The robots drop it too, and it them: its links to them are down as long (seen over
  // DDS: a primary resumed after 2 s heard no robot's state for 0.5 s and more).
  // A primary that rejoins after the stop leaves its links at the resume at the latest.
  // One that does not keeps the robots that dropped it one-sidedly out for good.
  primary_links_ = partitions_;
  Intervals lost_for_good;
  for (const auto& [at, length] : o_.primary_stops) {
    daemons_[0].stalls.spans.push_back({at, at + length});
    const bool dropped = length >= kParticipantLease;
    const bool rejoins = o_.rejoin_after_stops && may_have_been_dropped(length);
    if (rejoins) rejoin_at_.push_back(at + length);
    if (!dropped && !rejoins) continue;
    const double from = std::min(at + kParticipantLease, at + length);
    peer_outages_.spans.push_back({from, at + length + kRediscovery});
    primary_links_.spans.push_back(peer_outages_.spans.back());
    if (dropped && !rejoins) lost_for_good.spans.push_back({from, std::numeric_limits<double>::infinity()});
  }
  std::sort(peer_outages_.spans.begin(), peer_outages_.spans.end());
  std::sort(primary_links_.spans.begin(), primary_links_.spans.end());
  std::sort(daemons_[0].stalls.spans.begin(), daemons_[0].stalls.spans.end());
  owner_.resize(n);
  last_command_.assign(n, -1.0);
  const std::size_t processes = (n + std::max<std::size_t>(1, o_.agents_per_process) - 1) /
                                std::max<std::size_t>(1, o_.agents_per_process);
  // Each process's links to the primary: its partitions and stops, and for good after a
  // one-sided drop of one of its robots (built before the channels point at them).
  const std::size_t per_process = std::max<std::size_t>(1, o_.agents_per_process);
  process_links_.assign(processes, primary_links_);
  for (const std::size_t i : o_.half_matched) {
    if (i >= n) throw std::invalid_argument("half_matched: no robot " + std::to_string(i));
    Intervals& links = process_links_[i / per_process];
    links.spans.insert(links.spans.end(), lost_for_good.spans.begin(), lost_for_good.spans.end());
    std::sort(links.spans.begin(), links.spans.end());
  }
  for (std::size_t j = 0; j < processes; ++j) {
    up_.emplace_back(f.uplink, &process_links_[j], derive_seed(o.seed, kUplinkStream + j), horizon_);
    down_.emplace_back(f.downlink, &process_links_[j], derive_seed(o.seed, kDownlinkStream + j), horizon_);
    if (o_.standby) {
      up2_.emplace_back(f.uplink, &partitions_, derive_seed(o.seed, kStandbyUplinkStream + j), horizon_);
      down2_.emplace_back(f.downlink, &partitions_, derive_seed(o.seed, kStandbyDownlinkStream + j), horizon_);
    }
  }
  // The daemons' own link: their diagnostics, and the commands the standby watches. A
  // wired link between two servers (the robots' links are the lossy ones): reliable, so
  // nothing lost, and DelayModel's defaults (0.3 ms + Exp(0.2 ms)).
  if (o_.standby) {
    ChannelModel peer;
    // (The robots' partitions do not cut it; a long stop of the primary does: below.)
    for (std::uint64_t k = 0; k < 2; ++k)
      peer_.emplace_back(peer, &peer_outages_, derive_seed(o.seed, kPeerStream + k), horizon_);
  }
  truth_.resize(n);
  robot_tick_.assign(n, 0);
  process_of_.resize(n);
  for (const AgentSpec& a : s.agents) robot_state_.push_back({a.start, Vec2::Zero()});
  const std::size_t per = std::max<std::size_t>(1, o_.agents_per_process);
  Rng clocks(derive_seed(o.seed, kClockStream));
  for (std::size_t from = 0; from < n; from += per) {
    Process p;
    p.from = from;
    p.to = std::min(n, from + per);
    const std::size_t j = procs_.size();
    p.cpu.seed(derive_seed(o.seed, kAgentCpuStream + j));
    const CpuModel& ac = f.agent_cpu;
    p.stalls = Intervals::poisson(p.cpu, ac.stall_rate, horizon_,
                                  [&] { return pareto(p.cpu, ac.stall_min, ac.stall_shape, ac.stall_max); });
    p.rate = 1.0 + 1e-6 * f.clock_drift_ppm * (2.0 * uniform(clocks) - 1.0);
    p.offset = 1000.0 * uniform(clocks);  // its clock's own epoch
    p.start = o_.start_spread * uniform(clocks);
    p.inbox = std::make_unique<Inbox<CommandIn>>(p.to - p.from, 1);
    for (std::size_t i = p.from; i < p.to; ++i) process_of_[i] = j;
    procs_.push_back(std::move(p));
  }
}

double ChaosWorld::daemon_wake_delay(Daemon& dm) {
  const CpuModel& c = o_.faults.daemon_cpu;
  double d = exponential(dm.cpu, c.wake_jitter_mean);
  if (chance(dm.cpu, c.late_prob)) d += exponential(dm.cpu, c.late_mean);
  return d;
}

double ChaosWorld::agent_wake_delay(Process& p) {
  const CpuModel& c = o_.faults.agent_cpu;
  double d = exponential(p.cpu, c.wake_jitter_mean);
  if (chance(p.cpu, c.late_prob)) d += exponential(p.cpu, c.late_mean);
  return d;
}

void ChaosWorld::schedule_daemon(std::size_t d, double t, bool waiting, double until) {
  Daemon& dm = daemons_[d];
  dm.waiting_until = waiting ? until : -1.0;
  push(dm.stalls.resume(t), Kind::DaemonWake, static_cast<std::uint32_t>(d), ++dm.gen);
}

void ChaosWorld::schedule_agent(std::size_t j, double t, bool waiting, double until) {
  Process& p = procs_[j];
  p.waiting_until = waiting ? until : -1.0;
  push(p.stalls.resume(t), Kind::AgentWake, static_cast<std::uint32_t>(j), ++p.gen);
}

void ChaosWorld::start_daemon(std::size_t d, double t) {
  Daemon& dm = daemons_[d];
  dm.core = std::make_unique<Coordinator>(scenario_, o_.coordinator);
  // With a standby: the rule fleet_daemon --role follows (a restarted primary is one
  // that may meet its successor).
  if (o_.standby) {
    FailoverParams p = o_.failover;
    p.period = dt_;
    dm.role = std::make_unique<FailoverRole>(dm.name, d == 0, p);
  }
  dm.alive = true;
  dm.died = -1.0;
  dm.busy_until = t;
  // A new process has nothing of its predecessor's (with a single daemon, as before: the
  // states still queued for it; with a standby, a restarted primary must not take a
  // report from before its crash for a robot's newest).
  if (o_.standby) {
    dm.inbox.clear();
  } else {
    dm.inbox.forget_writers();
  }
  dm.peer_inbox.clear();
  schedule_daemon(d, t, false, 0.0);
}

void ChaosWorld::send_to_peer(std::size_t from, double t, PeerInFlight m) {
  if (daemons_.size() < 2) return;
  m.to = 1 - from;
  double arrivals[2];
  const int n = peer_[from].send(t, arrivals);
  const std::size_t idx = peer_msgs_.size();
  peer_msgs_.push_back(std::move(m));
  for (int c = 0; c < n; ++c) push(arrivals[c], Kind::PeerArrive, 0, idx);
}

void ChaosWorld::hear_peer(std::size_t d, double t) {
  Daemon& dm = daemons_[d];
  for (const std::size_t idx : dm.peer_inbox) {
    const PeerInFlight& m = peer_msgs_[idx];
    if (m.is_command) {
      const CommandIn& c = m.command;
      dm.core->observe_plan(c.agent_id, {c.tick, c.anchor, c.acceleration, c.valid_through}, c.expected, c.numbering);
      continue;
    }
    if (m.is_status) {  // CoordinatorNode::follow_status
      if (!dm.role->commanding() && m.status.mode != StatusMode::Rejected)
        dm.core->follow_perturbation(m.status.agent_id, m.status.has_pseudo_goal, m.status.pseudo_goal, m.status.tick);
      continue;
    }
    dm.role->heard(m.name, m.commanding, m.term, m.tick, t);
    if (m.commanding && !dm.role->commanding() && m.term >= dm.role->term()) dm.core->follow_grid(m.tick, m.due);
  }
  dm.peer_inbox.clear();
}

bool ChaosWorld::owned_by(std::size_t i, std::size_t d, std::uint32_t strength, double t) {
  Owner& o = owner_[i];
  const Daemon& current = daemons_[o.daemon];
  const bool owner_gone = !current.alive && current.died >= 0.0 && t - current.died > kParticipantLease;
  if (!o.any || o.daemon == d || strength > o.strength || owner_gone) {
    o = {true, d, strength};
    return true;
  }
  ++result_.ownership_dropped;
  return false;
}

void ChaosWorld::start_process(std::size_t j, double t) {
  Process& p = procs_[j];
  std::vector<AgentSetup> robots;
  for (std::size_t i = p.from; i < p.to; ++i) {
    const AgentSpec& a = scenario_.agents[i];
    // A restarted process carries its robot on: the same state, tick numbers and plan
    // (the robot's own controller kept driving it while the process was down).
    robots.push_back({a.id, robot_state_[i], a.max_accel, a.max_speed, a.radius, robot_tick_[i], p.loop != nullptr});
  }
  AgentLoopOptions lo;
  lo.dt = dt_;
  lo.adaptive_target = p.to - p.from > 1;
  lo.walls = &walls_;
  std::vector<Plan> plans;
  if (p.loop)
    for (std::size_t i = p.from; i < p.to; ++i) plans.push_back(p.loop->robot(i - p.from).plan());
  p.loop = std::make_unique<AgentLoop>(std::move(robots), lo);
  for (std::size_t i = 0; i < plans.size(); ++i) p.loop->keep_plan(i, plans[i]);
  p.alive = true;
  p.inbox = std::make_unique<Inbox<CommandIn>>(p.to - p.from, 1);
  out_.clear();
  p.loop->start(local(p, t), out_);
  record_truth(p);
  send_states(j, t);
  schedule_agent(j, virtual_time(p, p.loop->next_wake()) + agent_wake_delay(p), true,
                 virtual_time(p, p.loop->next_wake()));
}

void ChaosWorld::record_truth(const Process& p) {
  for (const StateOut& s : out_) {
    const std::size_t i = p.from + s.agent;
    truth_[i][s.tick] = s.state;
    robot_state_[i] = s.state;
    robot_tick_[i] = s.tick;
  }
}

void ChaosWorld::send_states(std::size_t j, double t) {
  Process& p = procs_[j];
  if (!p.alive) return;
  for (const StateOut& s : out_) {
    const std::size_t i = p.from + s.agent;
    StateInFlight m;
    m.robot = i;
    m.writer = (static_cast<std::uint64_t>(j) << 32) | p.incarnation;
    m.seq = ++p.seq;
    m.report.agent_id = scenario_.agents[i].id;
    m.report.position = s.state.position;
    m.report.velocity = s.state.velocity;
    m.report.tick = s.tick;
    m.report.command_lag = s.command_lag;
    m.report.plan = s.plan;
    m.report.heard_tick = s.heard_tick;
    m.report.heard_at = s.heard_at;
    m.report.numbering = s.numbering;
    m.report.term = s.term;
    m.report.sender = {};
    m.report.sender[0] = static_cast<std::uint8_t>(j & 0xff);
    m.report.sender[1] = static_cast<std::uint8_t>((j >> 8) & 0xff);
    m.report.sender[2] = static_cast<std::uint8_t>(p.incarnation & 0xff);
    ++result_.states_sent;
    double arrivals[2];
    const int n = up_[j].send(t, arrivals);
    if (n == 0) ++result_.states_lost;
    const std::size_t idx = states_.size();
    states_.push_back(std::move(m));
    for (int c = 0; c < n; ++c) push(arrivals[c], Kind::StateArrive, 0, idx);
    if (daemons_.size() > 1) {  // the standby reads every state too, over its own link
      const int n2 = up2_[j].send(t, arrivals);
      for (int c = 0; c < n2; ++c) push(arrivals[c], Kind::StateArrive, 1, idx);
    }
  }
}

void ChaosWorld::daemon_wake(std::size_t d, double t, std::uint64_t gen) {
  Daemon& dm = daemons_[d];
  if (!dm.alive || gen != dm.gen) return;
  Coordinator& core = *dm.core;
  dm.inbox.take(taken_states_);
  for (const StateReport& r : taken_states_) core.receive_state(r, t);
  if (dm.role) hear_peer(d, t);
  const LoopStep step = core.poll(t);
  if (step.finished) {
    dm.alive = false;
    return;
  }
  if (!step.run_tick) {
    schedule_daemon(d, t + step.wait_s + daemon_wake_delay(dm), true, t + step.wait_s);
    return;
  }
  // Who commands this tick (CoordinatorNode::decide_role).
  if (dm.role) {
    dm.role->robots_at(core.robots_term());
    dm.role->robots_commanded(core.robots_commanded_at());
    dm.role->robots_heard(core.robots_heard_at());
    const FailoverEvent e = dm.role->update(std::max(t, core.schedule().scheduled()));
    core.set_term(dm.role->term());
    core.set_sending(dm.role->commanding());
    if (e == FailoverEvent::TookOver) {
      ++result_.takeovers;
      if (result_.first_takeover < 0.0) result_.first_takeover = t;
    }
    if (e == FailoverEvent::SteppedDown) ++result_.step_downs;
  } else {
    core.set_term(std::max<std::uint32_t>(1, core.robots_term()));
  }
  const double scheduled = core.schedule().scheduled();
  const CoordinatorTick& tick = core.begin_tick(t);
  // How long the tick computes: the model, or a real run's figures replayed.
  const ComputeModel& cm = o_.faults.compute;
  double cpu = cm.base + cm.per_agent * static_cast<double>(core.size());
  if (!cm.replay.empty()) {
    cpu = cm.replay[dm.replay++ % cm.replay.size()].first;
  } else if (chance(dm.cpu, cm.slow_prob)) {
    cpu += pareto(dm.cpu, cm.slow_min, cm.slow_shape, cm.slow_max);
  }
  const double end = dm.stalls.finish(t, cpu);
  const bool commanding = dm.commanding();
  const bool send = !dm.role || dm.role->may_send(tick.tick, scheduled, dt_, end);
  for (const AgentCommandOut& c : tick.commands) {
    if (!send) break;  // a standby computes, and sends nothing; nor does a tick that overran
    CommandInFlight m;
    m.robot = c.agent;
    m.process = process_of_[c.agent];
    m.writer = (static_cast<std::uint64_t>(d) << 32) | dm.incarnation;
    m.seq = ++dm.seq;
    m.command = {c.agent_id, c.acceleration, c.tick,   c.state_tick, c.valid_through,
                 c.state_wait, c.anchor,       c.expected, c.numbering, c.term};
    m.daemon = d;
    m.strength = dm.strength();
    ++result_.commands_sent;
    double arrivals[2];
    const int n = (d == 0 ? down_ : down2_)[m.process].send(end, arrivals);
    if (n == 0) ++result_.commands_lost;
    PeerInFlight watched;
    watched.is_command = true;
    watched.command = m.command;
    send_to_peer(d, end, std::move(watched));
    const std::size_t idx = commands_.size();
    commands_.push_back(std::move(m));
    for (int k = 0; k < n; ++k) push(arrivals[k], Kind::CommandArrive, 0, idx);
  }
  for (const AgentStatusReport& st : core.statuses()) {
    if (!dm.role || !commanding) break;  // a standby publishes no statuses
    PeerInFlight status;
    status.is_status = true;
    status.status = st;
    send_to_peer(d, end, std::move(status));
  }
  if (dm.role) compare_controllers(d, tick.tick);
  if (followed(d)) check_futures(core);
  if (commanding) {
    result_.fallbacks += static_cast<std::uint64_t>(tick.stats.fallbacks);
    result_.qp_deferred += static_cast<std::uint64_t>(tick.stats.qp_deferred);
    result_.agents_deferred += tick.deferred;
    plans_sent_ += tick.commands.size();
    plans_refused_ += tick.refused;
  }
  core.end_tick(end);
  if (dm.role) {
    PeerInFlight diag;
    diag.name = dm.name;
    diag.commanding = dm.role->commanding();
    diag.term = dm.role->term();
    diag.tick = tick.tick;
    diag.due = scheduled;
    send_to_peer(d, end, std::move(diag));
  }
  dm.busy_until = end;
  schedule_daemon(d, end + daemon_wake_delay(dm), false, 0.0);
}

void ChaosWorld::compare_controllers(std::size_t d, std::uint64_t k) {
  constexpr double kNotPerturbing = 1e300;
  const FleetController& c = daemons_[d].core->controller();
  std::vector<Vec2>& mine = daemons_[d].perturbations[k];
  mine.assign(c.size(), Vec2::Constant(kNotPerturbing));
  for (std::size_t i = 0; i < c.size(); ++i)
    if (c.perturbing(i)) mine[i] = c.pseudo_goal(i);
  auto& kept = daemons_[d].perturbations;
  while (kept.size() > 64) kept.erase(kept.begin());
  // The second of the two to run tick k compares (the standby often runs it first: the
  // commander waits a little for late states).
  for (std::size_t e = 0; e < daemons_.size(); ++e) {
    if (e == d) continue;
    const bool d_stands_by = !daemons_[d].commanding() && followed(e);
    const bool e_stands_by = daemons_[e].alive && !daemons_[e].commanding() && followed(d);
    if (!d_stands_by && !e_stands_by) continue;
    const auto other = daemons_[e].perturbations.find(k);
    if (other == daemons_[e].perturbations.end()) continue;
    const std::vector<Vec2>& standby = d_stands_by ? mine : other->second;
    const std::vector<Vec2>& commander = d_stands_by ? other->second : mine;
    result_.controller_robot_ticks += standby.size();
    disagreeing_.resize(standby.size(), 0);
    for (std::size_t i = 0; i < standby.size() && i < commander.size(); ++i) {
      result_.controller_perturbing_ticks += commander[i].x() != kNotPerturbing;
      if (standby[i] == commander[i]) {
        disagreeing_[i] = 0;
        continue;
      }
      result_.longest_controller_disagreement = std::max(result_.longest_controller_disagreement, ++disagreeing_[i]);
      if (result_.controller_disagreements++ > 0) continue;
      auto where = [&](const Vec2& p) {
        return p.x() == kNotPerturbing ? std::string("none")
                                       : "(" + std::to_string(p.x()) + ", " + std::to_string(p.y()) + ")";
      };
      result_.first_controller_disagreement = "tick " + std::to_string(k) + ", " + c.spec(i).id +
                                              ": the standby's pseudo-goal " + where(standby[i]) +
                                              ", the commander's " + where(commander[i]);
    }
  }
}

void ChaosWorld::agent_wake(std::size_t j, double t, std::uint64_t gen) {
  Process& p = procs_[j];
  if (gen != p.gen || !p.loop) return;
  const double now = local(p, t);
  if (p.alive) {
    p.inbox->take(taken_commands_);
    for (const CommandIn& c : taken_commands_) p.loop->receive(c, now);
  }
  out_.clear();
  p.loop->step_due(now, out_);
  record_truth(p);
  send_states(j, t);
  const double next = virtual_time(p, p.loop->next_wake());
  schedule_agent(j, std::max(next, t) + agent_wake_delay(p), true, next);
}

void ChaosWorld::check_futures(const Coordinator& core) {
  // Before its first tick a coordinator has certified nothing.
  if (!core.started()) return;
  if (o_.check_pairs) {
    // The certificate's own claim, checked from outside: no two futures the daemon holds
    // (one per robot) come within the robots' radii, from the later start on. A robot a
    // restarted daemon has not heard yet is an assumption (A2), counted below.
    const std::size_t n = scenario_.agents.size();
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j)
        if (core.has_state(i) && core.has_state(j))
        for (const Future& a : core.futures(i).futures())
          for (const Future& b : core.futures(j).futures())
            if (a.bounds().overlaps(b.bounds()) && least_gap(a, b, dt_) < 0.0 && result_.pair_violations++ == 0) {
              std::ostringstream os;
              os << "tick " << core.latest_tick() << ": " << scenario_.agents[i].id << "'s future from " << a.start()
                 << " (plan " << a.plan().id << ") and " << scenario_.agents[j].id << "'s from " << b.start()
                 << " (plan " << b.plan().id << "): " << least_gap(a, b, dt_) << " m";
              result_.first_pair_violation = os.str();
            }
  }

  for (std::size_t i = 0; i < scenario_.agents.size(); ++i) {
    const PossibleFutures& f = core.futures(i);
    const std::uint64_t t = robot_tick_[i];
    if (!f.known() || t < f.report_tick() || truth_[i].empty()) continue;
    // Never heard by this coordinator (a restarted one, past its startup timeout): where
    // the scenario starts it is an assumption (docs/math.md, A2), not a future it holds.
    if (!core.has_state(i)) {
      ++result_.assumed_unheard;
      continue;
    }
    // Before its first plan a robot counts in its own numbering, at rest: any tick will do.
    const bool aligned = procs_[process_of_[i]].loop &&
                         procs_[process_of_[i]].loop->robot(i - procs_[process_of_[i]].from).heard_tick() > 0;
    double nearest = 1e9;
    for (const Future& g : f.futures()) {
      const AgentState& s = aligned ? g.at(std::max(t, g.start())) : g.at(g.rest());
      if (aligned && g.start() > t) continue;
      nearest = std::min(nearest, (s.position - robot_state_[i].position).norm() +
                                      (s.velocity - robot_state_[i].velocity).norm());
    }
    if (nearest <= 1e-6) continue;
    if (result_.off_futures++ == 0) {
      std::ostringstream os;
      const Plan& on = procs_[process_of_[i]].loop->robot(i - procs_[process_of_[i]].from).plan();
      os << scenario_.agents[i].id << " at tick " << t << " is " << nearest << " from every future the daemon holds ("
         << f.futures().size() << ", report of tick " << f.report_tick() << "; it follows plan " << on.id << " "
         << on.anchor << ".." << on.last << "; held:";
      for (const Future& g : f.futures())
        os << " [from " << g.start() << " plan " << g.plan().id << " " << g.plan().anchor << ".." << g.plan().last << "]";
      os << ")";
      result_.first_off_future = os.str();
    }
  }
}

bool ChaosWorld::all_arrived() const {
  for (std::size_t i = 0; i < scenario_.agents.size(); ++i) {
    const AgentSpec& a = scenario_.agents[i];
    const AgentState& s = robot_state_[i];
    if ((s.position - a.goal).norm() > scenario_.controller.goal_tolerance ||
        s.velocity.norm() > o_.coordinator.controller.arrival_speed)
      return false;
  }
  return true;
}

ChaosResult ChaosWorld::run() {
  for (std::size_t d = 0; d < daemons_.size(); ++d) start_daemon(d, 0.0);
  for (std::size_t j = 0; j < procs_.size(); ++j) push(procs_[j].start, Kind::AgentRestart, static_cast<std::uint32_t>(j));
  const CrashModel& cm = o_.faults.crashes;
  if (cm.daemon_rate > 0.0) push(exponential(crash_rng_, 1.0 / cm.daemon_rate), Kind::DaemonCrash, 0);
  for (const double t : cm.daemon_crash_at) push(t, Kind::DaemonCrash, 0);
  if (o_.standby)
    for (const double t : o_.standby_crash_at) push(t, Kind::DaemonCrash, 1, /*no restart*/ 1);
  // Before the wake-up at the resume (pushed later, so ordered after): it is the first
  // thing the resumed daemon does.
  for (const double t : rejoin_at_) push(t, Kind::DaemonRejoin, 0);
  if (cm.agent_rate > 0.0)
    for (std::size_t j = 0; j < procs_.size(); ++j)
      push(exponential(crash_rng_, 1.0 / cm.agent_rate), Kind::AgentCrash, static_cast<std::uint32_t>(j));
  push(dt_, Kind::Check, 0);
  while (!queue_.empty() && !done_) {
    const Event e = queue_.top();
    queue_.pop();
    if (e.t > horizon_) break;
    switch (e.kind) {
      case Kind::DaemonWake: daemon_wake(e.who, e.t, e.arg); break;
      case Kind::AgentWake: agent_wake(e.who, e.t, e.arg); break;
      case Kind::StateArrive: {
        const StateInFlight& m = states_[e.arg];
        Daemon& dm = daemons_[e.who];
        if (!dm.alive) break;
        dm.inbox.deliver(m.robot, m.writer, m.seq, m.report);
        if (dm.waiting_until >= 0.0 && e.t < dm.waiting_until && e.t >= dm.busy_until)
          schedule_daemon(e.who, e.t + daemon_wake_delay(dm), false, 0.0);
        break;
      }
      case Kind::PeerArrive: {
        const PeerInFlight& m = peer_msgs_[e.arg];
        if (daemons_[m.to].alive) daemons_[m.to].peer_inbox.push_back(e.arg);
        break;
      }
      case Kind::CommandArrive: {
        const CommandInFlight& m = commands_[e.arg];
        Process& p = procs_[m.process];
        if (!p.alive) break;
        if (!owned_by(m.robot, m.daemon, m.strength, e.t)) break;
        if (last_command_[m.robot] >= 0.0)
          result_.longest_command_gap = std::max(result_.longest_command_gap, e.t - last_command_[m.robot]);
        last_command_[m.robot] = e.t;
        p.inbox->deliver(m.robot - p.from, m.writer, m.seq, m.command);
        if (p.waiting_until >= 0.0 && e.t < p.waiting_until)
          schedule_agent(m.process, e.t + agent_wake_delay(p), false, 0.0);
        break;
      }
      case Kind::DaemonCrash: {
        Daemon& dm = daemons_[e.who];
        ++result_.daemon_crashes;
        dm.alive = false;
        dm.died = e.t;
        ++dm.gen;
        if (cm.daemon_restart >= 0.0 && e.arg == 0) push(e.t + cm.daemon_restart, Kind::DaemonRestart, e.who);
        break;
      }
      case Kind::DaemonRejoin: {
        // The old participant's readers go with it, and what they held.
        Daemon& dm = daemons_[e.who];
        if (!dm.alive) break;
        ++result_.rejoins;
        dm.inbox.clear();
        dm.peer_inbox.clear();
        break;
      }
      case Kind::DaemonRestart:
        ++daemons_[e.who].incarnation;
        start_daemon(e.who, e.t);
        if (cm.daemon_rate > 0.0) push(e.t + exponential(crash_rng_, 1.0 / cm.daemon_rate), Kind::DaemonCrash, e.who);
        break;
      case Kind::AgentCrash: {
        // The process dies; its robots drive on their own (what they hold, then braking).
        ++result_.agent_crashes;
        procs_[e.who].alive = false;
        push(e.t + cm.agent_restart, Kind::AgentRestart, e.who);
        break;
      }
      case Kind::AgentRestart: {
        Process& p = procs_[e.who];
        if (p.loop) ++p.incarnation;
        start_process(e.who, e.t);
        if (cm.agent_rate > 0.0 && p.incarnation > 1)
          push(e.t + exponential(crash_rng_, 1.0 / cm.agent_rate), Kind::AgentCrash, e.who);
        break;
      }
      case Kind::Check:
        if (all_arrived()) {
          if (arrived_at_ < 0.0) arrived_at_ = e.t;
          done_ = true;
        }
        push(e.t + dt_, Kind::Check, 0);
        break;
    }
  }
  result_.virtual_seconds = arrived_at_ >= 0.0 ? arrived_at_ : horizon_;
  ChaosResult r = std::move(result_);
  finish(r);
  return r;
}

void ChaosWorld::finish(ChaosResult& r) {
  const std::size_t n = scenario_.agents.size();
  std::uint64_t last = 0;
  for (const auto& t : truth_)
    if (!t.empty()) last = std::max(last, t.rbegin()->first);
  RunRecord& rec = r.record;
  rec.scenario = scenario_.name;
  rec.controller = to_string(o_.coordinator.controller.controller);
  rec.seed = o_.seed;
  rec.dt = dt_;
  rec.ticks = static_cast<int>(last);
  rec.timed_out = arrived_at_ < 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const AgentSpec& a = scenario_.agents[i];
    AgentTrack track;
    track.id = a.id;
    track.goal = a.goal;
    track.radius = a.radius;
    // Every tick from 0 to the last: a robot's own states; before its first one it was
    // at its start, after its last it stays; a tick it skipped (its numbering moved) is
    // interpolated between the states around it.
    const auto& t = truth_[i];
    AgentState before{a.start, Vec2::Zero()};
    std::uint64_t before_tick = 0;
    bool have_before = false;
    auto it = t.begin();
    for (std::uint64_t k = 0; k <= last; ++k) {
      while (it != t.end() && it->first <= k) {
        before = it->second;
        before_tick = it->first;
        have_before = true;
        ++it;
      }
      AgentState s = before;
      if (have_before && before_tick < k && it != t.end()) {
        const double w = static_cast<double>(k - before_tick) / static_cast<double>(it->first - before_tick);
        s.position = before.position + w * (it->second.position - before.position);
        s.velocity = before.velocity + w * (it->second.velocity - before.velocity);
      }
      track.position.push_back(s.position);
      track.velocity.push_back(s.velocity);
    }
    track.arrival_time = arrival_time(track, dt_, scenario_.controller.goal_tolerance);
    rec.agents.push_back(std::move(track));
  }
  r.metrics = compute_metrics(scenario_, rec, {});
  // The worst moments, and how long anything overlapped.
  std::vector<WallContact> contacts;
  std::uint64_t overlapping = 0;
  for (std::size_t k = 0; k <= last; ++k) {
    for (std::size_t i = 0; i < n; ++i) {
      const Vec2& p = rec.agents[i].position[k];
      bool over = false;
      for (std::size_t j = i + 1; j < n; ++j) {
        const double gap = (p - rec.agents[j].position[k]).norm() - rec.agents[i].radius - rec.agents[j].radius;
        over |= gap < -1e-6;
        if (gap < r.worst_pair.gap) r.worst_pair = {gap, k, rec.agents[i].id + " and " + rec.agents[j].id};
      }
      const double wall = walls_.clearance(p, 10.0) - rec.agents[i].radius;
      over |= wall < -1e-6;
      if (wall < r.worst_wall.gap) r.worst_wall = {wall, k, rec.agents[i].id + " and the walls"};
      overlapping += over;
    }
  }
  r.overlap_seconds = static_cast<double>(overlapping) * dt_;
  r.all_arrived = arrived_at_ >= 0.0;
  r.makespan = arrived_at_;
  r.all_at_rest = true;
  for (const AgentState& s : robot_state_) r.all_at_rest &= s.velocity.norm() < 1e-9;
  // The figures of the daemon that commanded last.
  const Daemon* commander = &daemons_[0];
  for (const Daemon& dm : daemons_)
    if (dm.core && dm.alive && dm.commanding()) commander = &dm;
  if (commander->core) {
    r.ticks = commander->core->schedule().ticks();
    r.overruns = commander->core->schedule().overruns();
  }
  r.plans_sent += plans_sent_;
  r.plans_refused += plans_refused_;
  for (const Process& p : procs_)
    if (p.loop)
      for (std::size_t i = 0; i < p.loop->size(); ++i) {
        r.plans_missed += p.loop->robot(i).missed();
        r.plans_refused_by_robots += p.loop->robot(i).refused();
        r.fenced_commands += p.loop->robot(i).fenced();
      }
  r.daemon_stalls = daemons_[0].stalls.spans.size();
  for (const auto& [b, e] : daemons_[0].stalls.spans) r.longest_daemon_stall = std::max(r.longest_daemon_stall, e - b);
  for (const Process& p : procs_) {
    r.agent_stalls += p.stalls.spans.size();
    for (const auto& [b, e] : p.stalls.spans) r.longest_agent_stall = std::max(r.longest_agent_stall, e - b);
  }
}

}  // namespace

ChaosResult run_chaos(const Scenario& scenario, const ChaosOptions& options) {
  ChaosWorld world(scenario, options);
  return world.run();
}

}  // namespace fleet
