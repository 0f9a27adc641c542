// fleet_bench_dds: the service over DDS on this machine, real-time mode.
//  * latency: N fleet_agent processes on a generated open field; each records the
//    time from publishing a state to receiving the command computed from it;
//    prints the median and p99 over all agents' samples;
//  * memory: the daemon's resident set (VmRSS, VmHWM) with M agents simulated by
//    four fleet_agent_swarm processes, after `--seconds` of running.
//   fleet_bench_dds [--latency 10,50] [--memory 1000] [--seconds 20] [--domain 120]
#include <csignal>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "fleet/dds/profiles.hpp"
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

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5))];
}

long proc_kib(pid_t pid, const std::string& key) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(key, 0) == 0) return std::stol(line.substr(key.size()));
  return -1;
}

void sleep_s(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

void latency(const std::string& bin, const std::string& dir, std::size_t n, double seconds, int domain) {
  const Scenario s = field(n);
  const std::string file = dir + "/field_" + std::to_string(n) + ".yaml";
  std::ofstream(file) << scenario_to_yaml(s);
  ProcessGroup procs;
  procs.spawn({bin + "/fleet_daemon", file, "--domain", std::to_string(domain), "--log-level", "warn"},
              dir + "/daemon_" + std::to_string(n) + ".log");
  std::vector<std::string> outs;
  std::vector<pid_t> agents;
  for (std::size_t i = 0; i < n; ++i) {
    const AgentSpec& a = s.agents[i];
    outs.push_back(dir + "/latency_" + std::to_string(n) + "_" + a.id + ".txt");
    std::filesystem::remove(outs.back());
    agents.push_back(procs.spawn({bin + "/fleet_agent", "--id", a.id, "--start", num(a.start.x()), num(a.start.y()),
                                  "--domain", std::to_string(domain), "--latency-out", outs.back(),
                                  "--log-level", "warn"},
                                 dir + "/agents_" + std::to_string(n) + ".log"));
  }
  sleep_s(seconds);
  for (pid_t pid : agents) procs.signal(pid, SIGTERM);
  for (pid_t pid : agents) procs.wait(pid, 10.0);
  procs.terminate_all();
  std::vector<double> all;
  for (const std::string& f : outs) {
    std::ifstream in(f);
    for (double v; in >> v;) all.push_back(1e3 * v);
  }
  std::printf("latency  %4zu agent processes  %7zu samples  median %7.2f ms  p99 %7.2f ms\n", n, all.size(),
              percentile(all, 0.5), percentile(all, 0.99));
  std::fflush(stdout);
}

void memory(const std::string& bin, const std::string& dir, std::size_t n, double seconds, int domain) {
  const Scenario s = field(n);
  const std::string file = dir + "/field_" + std::to_string(n) + ".yaml";
  std::ofstream(file) << scenario_to_yaml(s);
  ProcessGroup procs;
  const pid_t daemon = procs.spawn({bin + "/fleet_daemon", file, "--domain", std::to_string(domain), "--log-level", "warn"},
                                   dir + "/daemon_mem.log");
  const long idle = proc_kib(daemon, "VmRSS:");
  const std::size_t per = (n + 3) / 4;
  for (std::size_t from = 0; from < n; from += per)
    procs.spawn({bin + "/fleet_agent_swarm", file, "--from", std::to_string(from), "--to",
                 std::to_string(std::min(n, from + per)), "--domain", std::to_string(domain)},
                dir + "/swarm.log");
  sleep_s(seconds);
  std::printf("memory   %4zu agents in 4 swarm processes  daemon VmRSS %ld MiB  VmHWM %ld MiB  (at start %ld MiB)\n", n,
              proc_kib(daemon, "VmRSS:") / 1024, proc_kib(daemon, "VmHWM:") / 1024, idle / 1024);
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
  app.add_option("--latency", lat, "Agent-process counts for the latency runs")->delimiter(',');
  app.add_option("--memory", mem, "Agents for the memory run (0: skip)");
  app.add_option("--seconds", seconds, "Seconds per run");
  app.add_option("--domain", domain, "DDS domain id")->check(CLI::Range(0, 232));
  CLI11_PARSE(app, argc, argv);
  // Keep the benchmark's traffic on this host (children inherit the variable).
  const std::string profile = fleet::dds::use_profile_unless_set(fleet::dds::local_host_profile());
  std::printf("Fast DDS profile: %s\n", profile.c_str());
  const std::string bin = executable_dir();
  const std::string dir = std::filesystem::temp_directory_path().string() + "/fleet_bench_dds";
  std::filesystem::create_directories(dir);
  for (std::size_t n : lat) latency(bin, dir, n, seconds, domain);
  if (mem > 0) memory(bin, dir, mem, seconds, domain);
  std::printf("logs in %s\n", dir.c_str());
  return 0;
}
