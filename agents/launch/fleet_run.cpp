#include "fleet_run.hpp"

#include <thread>

#include <algorithm>
#include <filesystem>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <csignal>
#include <sstream>
#include <stdexcept>

#include "fleet/control/fleet_controller.hpp"
#include "fleet/dds/convert.hpp"
#include "fleet/realtime/latency_log.hpp"

namespace fleet {

namespace {
/// Ticks a recording fills by holding an agent at rest (its wait before the first command).
constexpr std::uint64_t kMaxRestFill = 100000;
/// Longest gap a recording interpolates across while the agent moves: a real-time
/// state that missed its tick is relabelled to the next one (SimulatedAgent::align).
constexpr std::uint64_t kMaxInterpolated = 5;
std::string num(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}
}  // namespace

void add_agent_program(std::map<std::string, std::string>& programs, const std::string& spec) {
  const std::size_t eq = spec.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size())
    throw std::invalid_argument("agent program '" + spec + "': expected ID=PATH");
  const std::string id = spec.substr(0, eq);
  if (!programs.emplace(id, spec.substr(eq + 1)).second)
    throw std::invalid_argument("agent program for '" + id + "' given twice");
}

FleetRun::FleetRun(const Scenario& scenario, FleetRunOptions options)
    : scenario_(scenario), o_(std::move(options)) {
  if (o_.bin_dir.empty()) o_.bin_dir = executable_dir();
  if (o_.swarm < 0 || (o_.swarm > 0 && o_.lockstep))
    throw std::invalid_argument("swarm processes run in real time only: use swarm > 0 without lockstep");
  if (o_.swarm > 0 && !o_.agent_programs.empty())
    throw std::invalid_argument("agent programs replace fleet_agent processes: not with swarm processes");
  for (const auto& [id, program] : o_.agent_programs) {
    if (std::none_of(scenario_.agents.begin(), scenario_.agents.end(), [&](const AgentSpec& a) { return a.id == id; }))
      throw std::invalid_argument("agent program for '" + id + "': no such agent in the scenario");
    if (program.empty()) throw std::invalid_argument("agent program for '" + id + "' is empty");
  }
  join_domain();
  for (std::size_t i = 0; i < scenario_.agents.size(); ++i) index_[scenario_.agents[i].id] = i;
  tracks_.resize(scenario_.agents.size());
  command_gap_.resize(scenario_.agents.size());
  filled_.resize(scenario_.agents.size());
  agents_.assign(scenario_.agents.size(), -1);
}

void FleetRun::join_domain() {
  states_ = {};
  statuses_ = {};
  diagnostics_ = {};
  observer_.reset();
  observer_ = std::make_unique<dds::FleetParticipant>(
      o_.domain, "fleet_observer", o_.capacity,
      dds::Security{o_.security_dir, "operator-launcher", dds::Role::Operator, {}});
  // Every state on the domain, the scenario's agents' kept on take. No content
  // filter: Fast DDS 2.9.1 updates a writer's table of its readers' filters from the
  // discovery thread without the writer's lock while the writing thread walks it
  // (upstream issues 4878, 6502's neighbourhood), so a recorder re-matched in the
  // middle of a run (a lease that lapsed in a stall) once corrupted a swarm's table:
  // that swarm's states stopped reaching the recorder and the swarm later crashed in
  // ContentFilterInfo::cdr_serialize. Secured, the partitions already bound what it gets.
  states_ = observer_->state_recorder();
  statuses_ = observer_->status_reader();
  diagnostics_ = observer_->diagnostics_reader();
}

FleetRun::~FleetRun() { shutdown(); }

std::vector<std::string> FleetRun::daemon_argv(bool standby) const {
  std::vector<std::string> argv{o_.bin_dir + "/fleet_daemon", o_.scenario_file,
                                "--domain", std::to_string(o_.domain), "--controller", o_.controller,
                                "--qp-solver", o_.qp_solver, "--seed", std::to_string(o_.seed),
                                "--capacity", std::to_string(o_.capacity)};
  if (o_.lockstep) argv.push_back("--lockstep");
  if (!o_.security_dir.empty()) argv.insert(argv.end(), {"--security", o_.security_dir});
  if (o_.standby)
    argv.insert(argv.end(), {"--role", standby ? "standby" : "primary", "--name", standby ? "fleet_standby" : "fleet_daemon"});
  // Its own identity (make-fleet-pki.sh --daemons standby).
  if (standby && !o_.security_dir.empty()) argv.insert(argv.end(), {"--identity", "daemon-standby"});
  const std::vector<std::string>& extra = standby && !o_.standby_args.empty() ? o_.standby_args : o_.daemon_args;
  argv.insert(argv.end(), extra.begin(), extra.end());
  const std::vector<std::string>& prefix = standby && o_.standby_prefix ? *o_.standby_prefix : o_.daemon_prefix;
  argv.insert(argv.begin(), prefix.begin(), prefix.end());
  return argv;
}

