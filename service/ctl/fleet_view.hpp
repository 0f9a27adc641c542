#pragma once
// What an operator's tool sees of a fleet over DDS: whether a daemon is there, its
// map, and the latest state and status of each agent and the latest tick diagnostics,
// keyed by agent id. Readers only; a command that writes (goal) uses participant().
#include <atomic>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "fleet/dds/fleet_participant.hpp"

namespace fleet::ctl {

struct CtlOptions {
  int domain = 0;
  int capacity = dds::kDefaultCapacity;
  dds::Security security;  ///< role Operator; off unless security.dir is set
  double wait = 5.0;       ///< s to wait for the daemon
};

/// One agent: what the daemon says of it (status) and what it says of itself (state).
struct AgentRow {
  std::optional<msg::AgentStatus> status;
  std::optional<msg::AgentState> state;
};

class FleetView {
 public:
  /// `stop` (set by a signal handler) ends every wait early.
  FleetView(const CtlOptions& o, const std::atomic<bool>& stop);

  /// Waits until the daemon's World writer has matched (a daemon is on the domain).
  bool wait_for_daemon(double timeout_s);
  bool daemon_present() const { return world_.matched() > 0; }
  bool statuses_matched() const { return statuses_.matched() > 0; }

  /// Takes the statuses that arrived; returns the ids whose status says something new
  /// (mode, goal, pseudo-goal or reason; not the daemon's periodic repeat).
  std::vector<std::string> take_statuses();
  void take_states();
  /// Takes the diagnostics that arrived; true when there was one.
  bool take_diagnostics();
  /// Blocks until a status may have arrived, the timeout passes or `stop` is set.
  void wait(double timeout_s);
  /// Collects statuses and states until every agent has both (and a moment has passed
  /// since the first status, for the rest of the daemon's stored ones), or `max_s` passes.
  void gather(double max_s);
  /// The map (a transient-local sample), waiting up to `timeout_s` for it.
  std::optional<msg::World> world(double timeout_s);

  const std::map<std::string, AgentRow>& agents() const { return agents_; }
  /// The commanding daemon's newest diagnostics (a standby's only while none commands).
  const std::optional<msg::TickDiagnostics>& diagnostics() const { return diagnostics_; }
  /// Daemons heard standing by (--role standby, or a replaced primary), by name.
  const std::set<std::string>& standbys() const { return standbys_; }
  dds::FleetParticipant& participant() { return participant_; }
  bool stopped() const { return stop_.load(); }

 private:
  bool complete() const;

  const std::atomic<bool>& stop_;
  dds::FleetParticipant participant_;
  dds::Reader<msg::World> world_;
  dds::Reader<msg::AgentStatus> statuses_;
  dds::Reader<msg::AgentState> states_;
  dds::Reader<msg::TickDiagnostics> diagnostics_reader_;
  std::map<std::string, AgentRow> agents_;
  std::optional<msg::TickDiagnostics> diagnostics_;
  std::set<std::string> standbys_;
};

/// Whether a status is a rejection of an id the daemon does not serve (no agent).
bool is_rejected_id(const AgentRow& row);

}  // namespace fleet::ctl
