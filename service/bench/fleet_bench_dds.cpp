// fleet_bench_dds: the service over DDS on this machine, real-time mode.
//  * latency: N fleet_agent processes on a generated open field; each records the
//    time from publishing a state to receiving the command computed from it;
//    prints the median and p99 over all agents' samples;
//  * memory: the daemon's resident set (VmRSS, VmHWM) with M agents simulated by
//    four fleet_agent_swarm processes, after `--seconds` of running;
//  * hop: the transport alone, a state answered by an echo process at once (the
//    round trip), and how late a sleeping thread wakes (the jitter the phase lock
//    absorbs), alone or (--hop-under-load) beside each latency run;
//  * flood (--flood RATE): only a third participant publishing made-up agents'
//    states at RATE samples/s for --seconds (deploy/netfault.sh);
//  * cost: what each agent process costs (CPU, threads, shared-memory files) with
//    N agents as N fleet_agent processes and as K fleet_agent_swarm processes.
//   fleet_bench_dds [--latency 10,50] [--memory 1000] [--cost 20] [--cost-swarms 1,4]
//                   [--hop 20] [--hop-under-load] [--seconds 20] [--domain 120] [--capacity 2000]
#include <atomic>
#include <csignal>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <sstream>
#include <thread>

#include <unistd.h>

#include "fleet/metrics/percentile.hpp"
#include "fleet/dds/convert.hpp"
#include "fleet/dds/fleet_participant.hpp"
#include "fleet/dds/profiles.hpp"
#include "fleet/dds/teardown_guard.hpp"
#include "fleet/dds/topics.hpp"
#include "fleet/realtime/latency_log.hpp"
#include "fleet/scenario/scenario_generator.hpp"
#include "fleet/scenario/scenario_writer.hpp"
#include "process_group.hpp"

namespace {

using namespace fleet;

Scenario field(std::size_t n) {
  GeneratorParams gp;
  gp.kind = GeneratedKind::OpenField;
  gp.agents = n;
  gp.seed = 1;
  return generate_scenario(gp);
}

std::string num(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

long proc_kib(pid_t pid, const std::string& key) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(key, 0) == 0) return std::stol(line.substr(key.size()));
  return -1;
}