void FleetRun::start_daemon() {
  daemon_ = procs_.spawn(daemon_argv(false), o_.log_dir.empty() ? "" : o_.log_dir + "/daemon.log");
}

void FleetRun::start_standby() {
  if (!o_.standby) throw std::logic_error("start_standby: FleetRunOptions::standby is not set");
  standby_ = procs_.spawn(daemon_argv(true), o_.log_dir.empty() ? "" : o_.log_dir + "/standby.log");
}

void FleetRun::signal_standby(int sig) {
  if (standby_ >= 0) procs_.signal(standby_, sig);
}

void FleetRun::stop_daemon(int sig) {
  if (daemon_ < 0) return;
  procs_.signal(daemon_, sig);
  procs_.wait(daemon_, 10.0);
  daemon_ = -1;
}

void FleetRun::signal_daemon(int sig) {
  if (daemon_ >= 0) procs_.signal(daemon_, sig);
}

void FleetRun::start_agent(std::size_t i) {
  if (o_.swarm > 0) throw std::logic_error("start_agent: this run's agents live in swarm processes");
  const AgentSpec& a = scenario_.agents[i];
  // A restarted agent resumes from where it was last seen.
  const Vec2 from = tracks_[i].empty() ? a.start : tracks_[i].rbegin()->second.position;
  // fleet_agent, or the program chosen for this id, with the same command line.
  std::string program = o_.bin_dir + "/fleet_agent";
  if (const auto it = o_.agent_programs.find(a.id); it != o_.agent_programs.end())
    program = it->second.find('/') == std::string::npos ? o_.bin_dir + "/" + it->second : it->second;
  std::vector<std::string> argv{program, "--id", a.id, "--start", num(from.x()),
                                num(from.y()), "--radius", num(a.radius), "--max-accel", num(a.max_accel),
                                "--max-speed", num(a.max_speed), "--dt", num(scenario_.controller.dt),
                                "--domain", std::to_string(o_.domain), "--watchdog", num(o_.watchdog),
                                "--capacity", std::to_string(o_.capacity)};
  if (o_.lockstep) argv.push_back("--lockstep");
  if (!o_.security_dir.empty()) argv.insert(argv.end(), {"--security", o_.security_dir});
  if (o_.measure_latency && !o_.log_dir.empty())
    argv.insert(argv.end(), {"--latency-out", o_.log_dir + "/latency_agent_" + a.id + ".txt"});
  agents_[i] = procs_.spawn(argv, o_.log_dir.empty() ? "" : o_.log_dir + "/agent_" + a.id + ".log");
}

void FleetRun::start_swarm(int j) {
  const std::size_t n = scenario_.agents.size(), k = static_cast<std::size_t>(o_.swarm);
  const std::size_t from = static_cast<std::size_t>(j) * n / k, to = static_cast<std::size_t>(j + 1) * n / k;
  if (from >= to) return;  // more processes than agents
  std::vector<std::string> argv{o_.bin_dir + "/fleet_agent_swarm", o_.scenario_file, "--from", std::to_string(from),
                                "--to", std::to_string(to), "--domain", std::to_string(o_.domain),
                                "--capacity", std::to_string(o_.capacity), "--watchdog", num(o_.watchdog)};
  if (!o_.security_dir.empty())
    argv.insert(argv.end(), {"--security", o_.security_dir, "--identity", "swarm-" + std::to_string(j)});
  if (o_.measure_latency && !o_.log_dir.empty())
    argv.insert(argv.end(), {"--latency-out", o_.log_dir + "/latency_swarm_" + std::to_string(j) + ".txt"});
  swarms_.push_back(procs_.spawn(argv, o_.log_dir.empty() ? "" : o_.log_dir + "/swarm_" + std::to_string(j) + ".log"));
}

