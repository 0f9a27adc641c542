#pragma once
// The daemon's figures for Prometheus: GET /metrics on the web view's server, in
// Prometheus's text exposition format (version 0.0.4). The daemon's loop updates a
// MetricsBoard once a tick under a short lock; a scrape copies it and encodes.
// docs/operations.md, "Metrics".
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

namespace fleet::http {

/// Cumulative buckets of observations, as Prometheus histograms count them.
class Histogram {
 public:
  /// `bounds`: the buckets' upper bounds, ascending (+Inf is implied).
  explicit Histogram(std::vector<double> bounds);
  void observe(double value);
  const std::vector<double>& bounds() const { return bounds_; }
  /// Observations <= bounds()[i]; one more entry at the end: all of them (+Inf).
  const std::vector<std::uint64_t>& cumulative() const { return cumulative_; }
  double sum() const { return sum_; }
  std::uint64_t count() const { return cumulative_.back(); }

 private:
  std::vector<double> bounds_;
  std::vector<std::uint64_t> cumulative_;
  double sum_ = 0.0;
};

/// What a scrape shows: who the daemon is, and its totals so far.
struct DaemonMetrics {
  // Who (fleet_daemon_info's labels).
  std::string name;              ///< fleet_daemon --name
  std::string role = "primary";  ///< "primary" while it commands the fleet, "standby" otherwise (--role)
  std::string world;
  int domain = 0;
  bool lockstep = false;
  bool secured = false;
  bool journal = false;  ///< --journal: accepted goals survive the daemon
  bool commanding = true;     ///< failover: it commands now (fleet_commanding)
  std::uint32_t term = 1;     ///< failover: its term (fleet_term)
  // Totals and the newest tick.
  std::uint64_t ticks = 0;
  std::uint64_t overruns = 0;     ///< ticks over their period, and periods skipped
  double on_time_ratio = 1.0;
  std::uint32_t agents_served = 0, agents_stale = 0;
  std::uint64_t qp_fast = 0, qp_ipopt = 0, ipopt_calls = 0, fallbacks = 0;
  /// Real time: components the filter's time budget left for a later tick, and the
  /// agent-ticks in them (no plan those ticks).
  std::uint64_t qp_deferred = 0, agents_deferred = 0;
  std::uint64_t refused_samples = 0;   ///< samples of ids without a slot, filtered out
  /// DDS Security: remote participants refused (authentication or permissions) and
  /// remote endpoints refused; samples from writers outside the agent's partition.
  std::uint64_t refused_participants = 0, refused_endpoints = 0, refused_impostor_samples = 0;
  std::uint64_t journal_writes = 0;    ///< accepted goals recorded
  std::uint64_t safety_violations = 0; ///< overlaps seen in received states
  std::uint32_t violations_active = 0;
  /// Seconds per tick: the controller's compute, and how late the tick started.
  Histogram compute_seconds = Histogram(tick_buckets());
  Histogram late_seconds = Histogram(tick_buckets());

  /// 0.5 ms to 1 s: a 50 ms period's fast path, its Ipopt calls, and missed periods.
  static std::vector<double> tick_buckets() { return {0.0005, 0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.25, 0.5, 1.0}; }
};

/// The text Prometheus scrapes.
std::string prometheus_text(const DaemonMetrics& m);

class MetricsBoard {
 public:
  /// The daemon's loop: changes the figures under the board's lock.
  template <typename Change>
  void update(Change&& change) {
    std::lock_guard<std::mutex> lock(m_);
    change(metrics_);
  }
  /// An HTTP thread: the text of the figures now.
  std::string text() const;

 private:
  mutable std::mutex m_;
  DaemonMetrics metrics_;
};

}  // namespace fleet::http
