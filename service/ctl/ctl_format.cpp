#include "ctl_format.hpp"

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <vector>

namespace fleet::ctl {

namespace {
/// Insertion-ordered, so each object's fields come out in the order they are set.
using Json = nlohmann::ordered_json;

/// One line of JSON; text from the network that is not UTF-8 is replaced, never thrown on.
std::string dump(const Json& j) { return j.dump(-1, ' ', false, Json::error_handler_t::replace); }

/// [x, y]; a coordinate that is not finite comes out as null.
Json point(const msg::Vector2& p) { return Json::array({p.x(), p.y()}); }
/// The goal of a status; null for a rejection (its goal is a placeholder).
Json goal_of(const msg::AgentStatus& s) { return s.mode() != msg::MODE_REJECTED ? point(s.goal()) : Json(); }
Json pseudo_goal_of(const msg::AgentStatus& s) { return s.has_pseudo_goal() ? point(s.pseudo_goal()) : Json(); }
}  // namespace

std::string text_point(const msg::Vector2& p, int decimals) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.*f, %.*f)", decimals, p.x(), decimals, p.y());
  return buf;
}

namespace {
bool shown(const AgentRow& row, bool all) { return row.status && (all || !is_rejected_id(row)); }

/// Columns padded to their widest cell; the last one is not padded.
std::string aligned(const std::vector<std::vector<std::string>>& rows) {
  std::vector<std::size_t> width;
  for (const auto& r : rows)
    for (std::size_t c = 0; c < r.size(); ++c) {
      if (width.size() <= c) width.push_back(0);
      width[c] = std::max(width[c], r[c].size());
    }
  std::string out;
  for (const auto& r : rows) {
    for (std::size_t c = 0; c < r.size(); ++c) {
      out += r[c];
      if (c + 1 < r.size()) out += std::string(width[c] - r[c].size() + 2, ' ');
    }
    out += '\n';
  }
  return out;
}
}  // namespace

std::string agents_table(const std::map<std::string, AgentRow>& agents, bool all) {
  std::vector<std::vector<std::string>> rows{{"ID", "MODE", "POSITION", "GOAL", "REASON"}};
  for (const auto& [id, row] : agents) {
    if (!shown(row, all)) continue;
    const msg::AgentStatus& s = *row.status;
    const bool goal = s.mode() != msg::MODE_REJECTED;  // a rejection's goal is a placeholder
    rows.push_back({id, mode_name(s.mode()), row.state ? text_point(row.state->position()) : "-",
                    goal ? text_point(s.goal()) : "-", s.reason().empty() ? "-" : s.reason()});
  }
  if (rows.size() == 1) return "no agents\n";
  return aligned(rows);
}

namespace {
Json agent_json(const std::string& id, const AgentRow& row) {
  const msg::AgentStatus& s = *row.status;
  Json o = {{"id", id}, {"mode", mode_name(s.mode())}};
  o["position"] = row.state ? point(row.state->position()) : Json();
  o["velocity"] = row.state ? point(row.state->velocity()) : Json();
  o["goal"] = goal_of(s);
  o["pseudo_goal"] = pseudo_goal_of(s);
  o["tick"] = s.tick();
  o["reason"] = s.reason();
  return o;
}
}  // namespace

std::string agents_json(const std::map<std::string, AgentRow>& agents, bool all) {
  Json out = Json::array();
  for (const auto& [id, row] : agents)
    if (shown(row, all)) out.push_back(agent_json(id, row));
  return dump(out);
}

std::string status_json(const msg::AgentStatus& s) {
  Json o = {{"type", "status"}, {"id", s.agent_id()}, {"mode", mode_name(s.mode())}, {"tick", s.tick()}};
  o["goal"] = goal_of(s);
  o["pseudo_goal"] = pseudo_goal_of(s);
  o["reason"] = s.reason();
  return dump(o);
}

