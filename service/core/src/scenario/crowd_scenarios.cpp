#include "fleet/scenario/crowd_scenarios.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "fleet/scenario/scenario_validation.hpp"

namespace fleet {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kLattice = 0.8;  // pitch of the crossing and choke-point lattices, m

void add(Scenario& s, const AgentSpec& t, const Vec2& start, const Vec2& goal) {
  AgentSpec a = t;
  a.id = "c" + std::to_string(s.agents.size());
  a.start = start;
  a.goal = goal;
  s.agents.push_back(a);
}

/// Side of the square lattice that holds `count` agents.
int lattice_side(std::size_t count) { return std::max(1, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(count))))); }

void circle_swap(Scenario& s, const AgentSpec& t, std::size_t n, double radius) {
  const double r = radius > 0.0 ? radius : std::max(12.0, std::ceil(0.6 * static_cast<double>(n) / (2.0 * kPi)));
  for (std::size_t k = 0; k < n; ++k) {
    const double a = 2.0 * kPi * static_cast<double>(k) / static_cast<double>(n);
    const Vec2 p(r * std::cos(a), r * std::sin(a));
    add(s, t, p, -p);
  }
  s.world.bounds = {Vec2(-r - 2.0, -r - 2.0), Vec2(r + 2.0, r + 2.0)};
  s.run.time_limit = 4.0 * (2.0 * r / t.max_speed) + 60.0;
}

void crossing(Scenario& s, const AgentSpec& t, std::size_t n) {
  // Each group's block stands clear of the square the other crosses (|lateral| <= w/2)
  // and its front row goes farthest, so that no agent must pass one already parked.
  const std::size_t east = (n + 1) / 2, north = n - east;
  const int side = lattice_side(east);
  const double w = kLattice * (side - 1), front = 0.5 * w + 1.5;
  auto place = [&](std::size_t j, bool northbound) {
    const int row = static_cast<int>(j) / side, col = static_cast<int>(j) % side;
    const double lateral = kLattice * col - 0.5 * w;
    const double from = front + kLattice * row, to = front + kLattice * (side - 1 - row);
    if (northbound) add(s, t, Vec2(lateral, -from), Vec2(lateral, to));
    else add(s, t, Vec2(-from, lateral), Vec2(to, lateral));
  };
  for (std::size_t j = 0; j < east; ++j) place(j, false);
  for (std::size_t j = 0; j < north; ++j) place(j, true);
  const double e = front + w + 2.0;
  s.world.bounds = {Vec2(-e, -e), Vec2(e, e)};
  s.run.time_limit = 4.0 * (2.0 * e / t.max_speed) + 60.0;
}

void choke_point(Scenario& s, const AgentSpec& t, std::size_t n) {
  const int side = lattice_side(n);
  const double w = kLattice * (side - 1), front = 1.5;
  for (std::size_t j = 0; j < n; ++j) {
    const int row = static_cast<int>(j) / side, col = static_cast<int>(j) % side;
    const double lateral = kLattice * col - 0.5 * w;
    add(s, t, Vec2(-(front + kLattice * row), lateral), Vec2(front + kLattice * (side - 1 - row), lateral));
  }
  const double ex = front + w + 2.0, ey = 0.5 * w + 2.0, gap = 0.6;
  s.world.bounds = {Vec2(-ex, -ey), Vec2(ex, ey)};
  s.world.walls = {{"wall_south", Polygon::thick_segment(Vec2(0, -ey), Vec2(0, -gap), 0.2)},
                   {"wall_north", Polygon::thick_segment(Vec2(0, gap), Vec2(0, ey), 0.2)}};
  // Everyone queues through one opening about 2.5 agents wide.
  s.run.time_limit = 60.0 + 3.0 * static_cast<double>(n) + 4.0 * (2.0 * ex / t.max_speed);
}

}  // namespace

CrowdKind parse_crowd_kind(const std::string& name) {
  if (name == "circle") return CrowdKind::CircleSwap;
  if (name == "crossing") return CrowdKind::Crossing;
  if (name == "choke_point") return CrowdKind::ChokePoint;
  throw std::invalid_argument("unknown crowd '" + name + "' (circle, crossing, choke_point)");
}

std::string crowd_kind_name(CrowdKind kind) {
  switch (kind) {
    case CrowdKind::CircleSwap: return "circle";
    case CrowdKind::Crossing: return "crossing";
    case CrowdKind::ChokePoint: return "choke_point";
  }
  return "unknown";
}

Scenario make_crowd(CrowdKind kind, std::size_t agents, const AgentSpec& agent_template, double circle_radius) {
  if (agents < 2) throw std::invalid_argument("crowd: at least 2 agents");
  Scenario s;
  s.name = crowd_kind_name(kind) + "_" + std::to_string(agents);
  s.description = "generated crowd (" + crowd_kind_name(kind) + "), " + std::to_string(agents) + " agents";
  s.source = "<generated>";
  switch (kind) {
    case CrowdKind::CircleSwap: circle_swap(s, agent_template, agents, circle_radius); break;
    case CrowdKind::Crossing: crossing(s, agent_template, agents); break;
    case CrowdKind::ChokePoint: choke_point(s, agent_template, agents); break;
  }
  const auto problems = find_limit_problems(s);
  if (!problems.empty()) throw std::invalid_argument("crowd: " + problems.front().to_string());
  return s;
}

}  // namespace fleet
