#include "fleet_view.hpp"

#include <chrono>
#include <thread>

namespace fleet::ctl {

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

/// The daemon resends an unchanged status once a second (with a new tick): not news.
bool same_news(const msg::AgentStatus& a, const msg::AgentStatus& b) {
  return a.mode() == b.mode() && a.reason() == b.reason() && a.goal() == b.goal() &&
         a.has_pseudo_goal() == b.has_pseudo_goal() && (!a.has_pseudo_goal() || a.pseudo_goal() == b.pseudo_goal());
}

/// The daemon's stored (transient-local) statuses follow the match as one burst; Fast
/// DDS 2.9 cannot say when it is in (wait_for_historical_data is unsupported), so
/// gathering goes on this long after the first status.
constexpr double kSettleAfterFirst = 0.15;
}  // namespace

FleetView::FleetView(const CtlOptions& o, const std::atomic<bool>& stop)
    : stop_(stop), participant_(o.domain, "fleet_ctl", o.capacity, [&] {
        dds::Security s = o.security;
        s.role = dds::Role::Operator;
        return s;
      }()) {
  // A tool shows the newest state of each agent: best effort, so it never holds up
  // (or asks for repairs from) the agents' writers.
  participant_.set_stream_delivery(dds::StreamDelivery::NewestWins);
  world_ = participant_.world_reader();
  statuses_ = participant_.status_reader();
  states_ = participant_.state_reader();
  diagnostics_reader_ = participant_.diagnostics_reader();
}

bool FleetView::wait_for_daemon(double timeout_s) {
  const Clock::time_point start = Clock::now();
  while (!daemon_present()) {
    if (stopped() || since(start) >= timeout_s) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));  // no match event to wait on
  }
  return true;
}

std::vector<std::string> FleetView::take_statuses() {
  std::vector<std::string> changed;
  msg::AgentStatus st;
  while (statuses_.take(st)) {
    AgentRow& row = agents_[st.agent_id()];
    if (!row.status || !same_news(*row.status, st)) changed.push_back(st.agent_id());
    row.status = st;
  }
  return changed;
}

void FleetView::take_states() {
  msg::AgentState s;
  while (states_.take(s)) {
    // Only the ids the daemon reports on: a stray writer's ids would be noise.
    auto it = agents_.find(s.agent_id());
    if (it != agents_.end()) it->second.state = s;
  }
}

bool FleetView::take_diagnostics() {
  msg::TickDiagnostics d;
  bool any = false;
  while (diagnostics_reader_.take(d)) {
    if (d.commanding()) {
      standbys_.erase(d.coordinator());
    } else {
      standbys_.insert(d.coordinator());
      // A standby's count only until a commander is heard.
      if (diagnostics_ && diagnostics_->commanding() && diagnostics_->coordinator() != d.coordinator()) continue;
    }
    diagnostics_ = d;
    any = true;
  }
  return any;
}

void FleetView::wait(double timeout_s) {
  if (!stopped()) statuses_.wait(timeout_s);
}

bool is_rejected_id(const AgentRow& row) {
  return row.status && row.status->mode() == msg::MODE_REJECTED && !row.state;
}

bool FleetView::complete() const {
  for (const auto& [id, row] : agents_)
    if (!row.state && !is_rejected_id(row)) return false;
  return true;
}

void FleetView::gather(double max_s) {
  const Clock::time_point start = Clock::now();
  std::optional<Clock::time_point> first;  // when the first status came
  while (!stopped() && since(start) < max_s) {
    take_statuses();
    take_states();
    take_diagnostics();
    if (!first && !agents_.empty()) first = Clock::now();
    if (first && since(*first) >= kSettleAfterFirst && complete()) return;
    // States arrive on another reader, so the wait is short rather than exact.
    statuses_.wait(0.01);
  }
}

std::optional<msg::World> FleetView::world(double timeout_s) {
  const Clock::time_point start = Clock::now();
  msg::World w;
  while (!stopped()) {
    if (world_.take(w)) return w;
    const double left = timeout_s - since(start);
    if (left <= 0.0) break;
    world_.wait(std::min(left, 0.1));
  }
  return std::nullopt;
}

}  // namespace fleet::ctl
