#include "fleet/http/live_view.hpp"

#include <chrono>
#include <nlohmann/json.hpp>

namespace fleet::http {
namespace {

nlohmann::json point(const Vec2& p) { return nlohmann::json::array({p.x(), p.y()}); }
nlohmann::json maybe_point(const std::optional<Vec2>& p) { return p ? point(*p) : nlohmann::json(nullptr); }

}  // namespace

std::string agents_json(std::uint64_t tick, double time_s, const std::vector<AgentView>& agents) {
  nlohmann::json list = nlohmann::json::array();
  for (const AgentView& a : agents) {
    nlohmann::json path = nlohmann::json::array();
    for (const Vec2& w : a.path) path.push_back(point(w));
    list.push_back({{"id", a.id}, {"x", a.position.x()}, {"y", a.position.y()}, {"vx", a.velocity.x()},
                    {"vy", a.velocity.y()}, {"radius", a.radius}, {"max_speed", a.max_speed}, {"mode", a.mode},
                    {"goal", maybe_point(a.goal)}, {"pseudo_goal", maybe_point(a.pseudo_goal)},
                    {"reason", a.reason}, {"path", std::move(path)}});
  }
  // Ids and reasons come from the network: an invalid UTF-8 byte is replaced, not thrown on.
  return nlohmann::json{{"tick", tick}, {"time", time_s}, {"agents", std::move(list)}}.dump(
      -1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string diagnostics_json(const DiagnosticsView& d) {
  return nlohmann::json{{"coordinator", d.coordinator},
                        {"tick", d.tick},
                        {"period", d.period},
                        {"compute_ms", d.compute_ms},
                        {"late_ms", d.late_ms},
                        {"agents_served", d.agents_served},
                        {"stale_agents", d.stale_agents},
                        {"qp_components", d.qp_components},
                        {"qp_fast", d.qp_fast},
                        {"qp_ipopt", d.qp_ipopt},
                        {"fallbacks", d.fallbacks},
                        {"qp_deferred", d.qp_deferred},
                        {"ipopt_ms", d.ipopt_ms},
                        {"overruns", d.overruns},
                        {"on_time_ratio", d.on_time_ratio},
                        {"oldest_state_ms", d.oldest_state_ms},
                        {"violations", d.violations},
                        {"violations_active", d.violations_active},
                        {"tasks_queued", d.tasks_queued},
                        {"tasks_active", d.tasks_active},
                        {"tasks_stalled", d.tasks_stalled},
                        {"tasks_done", d.tasks_done},
                        {"refused_participants", d.refused_participants},
                        {"refused_endpoints", d.refused_endpoints},
                        {"refused_impostor_samples", d.refused_impostor_samples},
                        {"refused_web_requests", d.refused_web_requests},
                        {"lockstep", d.lockstep},
                        {"secured", d.secured}}
      .dump();
}

LiveView::Snapshot::Snapshot(std::uint64_t version, std::uint64_t tick, double time_s, std::vector<AgentView> agents,
                             DiagnosticsView d)
    : version_(version), tick_(tick), time_s_(time_s), views_(std::move(agents)), diagnostics_view_(d) {}

void LiveView::Snapshot::encode() const {
  std::call_once(encoded_, [this] {
    agents_ = version_ ? agents_json(tick_, time_s_, views_) : R"({"tick":0,"time":0,"agents":[]})";
    diagnostics_ = version_ ? diagnostics_json(diagnostics_view_) : "{}";
    event_ = "event: snapshot\ndata: {\"agents\":" + agents_ + ",\"diagnostics\":" + diagnostics_ + "}\n\n";
  });
}

const std::string& LiveView::Snapshot::agents() const {
  encode();
  return agents_;
}
const std::string& LiveView::Snapshot::diagnostics() const {
  encode();
  return diagnostics_;
}
const std::string& LiveView::Snapshot::event() const {
  encode();
  return event_;
}

LiveView::LiveView(std::string world_json, double period)
    : world_(std::move(world_json)), period_(period), latest_(std::make_shared<Snapshot>()) {}

bool LiveView::due(double now_s) const {
  std::lock_guard<std::mutex> lock(m_);
  return now_s - last_publish_ >= period_;
}

void LiveView::publish(std::uint64_t tick, double time_s, std::vector<AgentView> agents, const DiagnosticsView& d,
                       double now_s) {
  {
    std::lock_guard<std::mutex> lock(m_);
    latest_ = std::make_shared<Snapshot>(latest_->version() + 1, tick, time_s, std::move(agents), d);
    last_publish_ = now_s;
  }
  changed_.notify_all();
}

std::shared_ptr<const LiveView::Snapshot> LiveView::latest() const {
  std::lock_guard<std::mutex> lock(m_);
  return latest_;
}

std::shared_ptr<const LiveView::Snapshot> LiveView::wait_newer(std::uint64_t version, double timeout_s) const {
  std::unique_lock<std::mutex> lock(m_);
  changed_.wait_for(lock, std::chrono::duration<double>(timeout_s),
                    [&] { return closed_ || latest_->version() > version; });
  return latest_;
}

void LiveView::close() {
  {
    std::lock_guard<std::mutex> lock(m_);
    closed_ = true;
  }
  changed_.notify_all();
}

bool LiveView::closed() const {
  std::lock_guard<std::mutex> lock(m_);
  return closed_;
}

}  // namespace fleet::http