void sleep_s(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

/// "--capacity N" for a child, when the bench was given one (else the children's
/// default; this also lets the bench drive binaries that predate the option).
std::vector<std::string> g_capacity_args;
std::vector<std::string> with_capacity(std::vector<std::string> argv) {
  argv.insert(argv.end(), g_capacity_args.begin(), g_capacity_args.end());
  return argv;
}

/// CPU seconds (user + system) the process has used so far, from /proc/<pid>/stat.
double cpu_seconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  const std::size_t close = text.rfind(')');  // the command name may hold spaces
  if (close == std::string::npos) return 0.0;
  std::istringstream fields(text.substr(close + 2));
  std::string f;
  double utime = 0, stime = 0;
  for (int k = 3; fields >> f; ++k) {  // field 3 is the state
    if (k == 14) utime = std::stod(f);
    if (k == 15) {
      stime = std::stod(f);
      break;
    }
  }
  return (utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

/// Fast DDS files in /dev/shm (segments, port queues, their locks and semaphores).
std::size_t shm_files() {
  std::size_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator("/dev/shm"))
    if (e.path().filename().string().find("fastrtps") != std::string::npos) ++n;
  return n;
}

/// The transport alone: a state written by this process, answered by a command from
/// an echo process (this binary with --hop-echo) that takes it the way the daemon
/// does; `seconds` of samples at the control period. Prints the round trip and how
/// late this thread woke for each sample (the jitter the agents' 2 ms target wait
/// absorbs), both as median / p99.
void hop(const std::string& bin, const std::string& dir, double seconds, int domain, const char* label) {
  ProcessGroup procs;
  procs.spawn({bin + "/fleet_bench_dds", "--hop-echo", "--domain", std::to_string(domain)}, dir + "/hop_echo.log");
  fleet::dds::FleetParticipant p(domain, "fleet_bench_hop");
  auto states = p.state_writer();
  auto commands = p.command_reader_for("hop");
  for (int i = 0; i < 4000 && commands.matched() < 1; ++i) sleep_s(0.005);
  if (!states.wait_matched(1, 20.0) || commands.matched() < 1) {
    std::printf("hop      echo process not matched within 20 s\n");
    return;
  }
  fleet::msg::AgentState s;
  s.agent_id("hop");
  fleet::msg::AgentCommand c;
  std::vector<double> rtt, late;
  const double period = 0.05;
  auto due = std::chrono::steady_clock::now();
  for (std::uint64_t k = 0; static_cast<double>(k) * period < seconds; ++k) {
    due += std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(period));
    std::this_thread::sleep_until(due);
    const auto t0 = std::chrono::steady_clock::now();
    late.push_back(1e3 * std::chrono::duration<double>(t0 - due).count());
    s.tick(k);
    states.write(s);
    bool answered = false;
    while (!answered && std::chrono::steady_clock::now() - t0 < std::chrono::milliseconds(40)) {
      commands.wait(0.04);
      while (commands.take(c)) answered = answered || c.state_tick() == k;
    }
    if (answered) rtt.push_back(1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::printf("hop      %-22s %5zu samples  round trip median %5.2f ms  p99 %5.2f ms  "
              "wake-up lateness median %5.2f ms  p99 %5.2f ms\n",
              label, rtt.size(), percentile(rtt, 0.5), percentile(rtt, 0.99), percentile(late, 0.5),
              percentile(late, 0.99));
  std::fflush(stdout);
  procs.terminate_all();
}

/// The echo side of `hop`: answers every state with a command for its tick.
int hop_echo(int domain) {
  fleet::dds::FleetParticipant p(domain, "fleet_bench_hop_echo");
  auto states = p.state_reader();
  auto commands = p.command_writer();
  fleet::msg::AgentState s;
  fleet::msg::AgentCommand c;
  c.agent_id("hop");
  static std::atomic<bool> stop{false};
  std::signal(SIGTERM, [](int) { stop = true; });
  while (!stop) {
    states.wait(0.1);
    while (states.take(s)) {
      c.state_tick(s.tick());
      c.tick(s.tick());
      commands.write(c);
    }
  }
  return 0;
}

/// A third participant flooding the domain with states of made-up agent ids, at
/// `rate` samples/s for `seconds` (the fault tests, deploy/netfault.sh). Prints what
/// it sent, then (with `linger`) stays, silent, until SIGTERM or SIGINT, then leaves
/// within the teardown bound: its writer's history of 200k samples took over ten
/// minutes to delete in a clean-clone suite run (a lagging reader; teardown_guard.hpp),
/// and the fault test waited on it. Lingering keeps its departure out of the fleet's
/// run: a participant whose writer leaves with a large history in another's recorder
/// can deadlock that one in Fast DDS 2.9 (upstream issue 6502: EDP's writer removal
/// waits on the event thread, which waits on the PDP mutex in
/// check_remote_participant_liveliness), which stopped fleet_launch's recorder in 2 of
/// 12 flood runs.
void flood(double rate, double seconds, int domain, bool linger) {
  std::optional<fleet::dds::TeardownGuard> teardown;  // outlives the DDS entities below
  fleet::dds::FleetParticipant p(domain, "fleet_bench_flood");
  // Best effort: what the daemon's real-time reader takes, and no reliable reader (the
  // recorder of the run) matches it. Sent reliably, its 400-sample history per id kept
  // the recorder repairing it: in a clean-clone suite run the recorder stopped 20 s after
  // the flood (every participant dropped it), and the run's verdict missed an arrival.
  auto states = p.best_effort_state_writer();
  fleet::msg::AgentState s;
  std::vector<std::string> ids;
  for (int i = 0; i < 1000; ++i) ids.push_back("flood_" + std::to_string(i));
  const auto t0 = std::chrono::steady_clock::now();
  std::uint64_t sent = 0;
  auto since_start = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  for (double elapsed = 0.0; elapsed < seconds; elapsed = since_start()) {
    // Catch up to the rate, then sleep a millisecond. A write can block (a reliable
    // reader that lags): the clock is read again every 64 samples, so that the flood
    // ends on time (it once went on for 126 s of a 10 s flood).
    for (; static_cast<double>(sent) < rate * elapsed; ++sent) {
      if (sent % 64 == 63 && since_start() >= seconds) break;
      s.agent_id(ids[sent % ids.size()]);
      s.position(fleet::dds::to_msg(Vec2(0.01 * static_cast<double>(sent % 500), 1.0)));
      s.tick(sent);
      states.write(s);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("flood    %llu states of %zu made-up ids in %.1f s (%.0f samples/s)\n",
              static_cast<unsigned long long>(sent), ids.size(), wall, static_cast<double>(sent) / wall);
  std::fflush(stdout);
  static std::atomic<bool> leave{false};
  std::signal(SIGTERM, [](int) { leave = true; });
  std::signal(SIGINT, [](int) { leave = true; });
  while (linger && !leave) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  teardown.emplace("fleet_bench_dds", fleet::dds::kTeardownSeconds, 0);
}

void latency(const std::string& bin, const std::string& dir, std::size_t n, double seconds, int domain,
             bool hop_under_load) {
  const Scenario s = field(n);
  const std::string file = dir + "/field_" + std::to_string(n) + ".yaml";
  std::ofstream(file) << scenario_to_yaml(s);
  ProcessGroup procs;
  procs.spawn(with_capacity({bin + "/fleet_daemon", file, "--domain", std::to_string(domain), "--log-level", "warn"}),
              dir + "/daemon_" + std::to_string(n) + ".log");
  std::vector<std::string> outs;
  std::vector<pid_t> agents;
  for (std::size_t i = 0; i < n; ++i) {
    const AgentSpec& a = s.agents[i];
    outs.push_back(dir + "/latency_" + std::to_string(n) + "_" + a.id + ".txt");
    std::filesystem::remove(outs.back());
    agents.push_back(procs.spawn(with_capacity({bin + "/fleet_agent", "--id", a.id, "--start", num(a.start.x()),
                                                num(a.start.y()),
                                  "--domain", std::to_string(domain), "--latency-out", outs.back(),
                                  "--log-level", "warn"}),
                                 dir + "/agents_" + std::to_string(n) + ".log"));
  }
  if (hop_under_load && seconds > 10.0) {  // after start-up, beside the loaded fleet
    sleep_s(5.0);
    hop(bin, dir, seconds - 5.0, domain + 1, ("beside " + std::to_string(n) + " agents").c_str());
  } else {
    sleep_s(seconds);
  }
  for (pid_t pid : agents) procs.signal(pid, SIGTERM);
  for (pid_t pid : agents) procs.wait(pid, 10.0);
  procs.terminate_all();
  std::vector<LatencySample> samples;
  for (const std::string& f : outs) read_latency_log(f, samples);
  std::vector<double> all, lead;
  for (const LatencySample& l : samples) {
    all.push_back(1e3 * l.latency);
    lead.push_back(1e3 * l.state_wait);
  }
  std::printf("latency  %4zu agent processes  %7zu samples  median %7.2f ms  p99 %7.2f ms  "
              "(states in before their tick was due: median %5.2f ms, p99 %5.2f ms)\n",
              n, all.size(), percentile(all, 0.5), percentile(all, 0.99), percentile(lead, 0.5),
              percentile(lead, 0.99));
  std::fflush(stdout);
}

void memory(const std::string& bin, const std::string& dir, std::size_t n, double seconds, int domain) {
  const Scenario s = field(n);
  const std::string file = dir + "/field_" + std::to_string(n) + ".yaml";
  std::ofstream(file) << scenario_to_yaml(s);
  ProcessGroup procs;
  const pid_t daemon = procs.spawn(with_capacity({bin + "/fleet_daemon", file, "--domain", std::to_string(domain),
                                                  "--log-level",
                                    "warn"}),
                                   dir + "/daemon_mem.log");
  const long idle = proc_kib(daemon, "VmRSS:");
  const std::size_t per = (n + 3) / 4;
  for (std::size_t from = 0; from < n; from += per)
    procs.spawn(with_capacity({bin + "/fleet_agent_swarm", file, "--from", std::to_string(from), "--to",
                 std::to_string(std::min(n, from + per)), "--domain", std::to_string(domain)}),
                dir + "/swarm.log");
  sleep_s(seconds);
  std::printf("memory   %4zu agents in 4 swarm processes  daemon VmRSS %ld MiB  VmHWM %ld MiB  (at start %ld MiB)\n", n,
              proc_kib(daemon, "VmRSS:") / 1024, proc_kib(daemon, "VmHWM:") / 1024, idle / 1024);
  std::fflush(stdout);
  procs.terminate_all();
}

/// N agents of an open field, as N fleet_agent processes (`swarms` = 0) or as
/// `swarms` fleet_agent_swarm processes, for `seconds`: the agents' CPU per agent
/// and second, the daemon's CPU, threads per agent process and the Fast DDS files
/// they added to /dev/shm (a process-wide count: other fleets on the host add to it).
void process_cost(const std::string& bin, const std::string& dir, std::size_t n, int swarms, double seconds,
                  int domain) {
  const Scenario s = field(n);
  const std::string file = dir + "/cost_" + std::to_string(n) + ".yaml";
  std::ofstream(file) << scenario_to_yaml(s);
  const std::size_t shm_before = shm_files();
  ProcessGroup procs;
  const pid_t daemon = procs.spawn(with_capacity({bin + "/fleet_daemon", file, "--domain", std::to_string(domain),
                                                  "--log-level",
                                    "warn"}),
                                   dir + "/daemon_cost.log");
  std::vector<pid_t> agents;
  if (swarms == 0) {
    for (const AgentSpec& a : s.agents)
      agents.push_back(procs.spawn(with_capacity({bin + "/fleet_agent", "--id", a.id, "--start", num(a.start.x()),
                                    num(a.start.y()), "--domain", std::to_string(domain), "--log-level", "warn"}),
                                   dir + "/agents_cost.log"));
  } else {
    for (int j = 0; j < swarms; ++j)
      agents.push_back(procs.spawn(with_capacity({bin + "/fleet_agent_swarm", file, "--from",
                                                  std::to_string(j * n / swarms),
                                    "--to", std::to_string((j + 1) * n / swarms), "--domain", std::to_string(domain),
                                    "--log-level", "warn"}),
                                   dir + "/swarm_cost.log"));
  }
  // Discovery and start-up first, then the steady state is measured.
  sleep_s(5.0);
  double agents_cpu0 = 0;
  for (pid_t pid : agents) agents_cpu0 += cpu_seconds(pid);
  const double daemon_cpu0 = cpu_seconds(daemon);
  const auto t0 = std::chrono::steady_clock::now();
  sleep_s(seconds);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  double agents_cpu = -agents_cpu0;
  for (pid_t pid : agents) agents_cpu += cpu_seconds(pid);
  const double daemon_cpu = cpu_seconds(daemon) - daemon_cpu0;
  const long threads = proc_kib(agents.front(), "Threads:");
  const std::size_t shm = shm_files() - std::min(shm_files(), shm_before);
  std::printf("cost     %4zu agents in %4zu %-17s agents CPU %6.2f ms per agent-second  daemon CPU %5.1f %%  "
              "threads %3ld per process  /dev/shm +%zu files\n",
              n, agents.size(), swarms == 0 ? "fleet_agent" : "fleet_agent_swarm", 1e3 * agents_cpu / (n * wall),
              100.0 * daemon_cpu / wall, threads, shm);
  std::fflush(stdout);
  procs.terminate_all();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Latency and memory of the fleet service over DDS (real-time mode)"};
  std::vector<std::size_t> lat{10, 50};
  std::size_t mem = 1000;
  double seconds = 20.0;
  int domain = 120;
  int capacity = fleet::dds::kDefaultCapacity;
  std::size_t cost = 0;
  std::vector<int> cost_swarms{0, 1, 4};
  app.add_option("--latency", lat, "Agent-process counts for the latency runs (0: skip)")->delimiter(',');
  app.add_option("--memory", mem, "Agents for the memory run (0: skip)");
  app.add_option("--cost", cost, "Agents for the per-process cost runs (0: skip)");
  app.add_option("--cost-swarms", cost_swarms, "Swarm process counts for the cost runs (0: one fleet_agent each)")
      ->delimiter(',');
  app.add_option("--capacity", capacity,
                 "Fleet size (agents) the processes size their DDS limits for (default: theirs)")
      ->check(CLI::Range(1, fleet::dds::kMaxCapacity));
  app.add_option("--seconds", seconds, "Seconds per run");
  app.add_option("--domain", domain, "DDS domain id")->check(CLI::Range(0, 232));
  double hop_seconds = 0.0;
  bool hop_under_load = false, hop_echo_mode = false;
  app.add_option("--hop", hop_seconds, "Seconds of the transport round trip alone (0: skip)");
  app.add_flag("--hop-under-load", hop_under_load,
               "Also measure the round trip during each latency run (domain + 1), after 5 s");
  app.add_flag("--hop-echo", hop_echo_mode, "Internal: the echo process of --hop")->group("");
  double flood_rate = 0.0;
  app.add_option("--flood", flood_rate,
                 "Only flood the domain with made-up agents' states at this rate (samples/s) for --seconds");
  bool linger = false;
  app.add_flag("--linger", linger, "With --flood: then stay on the domain, silent, until SIGTERM or SIGINT");
  CLI11_PARSE(app, argc, argv);
  if (hop_echo_mode) return hop_echo(domain);
  if (flood_rate > 0) {
    fleet::dds::use_profile_unless_set(fleet::dds::local_host_profile());
    flood(flood_rate, seconds, domain, linger);
    return 0;
  }
  // Keep the benchmark's traffic on this host (children inherit the variable).
  const std::string profile = fleet::dds::use_profile_unless_set(fleet::dds::local_host_profile());
  std::printf("Fast DDS profile: %s\n", profile.c_str());
  const std::string bin = executable_dir();
  const std::string dir = std::filesystem::temp_directory_path().string() + "/fleet_bench_dds";
  std::filesystem::create_directories(dir);
  if (app.count("--capacity")) g_capacity_args = {"--capacity", std::to_string(capacity)};
  for (std::size_t n : lat)
    if (n > 0) latency(bin, dir, n, seconds, domain, hop_under_load);
  if (hop_seconds > 0) hop(bin, dir, hop_seconds, domain, "alone");
  if (mem > 0) memory(bin, dir, mem, seconds, domain);
  for (int k : cost_swarms)
    if (cost > 0) process_cost(bin, dir, cost, k, seconds, domain);
  std::printf("logs in %s\n", dir.c_str());
  return 0;
}
