#include "fleet/scenario/scenario_generator.hpp"

#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <unordered_map>

#include "fleet/scenario/scenario_limits.hpp"
#include "fleet/scenario/scenario_validation.hpp"

namespace fleet {

namespace {

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// Rejection sampling of points that keep `min_sep` from each other, with a hash
// grid so that placing N points is O(N) expected.
class PointSampler {
 public:
  PointSampler(double min_sep) : min_sep_(min_sep) {}

  bool clear(const Vec2& p) const {
    const long cx = cell(p.x()), cy = cell(p.y());
    for (long dy = -1; dy <= 1; ++dy)
      for (long dx = -1; dx <= 1; ++dx) {
        auto it = cells_.find(key(cx + dx, cy + dy));
        if (it == cells_.end()) continue;
        for (const Vec2& q : it->second)
          if ((p - q).norm() < min_sep_) return false;
      }
    return true;
  }
  void add(const Vec2& p) { cells_[key(cell(p.x()), cell(p.y()))].push_back(p); }

 private:
  long cell(double v) const { return static_cast<long>(std::floor(v / min_sep_)); }
  // Unsigned: shifting a negative value left is undefined in C++17 (UBSan stops on it).
  static unsigned long long key(long x, long y) {
    return (static_cast<unsigned long long>(x) << 32) ^ (static_cast<unsigned long long>(y) & 0xffffffffULL);
  }

  double min_sep_;
  std::unordered_map<unsigned long long, std::vector<Vec2>> cells_;
};

struct Layout {
  Aabb bounds;
  std::vector<WallSpec> walls;
};

Layout open_field(const GeneratorParams& p) {
  const double side = std::sqrt(static_cast<double>(p.agents) * p.area_per_agent);
  return {{Vec2(0, 0), Vec2(side, side)}, {}};
}

// Shelf blocks of 1 m x 6 m in columns, 2 m aisles between them, and a 2.5 m
// cross aisle every block so that every aisle is connected.
Layout warehouse(const GeneratorParams& p) {
  const double shelf_w = 1.0, shelf_l = 6.0, aisle = 2.0, cross = 2.5;
  const double pitch_x = shelf_w + aisle, pitch_y = shelf_l + cross;
  const double free_per_cell = pitch_x * pitch_y - shelf_w * shelf_l;
  const double cells = std::max(1.0, static_cast<double>(p.agents) * p.area_per_agent / free_per_cell);
  const int cols = std::max(1, static_cast<int>(std::ceil(std::sqrt(cells * pitch_y / pitch_x))));
  const int rows = std::max(1, static_cast<int>(std::ceil(cells / cols)));
  Layout l;
  l.bounds = {Vec2(0, 0), Vec2(cols * pitch_x + aisle, rows * pitch_y + cross)};
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const Vec2 lo(aisle + c * pitch_x, cross + r * pitch_y);
      const Vec2 hi = lo + Vec2(shelf_w, shelf_l);
      l.walls.push_back({"shelf_r" + std::to_string(r) + "_c" + std::to_string(c),
                         Polygon({lo, Vec2(hi.x(), lo.y()), hi, Vec2(lo.x(), hi.y())})});
    }
  return l;
}

}  // namespace

Scenario generate_scenario(const GeneratorParams& p) {
  if (p.agents == 0) throw std::invalid_argument("generator: agents must be at least 1");
  if (p.agents > limits::kMaxAgents)
    throw std::invalid_argument("generator: at most " + std::to_string(limits::kMaxAgents) + " agents");
  if (!(p.area_per_agent > 0.0) || !std::isfinite(p.area_per_agent))
    throw std::invalid_argument("generator: area_per_agent must be finite and > 0");
  const AgentSpec& t = p.agent_template;
  const bool is_field = p.kind == GeneratedKind::OpenField;
  // Before placing any agent: the world must be one that check accepts.
  const double floor_area = static_cast<double>(p.agents) * p.area_per_agent;
  if (floor_area > limits::kMaxWorldArea)
    throw std::invalid_argument("generator: " + std::to_string(p.agents) + " agents x " + fmt(p.area_per_agent) +
                                " m^2 need a world larger than the " + fmt(limits::kMaxWorldArea) +
                                " m^2 limit; lower --agents or --area-per-agent");
  Layout layout = is_field ? open_field(p) : warehouse(p);
  const Vec2 size = layout.bounds.size();
  if (size.x() > limits::kMaxWorldSide || size.y() > limits::kMaxWorldSide ||
      size.x() * size.y() > limits::kMaxWorldArea)
    throw std::invalid_argument("generator: the world would span " + fmt(size.x()) + " m x " +
                                fmt(size.y()) + " m, beyond the limits (docs/scenario-format.md); "
                                "lower --agents or --area-per-agent");

  Scenario s;
  s.name = (is_field ? "open_field_" : "warehouse_") + std::to_string(p.agents);
  s.description = std::string("generated ") + (is_field ? "open field" : "warehouse") + ", " +
                  std::to_string(p.agents) + " agents, seed " + std::to_string(p.seed);
  s.source = "<generated>";
  s.world.bounds = layout.bounds;
  s.world.walls = std::move(layout.walls);
  s.run.seed = p.seed;
  s.run.time_limit = 4.0 * (layout.bounds.size().norm() / t.max_speed) + 30.0;

  const WallMap walls = s.world.wall_map();
  const double sep = 2.0 * t.radius + 0.2;
  const double keep_out = t.radius + s.controller.planner_margin + 0.05;
  std::mt19937_64 rng(p.seed);
  std::uniform_real_distribution<double> ux(layout.bounds.min.x(), layout.bounds.max.x());
  std::uniform_real_distribution<double> uy(layout.bounds.min.y(), layout.bounds.max.y());
  PointSampler starts(sep), goals(sep);
  auto draw = [&](PointSampler& sampler) {
    for (int attempt = 0; attempt < 100000; ++attempt) {
      const Vec2 q(ux(rng), uy(rng));
      if (layout.bounds.inner_clearance(q) < keep_out) continue;
      if (walls.clearance(q, keep_out) < keep_out) continue;
      if (!sampler.clear(q)) continue;
      sampler.add(q);
      return q;
    }
    throw std::invalid_argument("generator: cannot place " + std::to_string(p.agents) +
                                " agents; raise area_per_agent");
  };
  for (std::size_t i = 0; i < p.agents; ++i) {
    AgentSpec a = t;
    a.id = "r" + std::to_string(i);
    a.start = draw(starts);
    a.goal = draw(goals);
    s.agents.push_back(a);
  }
  // The template's radius and limits too: what is generated, check accepts.
  const auto problems = find_limit_problems(s);
  if (!problems.empty()) throw std::invalid_argument("generator: " + problems.front().to_string());
  return s;
}

}  // namespace fleet
