#include "fleet/http/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace fleet::http {

Histogram::Histogram(std::vector<double> bounds) : bounds_(std::move(bounds)), cumulative_(bounds_.size() + 1, 0) {}

void Histogram::observe(double value) {
  if (!std::isfinite(value)) return;
  const auto first = std::lower_bound(bounds_.begin(), bounds_.end(), value) - bounds_.begin();
  for (auto i = static_cast<std::size_t>(first); i < cumulative_.size(); ++i) ++cumulative_[i];
  sum_ += value;
}

namespace {

/// A label value: backslash, double quote and line feed escaped (the format's rule).
std::string quoted(const std::string& v) {
  std::string out = "\"";
  for (const char c : v) {
    if (c == '\\' || c == '"') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out + "\"";
}

std::string number(double v) {
  if (std::isinf(v)) return v > 0 ? "+Inf" : "-Inf";
  if (std::isnan(v)) return "NaN";
  std::ostringstream os;
  os << std::setprecision(10) << v;
  return os.str();
}

class Text {
 public:
  void head(const char* name, const char* type, const char* help) {
    os_ << "# HELP " << name << ' ' << help << "\n# TYPE " << name << ' ' << type << '\n';
  }
  template <typename T>
  void metric(const char* name, const char* type, const char* help, T value) {
    head(name, type, help);
    os_ << name << ' ' << value << '\n';
  }
  void metric(const char* name, const char* type, const char* help, double value) {
    head(name, type, help);
    os_ << name << ' ' << number(value) << '\n';
  }
  void histogram(const char* name, const char* help, const Histogram& h) {
    head(name, "histogram", help);
    for (std::size_t i = 0; i < h.bounds().size(); ++i)
      os_ << name << "_bucket{le=" << quoted(number(h.bounds()[i])) << "} " << h.cumulative()[i] << '\n';
    os_ << name << "_bucket{le=\"+Inf\"} " << h.count() << '\n';
    os_ << name << "_sum " << number(h.sum()) << '\n' << name << "_count " << h.count() << '\n';
  }
  std::ostringstream& raw() { return os_; }
  std::string str() const { return os_.str(); }

 private:
  std::ostringstream os_;
};

}  // namespace

std::string prometheus_text(const DaemonMetrics& m) {
  Text t;
  t.head("fleet_daemon_info", "gauge", "This daemon: its name, role, world, DDS domain, timing mode, security and journal.");
  t.raw() << "fleet_daemon_info{daemon=" << quoted(m.name) << ",role=" << quoted(m.role) << ",world=" << quoted(m.world)
          << ",domain=" << quoted(std::to_string(m.domain)) << ",mode=" << quoted(m.lockstep ? "lockstep" : "real-time")
          << ",secured=" << quoted(m.secured ? "true" : "false") << ",journal=" << quoted(m.journal ? "true" : "false")
          << "} 1\n";
  t.metric("fleet_commanding", "gauge", "1 while this daemon commands the fleet, 0 while it stands by (--role).",
           m.commanding ? 1 : 0);
  t.metric("fleet_term", "gauge", "The term this daemon commands or stands by in (a takeover starts the next).",
           m.term);
  t.metric("fleet_ticks_total", "counter", "Control ticks run.", m.ticks);
  t.metric("fleet_overruns_total", "counter", "Ticks that overran their period, and periods skipped.", m.overruns);
  t.metric("fleet_on_time_ratio", "gauge", "1 - overruns / (ticks + skipped periods) so far (1 in lockstep).",
           m.on_time_ratio);
  t.metric("fleet_agents_served", "gauge", "Agents commanded in the last tick.", m.agents_served);
  t.metric("fleet_agents_stale", "gauge", "Agents stale in the last tick (no recent state: kept as obstacles).",
           m.agents_stale);
  t.head("fleet_qp_components_total", "counter", "Safety-filter QP components solved, by path.");
  t.raw() << "fleet_qp_components_total{path=\"fast\"} " << m.qp_fast << '\n'
          << "fleet_qp_components_total{path=\"ipopt\"} " << m.qp_ipopt << '\n';
  t.metric("fleet_ipopt_calls_total", "counter", "Calls to Ipopt (one may solve several components).", m.ipopt_calls);
  t.metric("fleet_qp_deferred_total", "counter",
           "Safety-filter components the time budget left unsolved (their agents kept their plans).", m.qp_deferred);
  t.metric("fleet_agents_deferred_total", "counter", "Agent-ticks in those components.", m.agents_deferred);
  t.metric("fleet_braking_fallbacks_total", "counter", "Agent-ticks commanded the braking fallback.", m.fallbacks);
  t.metric("fleet_refused_samples_total", "counter", "Samples of agent ids without a slot, filtered out.",
           m.refused_samples);
  t.metric("fleet_refused_participants_total", "counter",
           "Remote DDS participants refused: failed authentication, or permissions that did not validate.",
           m.refused_participants);
  t.metric("fleet_refused_endpoints_total", "counter",
           "Remote DDS readers and writers refused: not granted by their permissions.", m.refused_endpoints);
  t.metric("fleet_refused_impostor_samples_total", "counter",
           "Samples for an agent from a writer outside that agent's partition, refused.", m.refused_impostor_samples);
  t.metric("fleet_goal_journal_writes_total", "counter", "Accepted goals recorded in the goal journal.",
           m.journal_writes);
  t.metric("fleet_safety_violations_total", "counter", "Overlaps (agent-agent, agent-wall) seen in received states.",
           m.safety_violations);
  t.metric("fleet_safety_violations_active", "gauge", "Of them, going on in the last tick.", m.violations_active);
  t.histogram("fleet_tick_compute_seconds", "Seconds a tick's computation took.", m.compute_seconds);
  t.histogram("fleet_tick_late_seconds", "Seconds a tick started after its due time.", m.late_seconds);
  return t.str();
}

std::string MetricsBoard::text() const {
  DaemonMetrics copy;
  {
    std::lock_guard<std::mutex> lock(m_);
    copy = metrics_;
  }
  return prometheus_text(copy);
}

}  // namespace fleet::http