void FleetRun::kill_agent(std::size_t i, int sig) {
  if (agents_[i] < 0) return;
  procs_.signal(agents_[i], sig);
  procs_.wait(agents_[i], 10.0);
  agents_[i] = -1;
}

void FleetRun::signal_agent(std::size_t i, int sig) {
  if (agents_[i] >= 0) procs_.signal(agents_[i], sig);
}

void FleetRun::start_all() {
  // Secured, the recorder authenticates with each agent on its own, and that can take
  // longer than the first 400 ticks of a lockstep run (the agents' state history), whose
  // states were then lost to it. Lockstep agents speak only once a coordinator is there,
  // so start them first, and the daemon once the recorder has matched every one. (In
  // real time 400 states are 20 s; there agents that wait long for a daemon sit at rest
  // longer than the recorder fills in.)
  const bool secured = !o_.security_dir.empty() && o_.lockstep;
  if (!secured) start_daemon();
  if (!secured && o_.standby) start_standby();
  std::size_t writers = 0;
  if (o_.swarm > 0) {
    for (int j = 0; j < o_.swarm; ++j) start_swarm(j);
    writers = std::min<std::size_t>(static_cast<std::size_t>(o_.swarm), scenario_.agents.size());
  } else {
    for (std::size_t i = 0; i < scenario_.agents.size(); ++i) start_agent(i);
    writers = scenario_.agents.size();
  }
  if (!secured) return;
  // Under CPU load a Fast DDS 2.9.1 authentication handshake between two participants
  // can stall for good (seen 1 in 15 runs of the secured isolation test beside a busy
  // process: the recorder never matched one agent's writer in 270 s while the daemon
  // had). A new participant (a new GUID) handshakes afresh; nothing is lost, since
  // the agents speak only once the daemon is up.
  constexpr int kJoins = 3;
  for (int join = 1;; ++join) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (states_.matched() < static_cast<int>(writers) && std::chrono::steady_clock::now() < end)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (states_.matched() >= static_cast<int>(writers) || join == kJoins) break;
    std::fprintf(stderr, "fleet_run: the recorder matched %d of %zu state writers in 10 s (secured discovery "
                 "stalled); joining the domain again (%d of %d)\n", states_.matched(), writers, join + 1, kJoins);
    join_domain();
  }
  start_daemon();
  if (!o_.standby) return;
  // The standby once the daemon's participant is through its handshakes (the recorder has
  // matched its status writer): two daemons started together failed to authenticate each
  // other in 1 of 20 secured runs here (Fast DDS 2.9.1), and each then commanded alone.
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (statuses_.matched() < 1 && std::chrono::steady_clock::now() < end)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  start_standby();
}

void FleetRun::fill_gap(std::map<std::uint64_t, AgentState>& track, std::uint64_t tick, const AgentState& next) {
  const auto [last, before] = *track.rbegin();
  const std::uint64_t gap = tick - last;
  // An agent first answered takes the coordinator's tick numbers; until then it sat
  // at rest where it was.
  const bool at_rest = before.velocity.norm() == 0.0;
  if (!(at_rest ? gap <= kMaxRestFill : gap <= kMaxInterpolated)) return;
  for (std::uint64_t k = last + 1; k < tick; ++k) {
    const double w = static_cast<double>(k - last) / static_cast<double>(gap);
    const AgentState s = at_rest ? before
                                 : AgentState{(1 - w) * before.position + w * next.position,
                                              (1 - w) * before.velocity + w * next.velocity};
    track.emplace_hint(track.end(), k, s);
    filled_[static_cast<std::size_t>(&track - tracks_.data())].insert(k);
    interpolated_ += !at_rest;
  }
}

