#pragma once
// The state-to-command latencies a real-time agent process records, and the file
// they go to (`--latency-out`): one line per answered state, "latency state_wait",
// both in seconds. latency runs from publishing the state to receiving the first
// command that answers it; state_wait is how long before its tick was due (T_k)
// the state reached the coordinator (the command's `state_wait`, what the agents'
// phase locks aim at; a tick may start before T_k once every state is in).
#include <string>
#include <vector>

namespace fleet {

struct LatencySample {
  double latency = 0.0;     ///< s, state published -> answering command received
  double state_wait = 0.0;  ///< s, arrival at the coordinator -> T_k of the answering tick
};

/// Writes the samples (overwriting `path`); false when the file cannot be written.
bool write_latency_log(const std::string& path, const std::vector<LatencySample>& samples);

/// Appends the samples of `path` to `out`. Lines holding one number (the format
/// before state_wait was recorded) give state_wait = 0; a malformed line ends the read.
void read_latency_log(const std::string& path, std::vector<LatencySample>& out);

}  // namespace fleet