std::string diagnostics_json(const msg::TickDiagnostics& d) {
  Json o = {{"type", "diagnostics"}, {"coordinator", d.coordinator()}, {"tick", d.tick()}};
  o["commanding"] = d.commanding();
  o["term"] = d.term();
  o["period"] = d.period();
  o["compute_ms"] = d.compute_ms();
  o["late_ms"] = d.late_ms();
  o["agents_served"] = d.agents_served();
  o["stale_agents"] = d.stale_agents();
  o["fallbacks"] = d.fallbacks();
  o["qp_components"] = d.qp_components();
  o["qp_fast"] = d.qp_fast();
  o["qp_ipopt"] = d.qp_ipopt();
  o["ipopt_ms"] = d.ipopt_ms();
  o["qp_deferred"] = d.qp_deferred();
  o["agents_deferred"] = d.agents_deferred();
  o["ticks"] = d.ticks();
  o["overruns"] = d.overruns();
  o["on_time_ratio"] = d.on_time_ratio();
  o["oldest_state_ms"] = d.oldest_state_ms();
  o["max_margin_m"] = d.max_margin_m();
  o["violations"] = d.violations();
  o["violations_active"] = d.violations_active();
  o["tasks_queued"] = d.tasks_queued();
  o["tasks_active"] = d.tasks_active();
  o["tasks_stalled"] = d.tasks_stalled();
  o["tasks_done"] = d.tasks_done();
  o["refused_participants"] = d.refused_participants();
  o["refused_endpoints"] = d.refused_endpoints();
  o["refused_impostor_samples"] = d.refused_impostor_samples();
  o["refused_web_requests"] = d.refused_web_requests();
  return dump(o);
}

std::string daemon_json(bool present) { return dump({{"type", "daemon"}, {"present", present}}); }

std::string diagnostics_text(const msg::TickDiagnostics& d) {
  char buf[240];
  std::snprintf(buf, sizeof buf,
                "tick %llu  compute %.2f ms  on time %.4f  stale %u  served %u  fallbacks %u  violations %llu (%u now)",
                static_cast<unsigned long long>(d.tick()), d.compute_ms(), d.on_time_ratio(), d.stale_agents(),
                d.agents_served(), d.fallbacks(), static_cast<unsigned long long>(d.violations()),
                d.violations_active());
  std::string out = buf;
  if (d.tasks_queued() + d.tasks_active() + d.tasks_done() > 0)  // a fleet without tasks says nothing of them
    out += "  tasks " + std::to_string(d.tasks_queued()) + " queued, " + std::to_string(d.tasks_active()) +
           " active (" + std::to_string(d.tasks_stalled()) + " stalled), " + std::to_string(d.tasks_done()) + " done";
  // Someone knocking: said only when it happened (docs/security.md, "Attacks leave a trace").
  if (d.refused_participants() + d.refused_endpoints() + d.refused_impostor_samples() + d.refused_web_requests() > 0)
    out += "  REFUSED " + std::to_string(d.refused_participants()) + " participants, " +
           std::to_string(d.refused_endpoints()) + " endpoints, " + std::to_string(d.refused_impostor_samples()) +
           " impostor samples, " + std::to_string(d.refused_web_requests()) + " web requests";
  return out;
}

std::string world_text(const msg::World& w) {
  char period[32];
  std::snprintf(period, sizeof period, "%g", w.control_period());
  std::string out = "world '" + w.name() + "': bounds " + text_point(w.bounds_min()) + " to " +
                    text_point(w.bounds_max()) + ", control period " + period + " s, " +
                    std::to_string(w.walls().size()) + " walls\n";
  for (std::size_t i = 0; i < w.walls().size(); ++i) {
    out += "  wall " + std::to_string(i + 1) + ":";
    for (const msg::Vector2& v : w.walls()[i].vertices()) out += " " + text_point(v, 3);
    out += '\n';
  }
  return out;
}

std::string world_json(const msg::World& w) {
  Json walls = Json::array();
  for (const msg::Wall& wall : w.walls()) {
    Json polygon = Json::array();
    for (const msg::Vector2& v : wall.vertices()) polygon.push_back(point(v));
    walls.push_back(std::move(polygon));
  }
  Json o = {{"name", w.name()}, {"dt", w.control_period()}};
  o["bounds"] = {{"min", point(w.bounds_min())}, {"max", point(w.bounds_max())}};
  o["walls"] = std::move(walls);
  return dump(o);
}

}  // namespace fleet::ctl
