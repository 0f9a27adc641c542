#include "fleet/chaos/fault_profile.hpp"

#include <stdexcept>

namespace fleet {

namespace {

FaultProfile with_loss(const std::string& name, double p) {
  FaultProfile f;
  f.name = name;
  f.uplink.loss.loss = f.downlink.loss.loss = p;
  return f;
}

FaultProfile bursts() {
  FaultProfile f;
  f.name = "bursts";
  for (ChannelModel* c : {&f.uplink, &f.downlink}) {
    c->loss.loss = 0.05;
    c->loss.burst_rate = 0.2;
    c->loss.burst_mean = 0.5;
    c->loss.burst_max = 2.0;
    c->loss.burst_loss = 1.0;
    c->duplicate = 0.01;
  }
  return f;
}

FaultProfile delay() {
  FaultProfile f;
  f.name = "delay";
  for (ChannelModel* c : {&f.uplink, &f.downlink}) {
    c->delay.base = 0.01;
    c->delay.jitter_mean = 0.02;
    c->delay.tail = 0.05;
    c->delay.tail_mean = 0.08;
    c->delay.max = 0.2;
    c->duplicate = 0.01;
  }
  return f;
}

FaultProfile daemon_load() {
  FaultProfile f;
  f.name = "daemon_load";
  f.daemon_cpu.wake_jitter_mean = 0.0005;
  f.daemon_cpu.late_prob = 0.1;
  f.daemon_cpu.late_mean = 0.02;
  f.daemon_cpu.stall_rate = 0.05;
  f.daemon_cpu.stall_min = 0.1;
  f.daemon_cpu.stall_max = 1.0;
  f.compute.slow_prob = 0.05;
  f.compute.slow_min = 0.01;
  f.compute.slow_max = 1.0;
  return f;
}

FaultProfile agent_load() {
  FaultProfile f;
  f.name = "agent_load";
  f.agent_cpu.wake_jitter_mean = 0.0005;
  f.agent_cpu.late_prob = 0.1;
  f.agent_cpu.late_mean = 0.02;
  f.agent_cpu.stall_rate = 0.05;
  f.agent_cpu.stall_min = 0.1;
  f.agent_cpu.stall_max = 1.0;
  f.clock_drift_ppm = 500.0;
  return f;
}

/// Everything at once, at the envelope's edge.
FaultProfile envelope() {
  FaultProfile f = daemon_load();
  const FaultProfile a = agent_load();
  f.name = "envelope";
  f.agent_cpu = a.agent_cpu;
  f.clock_drift_ppm = a.clock_drift_ppm;
  for (ChannelModel* c : {&f.uplink, &f.downlink}) {
    c->loss.loss = 0.3;
    c->loss.burst_rate = 0.1;
    c->loss.burst_mean = 0.5;
    c->loss.burst_max = 2.0;
    c->delay.base = 0.002;
    c->delay.jitter_mean = 0.01;
    c->delay.tail = 0.05;
    c->delay.tail_mean = 0.08;
    c->delay.max = 0.2;
    c->duplicate = 0.01;
  }
  return f;
}

/// Past the envelope: long partitions, and daemons and agent processes that crash.
FaultProfile beyond() {
  FaultProfile f = with_loss("beyond", 0.1);
  f.partitions = {{8.0, 5.0}, {25.0, 8.0}};
  f.crashes.daemon_rate = 0.02;
  f.crashes.daemon_restart = 3.0;
  f.crashes.agent_rate = 0.01;
  f.crashes.agent_restart = 2.0;
  f.within_envelope = false;
  return f;
}

/// The daemon dies once, early, and nobody restarts it: every robot must end at rest.
FaultProfile daemon_dies() {
  FaultProfile f = with_loss("daemon_dies", 0.1);
  f.crashes.daemon_rate = 0.2;
  f.crashes.daemon_restart = -1.0;
  f.within_envelope = false;
  return f;
}

}  // namespace

std::vector<std::string> fault_level_names() {
  return {"none",       "loss10",     "loss30",   "loss50", "bursts",     "delay",
          "daemon_load", "agent_load", "envelope", "beyond", "daemon_dies"};
}

FaultProfile fault_level(const std::string& name) {
  if (name == "none") return FaultProfile{};
  if (name == "loss10") return with_loss(name, 0.1);
  if (name == "loss30") return with_loss(name, 0.3);
  if (name == "loss50") return with_loss(name, 0.5);
  if (name == "bursts") return bursts();
  if (name == "delay") return delay();
  if (name == "daemon_load") return daemon_load();
  if (name == "agent_load") return agent_load();
  if (name == "envelope") return envelope();
  if (name == "beyond") return beyond();
  if (name == "daemon_dies") return daemon_dies();
  std::string known;
  for (const std::string& n : fault_level_names()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown fault level '" + name + "' (known: " + known + ")");
}

}  // namespace fleet
