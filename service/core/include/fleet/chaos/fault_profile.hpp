#pragma once
// What can go wrong in a real-time fleet, as distributions a seed draws from: the
// network between the daemon and each agent process (loss, bursts, delay, jitter,
// duplicates), the daemon's CPU (late wake-ups, slow ticks, stalls), the agent
// processes (wake-up jitter, stalls, clock phase and drift) and crashes of either.
// fleet_chaos (chaos_run.hpp) runs the real coordinator and agent code against it in
// virtual time. Seconds, probabilities in [0, 1], rates per second.
#include <string>
#include <vector>

namespace fleet {

/// Packet loss: independent loss, plus bursts (a two-state Gilbert-Elliott chain in
/// continuous time: the bad state starts at `burst_rate` per second and lasts an
/// exponential time of mean `burst_mean`, at most `burst_max`; in it `burst_loss` of
/// the packets are lost).
struct LossModel {
  double loss = 0.0;
  double burst_rate = 0.0;
  double burst_mean = 0.2;
  double burst_max = 2.0;
  double burst_loss = 1.0;
};

/// One-way delay: base + Exp(jitter_mean), and with probability `tail` another
/// Exp(tail_mean); at most `max`. Independent per packet, so packets reorder.
struct DelayModel {
  double base = 0.0003;
  double jitter_mean = 0.0002;
  double tail = 0.0;
  double tail_mean = 0.0;
  double max = 0.2;
};

struct ChannelModel {
  LossModel loss;
  DelayModel delay;
  double duplicate = 0.0;  ///< probability a packet arrives twice (DDS drops the copy unless the first was lost)
};

/// A process's CPU: how late it wakes up, and stalls (stopped, as by SIGSTOP or a
/// hypervisor), which start at `stall_rate` per second and last a Pareto time of
/// scale `stall_min` and shape `stall_shape`, at most `stall_max`.
struct CpuModel {
  double wake_jitter_mean = 0.0002;  ///< exponential lateness of every wake-up
  double late_prob = 0.0;            ///< probability a wake-up is late by a further Exp(late_mean)
  double late_mean = 0.0;
  double stall_rate = 0.0;
  double stall_min = 0.05;
  double stall_shape = 1.5;
  double stall_max = 1.0;
};

/// The daemon's tick computation: base + per_agent * agents, and with probability
/// `slow_prob` a further Pareto time (scale slow_min, shape slow_shape, at most slow_max).
struct ComputeModel {
  double base = 0.0004;
  double per_agent = 0.00002;
  double slow_prob = 0.0;
  double slow_min = 0.01;
  double slow_shape = 1.5;
  double slow_max = 1.0;
  /// Replayed per-tick figures (compute s, late s), cycled, instead of the model: the
  /// fleet/diagnostics of a real run (fleet_chaos --replay-diagnostics).
  std::vector<std::pair<double, double>> replay;
};

struct CrashModel {
  double daemon_rate = 0.0;        ///< daemon crashes per second
  double daemon_restart = 2.0;     ///< s until a new daemon starts (< 0: none ever does)
  double agent_rate = 0.0;         ///< crashes per agent process per second
  double agent_restart = 1.0;      ///< s until its process starts again
  /// s at which the daemon crashes besides (each followed by a restart as above): a
  /// crash that a test replays at a time it chooses.
  std::vector<double> daemon_crash_at;
};

struct FaultProfile {
  std::string name = "none";
  ChannelModel uplink;    ///< agent -> daemon (states)
  ChannelModel downlink;  ///< daemon -> agent (commands)
  CpuModel daemon_cpu;
  ComputeModel compute;
  CpuModel agent_cpu;
  double clock_drift_ppm = 0.0;  ///< each agent clock's rate error is uniform in +-this
  CrashModel crashes;
  /// Partitions: every packet of both directions lost from `at` for `length` s.
  std::vector<std::pair<double, double>> partitions;
  /// Within the envelope the safety claim covers (docs/math.md): loss up to 50 %
  /// (bursts up to 2 s), delay up to 200 ms, stalls up to 1 s. Beyond it (longer
  /// partitions, a dead daemon) the claim is that agents brake to rest.
  bool within_envelope = true;
};

/// The named fault levels of fleet_chaos's table, mildest first.
std::vector<std::string> fault_level_names();
/// The profile of a named level; throws std::invalid_argument naming the known ones.
FaultProfile fault_level(const std::string& name);

}  // namespace fleet
