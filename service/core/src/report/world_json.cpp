#include "fleet/report/world_json.hpp"

#include <fstream>
#include <nlohmann/json.hpp>

namespace fleet {
namespace {

nlohmann::json point(const Vec2& p) { return nlohmann::json::array({p.x(), p.y()}); }

}  // namespace

std::string world_json(const Scenario& s, bool with_agents) {
  nlohmann::json j;
  j["name"] = s.name;
  j["dt"] = s.controller.dt;
  j["bounds"] = {{"min", point(s.world.bounds.min)}, {"max", point(s.world.bounds.max)}};
  nlohmann::json walls = nlohmann::json::array();
  for (const WallSpec& w : s.world.walls) {
    nlohmann::json poly = nlohmann::json::array();
    for (const Vec2& v : w.shape.vertices()) poly.push_back(point(v));
    walls.push_back(std::move(poly));
  }
  j["walls"] = std::move(walls);
  if (with_agents) {
    nlohmann::json agents = nlohmann::json::array();
    for (const AgentSpec& a : s.agents) agents.push_back({{"id", a.id}, {"radius", a.radius}, {"goal", point(a.goal)}});
    j["agents"] = std::move(agents);
  }
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);  // a name not UTF-8 is not fatal
}

bool write_world_json_file(const Scenario& s, const std::string& path, std::string* error) {
  std::ofstream out(path);
  out << world_json(s, true) << "\n";
  if (out) return true;
  if (error) *error = "cannot write " + path;
  return false;
}

}  // namespace fleet