void FleetRun::poll(double seconds) {
  states_.wait(seconds);
  auto record = [&](const msg::AgentState& s) {
    const std::size_t i = index_.at(s.agent_id());
    auto& track = tracks_[i];
    const AgentState now{dds::from_msg(s.position()), dds::from_msg(s.velocity())};
    if (!track.empty() && s.tick() > track.rbegin()->first + 1) fill_gap(track, s.tick(), now);
    track[s.tick()] = now;
    // A newer command heard: the steps since the one before it (states arrive in order
    // from each agent's writer, and a recorder that lost one would only see a larger gap).
    CommandGap& g = command_gap_[i];
    g.term = std::max(g.term, s.term());
    if (s.heard_tick() > g.heard_tick) {
      if (g.heard_tick > 0 && s.heard_at_tick() > g.heard_at) g.largest = std::max(g.largest, s.heard_at_tick() - g.heard_at);
      g.heard_tick = s.heard_tick();
      g.heard_at = s.heard_at_tick();
    }
    if (s.heard_tick() > 0 && !g.commanded) {
      g.commanded = true;
      if (++commanded_agents_ == command_gap_.size())
        all_commanded_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - made_).count();
    }
    filled_[i].erase(s.tick());  // a late state replaces what was filled in
  };
  // Secured: a sample whose writer is not yet discovered waits (up to 5 s) until it is.
  const auto clock_now = std::chrono::steady_clock::now();
  std::vector<Unverified> waiting;
  waiting.swap(unverified_);
  msg::AgentState s;
  eprosima::fastdds::dds::SampleInfo si;
  // At most a poll's worth of takes: a recorder that fell behind (a backlog makes each
  // take slower) returns to its caller, which may have been asked to stop (Ctrl-C
  // waited minutes for a secured 200-agent fleet's backlog).
  const auto take_until = clock_now + std::chrono::milliseconds(50);
  for (std::size_t n = 0; states_.take(s, &si);) {
    if (index_.count(s.agent_id())) waiting.push_back({s, si, clock_now});
    if (++n % 64 == 0 && std::chrono::steady_clock::now() > take_until) break;
  }
  for (Unverified& u : waiting) {
    const dds::Origin origin = observer_->origin_of(u.info, u.state.agent_id());
    if (origin == dds::Origin::Granted) record(u.state);
    else if (origin == dds::Origin::Unknown && clock_now - u.since < std::chrono::seconds(5)) unverified_.push_back(u);
    else if (origin == dds::Origin::Unknown && unverified_dropped_++ % 100 == 0)
      std::fprintf(stderr, "fleet_run: a state of '%s' dropped: its writer was not discovered within 5 s (%zu so far)\n",
                   u.state.agent_id().c_str(), unverified_dropped_);
  }
  msg::AgentStatus st;
  while (statuses_.take(st)) status_[st.agent_id()] = st;
  msg::TickDiagnostics d;
  while (diagnostics_.take(d)) {
    if (!d.commanding()) continue;  // a standby's: it commands nobody
    commander_ = d.coordinator();
    commander_term_ = d.term();
    ++budget_.diagnostics;
    budget_.ticks = d.ticks();
    daemon_tick_ = std::max(daemon_tick_, d.tick());
    budget_.overruns = d.overruns();
    budget_.on_time_ratio = d.on_time_ratio();
    budget_.max_compute_ms = std::max(budget_.max_compute_ms, d.compute_ms());
    compute_ms_.push_back(d.compute_ms());
    budget_.max_late_ms = std::max(budget_.max_late_ms, d.late_ms());
    budget_.max_margin_m = std::max(budget_.max_margin_m, d.max_margin_m());
    budget_.fallbacks += d.fallbacks();
  }
}

namespace {
/// The q-quantile (nearest rank) of `v`, 0 when empty.
double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5))];
}
}  // namespace

RunTiming FleetRun::timing() const {
  RunTiming t = budget_;
  std::vector<LatencySample> samples;
  if (o_.measure_latency && !o_.log_dir.empty() && std::filesystem::is_directory(o_.log_dir)) {
    for (const auto& e : std::filesystem::directory_iterator(o_.log_dir)) {
      const std::string name = e.path().filename().string();
      if (name.rfind("latency_", 0) == 0) read_latency_log(e.path().string(), samples);
    }
  }
  std::vector<double> ms, wait_ms;
  for (const LatencySample& s : samples) {
    ms.push_back(1e3 * s.latency);
    wait_ms.push_back(1e3 * s.state_wait);
  }
  t.latency_samples = ms.size();
  t.latency_median_ms = quantile(ms, 0.5);
  t.latency_p99_ms = quantile(ms, 0.99);
  t.latency_max_ms = quantile(ms, 1.0);
  t.state_wait_median_ms = quantile(wait_ms, 0.5);
  t.state_wait_p99_ms = quantile(wait_ms, 0.99);
  t.median_compute_ms = quantile(compute_ms_, 0.5);
  return t;
}

