#pragma once
// What the live web view shows, handed from the daemon's loop to the HTTP threads:
// the world once, then, a few times a second, a snapshot of the agents and of the
// last tick's diagnostics. The loop never waits on a web client: it encodes the
// snapshot and swaps it in under a short lock; event streams take it when ready.
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "fleet/geometry/vec2.hpp"

namespace fleet::http {

/// One agent as the view draws it. World frame: metres, m/s.
struct AgentView {
  std::string id;
  Vec2 position{0.0, 0.0};
  Vec2 velocity{0.0, 0.0};
  double radius = 0.0;     ///< m
  double max_speed = 0.0;  ///< m/s
  std::string mode;        ///< idle, navigating, perturbing, arrived, braking, stale, rejected
  std::optional<Vec2> goal;
  std::optional<Vec2> pseudo_goal;
  std::string reason;      ///< why it does what it does (the status topic's reason)
  std::vector<Vec2> path;  ///< the nominal waypoints it follows
};

/// The daemon's last tick, as on the diagnostics topic (docs/wire-protocol.md).
struct DiagnosticsView {
  std::string coordinator;  ///< the daemon commanding (fleet_daemon --name)
  std::uint64_t tick = 0;
  double period = 0.0;      ///< s
  double compute_ms = 0.0;
  double late_ms = 0.0;
  std::uint32_t agents_served = 0, stale_agents = 0;
  std::uint32_t qp_components = 0, qp_fast = 0, qp_ipopt = 0, fallbacks = 0;
  std::uint32_t qp_deferred = 0;  ///< components the filter's time budget left for a later tick
  double ipopt_ms = 0.0;          ///< this tick's Ipopt calls, wall-clock ms
  std::uint64_t overruns = 0;
  double on_time_ratio = 1.0;
  double oldest_state_ms = 0.0;
  std::uint64_t violations = 0;          ///< overlaps seen in received states, so far
  std::uint32_t violations_active = 0;   ///< of them, going on now
  std::uint32_t tasks_queued = 0, tasks_active = 0, tasks_stalled = 0;  ///< now
  std::uint64_t tasks_done = 0;          ///< so far
  /// Refused so far: remote participants and endpoints (DDS Security), impostor samples,
  /// web view requests.
  std::uint64_t refused_participants = 0, refused_endpoints = 0, refused_impostor_samples = 0,
                refused_web_requests = 0;
  bool lockstep = false;
  bool secured = false;  ///< the daemon runs with DDS Security (else anyone on the domain can command)
};

/// The JSON of /api/agents and /api/diagnostics (docs/operations.md, "API").
std::string agents_json(std::uint64_t tick, double time_s, const std::vector<AgentView>& agents);
std::string diagnostics_json(const DiagnosticsView& d);

class LiveView {
 public:
  /// One snapshot. Encoded as JSON on first use, by the HTTP thread that asks first
  /// (none when nobody watches): the daemon's loop only moves the views in.
  class Snapshot {
   public:
    Snapshot() = default;
    Snapshot(std::uint64_t version, std::uint64_t tick, double time_s, std::vector<AgentView> agents,
             DiagnosticsView d);
    std::uint64_t version() const { return version_; }  ///< 0: nothing published yet
    const std::string& agents() const;       ///< agents_json
    const std::string& diagnostics() const;  ///< diagnostics_json
    const std::string& event() const;        ///< both, as one server-sent event

   private:
    void encode() const;
    std::uint64_t version_ = 0, tick_ = 0;
    double time_s_ = 0.0;
    std::vector<AgentView> views_;
    DiagnosticsView diagnostics_view_;
    mutable std::once_flag encoded_;
    mutable std::string agents_, diagnostics_, event_;
  };

  /// `world_json`: fleet/report/world_json.hpp. `period`: s between snapshots.
  explicit LiveView(std::string world_json, double period = 0.2);

  const std::string& world() const { return world_; }
  /// Daemon loop: whether a snapshot is wanted at wall-clock time `now_s`.
  bool due(double now_s) const;
  void publish(std::uint64_t tick, double time_s, std::vector<AgentView> agents, const DiagnosticsView& d,
               double now_s);
  std::shared_ptr<const Snapshot> latest() const;
  /// Blocks until a snapshot newer than `version`, the timeout, or close().
  std::shared_ptr<const Snapshot> wait_newer(std::uint64_t version, double timeout_s) const;
  /// Ends every wait (the server is stopping).
  void close();
  bool closed() const;

 private:
  const std::string world_;
  const double period_;
  mutable std::mutex m_;
  mutable std::condition_variable changed_;
  std::shared_ptr<const Snapshot> latest_;
  double last_publish_ = -1e300;
  bool closed_ = false;
};

}  // namespace fleet::http