namespace {
/// The simulator's arrival test (FleetController::arrived): near the goal, nearly at rest.
bool arrived(const AgentState& s, const AgentSpec& a, double tolerance) {
  return (s.position - a.goal).norm() <= tolerance && s.velocity.norm() <= FleetControllerOptions{}.arrival_speed;
}
}  // namespace

bool FleetRun::at_goal(std::size_t i) const {
  if (tracks_[i].empty()) return false;
  return arrived(tracks_[i].rbegin()->second, scenario_.agents[i], scenario_.controller.goal_tolerance);
}

bool FleetRun::all_arrived() const {
  for (std::size_t i = 0; i < tracks_.size(); ++i)
    if (!at_goal(i)) return false;
  return true;
}

const msg::AgentStatus* FleetRun::status(const std::string& id) const {
  auto it = status_.find(id);
  return it == status_.end() ? nullptr : &it->second;
}

std::size_t FleetRun::missing_ticks() const {
  std::size_t missing = 0;
  for (const auto& track : tracks_) {
    if (track.empty()) continue;
    const auto last = static_cast<std::size_t>(track.rbegin()->first);
    missing += last + 1 - track.size();
  }
  return missing;
}

std::size_t FleetRun::complete_ticks() const {
  std::size_t ticks = SIZE_MAX;
  for (const auto& track : tracks_) {
    std::size_t contiguous = 0;
    for (const auto& [tick, s] : track) {
      if (tick != static_cast<std::uint64_t>(contiguous)) break;
      ++contiguous;
    }
    ticks = std::min(ticks, contiguous);
  }
  return ticks == SIZE_MAX ? 0 : ticks;
}

std::uint64_t FleetRun::settle(double timeout_s) {
  std::uint64_t newest = 0;
  for (std::size_t i = 0; i < tracks_.size(); ++i) newest = std::max(newest, latest_tick(i));
  poll_until([&] { return complete_ticks() > newest; }, timeout_s);
  const std::size_t complete = complete_ticks();
  if (complete == 0) return 0;
  // The simulator stops at the first tick where every agent has arrived, or when
  // tick * dt reaches the time limit.
  const double dt = scenario_.controller.dt;
  const auto limit = static_cast<std::uint64_t>(std::ceil(scenario_.run.time_limit / dt - 1e-9));
  const std::uint64_t last = std::min<std::uint64_t>(complete - 1, limit);
  for (std::uint64_t k = 0; k <= last; ++k) {
    bool all = true;
    for (std::size_t i = 0; i < tracks_.size() && all; ++i)
      all = arrived(tracks_[i].at(k), scenario_.agents[i], scenario_.controller.goal_tolerance);
    if (all) return k;
  }
  return last;
}

RunRecord FleetRun::record(std::uint64_t last_tick) const {
  RunRecord r;
  r.scenario = scenario_.name;
  r.controller = o_.controller;
  r.seed = o_.seed;
  r.dt = scenario_.controller.dt;
  // Metrics compare agents tick by tick, so a lost sample must not shift a track:
  // every track is cut at the first tick some agent lacks (agents recorded past the
  // common length were at rest at their goal).
  std::size_t ticks = complete_ticks();
  if (last_tick < ticks) ticks = static_cast<std::size_t>(last_tick) + 1;
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    AgentTrack t;
    t.id = scenario_.agents[i].id;
    t.goal = scenario_.agents[i].goal;
    t.radius = scenario_.agents[i].radius;
    for (auto it = tracks_[i].begin(); t.position.size() < ticks; ++it) {
      t.position.push_back(it->second.position);
      t.velocity.push_back(it->second.velocity);
    }
    r.agents.push_back(std::move(t));
  }
  r.ticks = ticks == 0 ? 0 : static_cast<int>(ticks) - 1;
  return r;
}

MeasuredSafety FleetRun::measured() const {
  return measured_safety(scenario_, tracks_, FleetControllerOptions{}.arrival_speed, &filled_);
}

std::vector<ChildExit> FleetRun::check_processes() {
  std::vector<ChildExit> ended = procs_.reap_exited();
  exits_.insert(exits_.end(), ended.begin(), ended.end());
  return ended;
}

void FleetRun::shutdown() {
  for (ChildExit& e : procs_.terminate_all()) exits_.push_back(std::move(e));
}

}  // namespace fleet
