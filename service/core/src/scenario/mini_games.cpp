#include "fleet/scenario/mini_games.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace fleet {
namespace {

constexpr double kEndMargin = 0.8;  // free floor behind the last queued agent, m

/// How a queue stands: lanes side by side across the leg, rows along it.
struct QueueShape {
  int lanes = 2;
  double lane_pitch = 0.8;  ///< between neighbouring lanes' centre lines, m
  double row_pitch = 0.8;   ///< between neighbouring rows, m
};

/// Two lanes 0.8 m apart in the corridors (radius 0.2 m, 0.4 m clearance), 1.0 m in
/// the open doorway; dense: three lanes and rows 0.5 m apart everywhere (0.1 m
/// between neighbouring discs, 0.3 m to a 1.6 m corridor's walls).
QueueShape queue_shape(MiniGame game, QueueLayout layout) {
  if (layout == QueueLayout::Dense) return {3, 0.5, 0.5};
  return {2, game == MiniGame::Doorway ? 1.0 : 0.8, 0.8};
}

/// One queue of `count` agents, rows filled front first; a last row that is not full
/// is centred on the leg (a lone agent drives the centre line). `place(from, to,
/// lateral)` turns a row's start distance from the choke point, its goal's distance
/// beyond it and the lane offset into {start, goal}; the front row gets the farthest goal.
template <typename Place>
void add_queue(Scenario& s, const std::string& prefix, int count, double front, const QueueShape& q, Place place) {
  const int rows = (count + q.lanes - 1) / q.lanes;
  for (int j = 0; j < count; ++j) {
    const int row = j / q.lanes, lane = j % q.lanes;
    const int in_row = std::min(q.lanes, count - row * q.lanes);
    const double lateral = (0.5 * (in_row - 1) - lane) * q.lane_pitch;
    const auto [start, goal] = place(front + q.row_pitch * row, front + q.row_pitch * (rows - 1 - row), lateral);
    AgentSpec a;
    a.id = prefix + std::to_string(j + 1);
    a.start = start;
    a.goal = goal;
    s.agents.push_back(a);
  }
}

/// Length of a leg holding a queue of `count` agents whose front row is `front`
/// from the choke point.
double leg_length(double front, int count, const QueueShape& q) {
  return front + q.row_pitch * ((count + q.lanes - 1) / q.lanes - 1) + kEndMargin;
}

Polygon box(double x0, double y0, double x1, double y1) {
  return Polygon({Vec2(x0, y0), Vec2(x1, y0), Vec2(x1, y1), Vec2(x0, y1)});
}

using Placement = std::pair<Vec2, Vec2>;

// The gap's front queue starts 1.2 m before the wall.
void doorway(Scenario& s, int n, const QueueShape& q) {
  const double front = 1.2, e = leg_length(front, n, q);
  s.world.bounds = {Vec2(-e, -2.5), Vec2(e, 2.5)};
  s.world.walls = {{"wall_lower", Polygon::thick_segment(Vec2(0, -2.5), Vec2(0, -0.3), 0.2)},
                   {"wall_upper", Polygon::thick_segment(Vec2(0, 0.3), Vec2(0, 2.5), 0.2)}};
  add_queue(s, "a", n, front, q, [](double from, double to, double lateral) {
    return Placement{Vec2(-from, lateral), Vec2(to, lateral)};
  });
}

// Two streams mirrored about the diagonal y = x, so that both reach the
// crossing at the same time.
void intersection(Scenario& s, int n, const QueueShape& q) {
  const double front = 1.8, half_width = 0.8;
  const int west = (n + 1) / 2, south = n / 2;
  const double e = leg_length(front, west, q);
  s.world.bounds = {Vec2(-e, -e), Vec2(e, e)};
  s.world.walls = {{"block_ne", box(half_width, half_width, e, e)},
                   {"block_nw", box(-e, half_width, -half_width, e)},
                   {"block_sw", box(-e, -e, -half_width, -half_width)},
                   {"block_se", box(half_width, -e, e, -half_width)}};
  add_queue(s, "w", west, front, q, [](double from, double to, double lateral) {
    return Placement{Vec2(-from, lateral), Vec2(to, lateral)};
  });
  add_queue(s, "s", south, front, q, [](double from, double to, double lateral) {
    return Placement{Vec2(lateral, -from), Vec2(lateral, to)};
  });
}

// Two groups head-on; each parks where the other queued.
void hallway(Scenario& s, int n, const QueueShape& q) {
  const double front = 1.4;
  const int west = (n + 1) / 2, east = n / 2;
  const double e = leg_length(front, west, q);
  s.world.bounds = {Vec2(-e, -1.5), Vec2(e, 1.5)};
  s.world.walls = {{"wall_north", Polygon::thick_segment(Vec2(-e, 1.0), Vec2(e, 1.0), 0.4)},
                   {"wall_south", Polygon::thick_segment(Vec2(-e, -1.0), Vec2(e, -1.0), 0.4)}};
  add_queue(s, "w", west, front, q, [](double from, double to, double lateral) {
    return Placement{Vec2(-from, lateral), Vec2(to, lateral)};
  });
  add_queue(s, "e", east, front, q, [](double from, double to, double lateral) {
    return Placement{Vec2(from, -lateral), Vec2(-to, -lateral)};
  });
}

// Corridor of width 2 m: west leg y in [-1, 1], south leg x in [-1, 1]; the
// lane next to the outer wall stays next to it round the corner.
void l_corner(Scenario& s, int n, const QueueShape& q) {
  const double front = 2.2;
  const int west = (n + 1) / 2, south = n / 2;
  const double e = leg_length(front, west, q);
  s.world.bounds = {Vec2(-e, -e), Vec2(1.5, 1.5)};
  s.world.walls = {{"inner_block", box(-e, -e, -1, -1)},
                   {"outer_north", box(-e, 1, 1.5, 1.5)},
                   {"outer_east", box(1, -e, 1.5, 1)}};
  add_queue(s, "w", west, front, q, [](double from, double to, double lateral) {
    return Placement{Vec2(-from, lateral), Vec2(lateral, -to)};
  });
  add_queue(s, "s", south, front, q, [](double from, double to, double lateral) {
    return Placement{Vec2(-lateral, -from), Vec2(-to, -lateral)};
  });
}

}  // namespace

MiniGame parse_mini_game(const std::string& name) {
  if (name == "doorway") return MiniGame::Doorway;
  if (name == "intersection") return MiniGame::Intersection;
  if (name == "hallway") return MiniGame::Hallway;
  if (name == "l_corner") return MiniGame::LCorner;
  throw std::invalid_argument("unknown mini-game '" + name +
                              "' (expected doorway, intersection, hallway or l_corner)");
}

std::string mini_game_name(MiniGame game) {
  switch (game) {
    case MiniGame::Doorway: return "doorway";
    case MiniGame::Intersection: return "intersection";
    case MiniGame::Hallway: return "hallway";
    case MiniGame::LCorner: return "l_corner";
  }
  return "unknown";
}

double mini_game_time_limit(int agents) { return 60.0 + 6.0 * agents; }

QueueLayout parse_queue_layout(const std::string& name) {
  if (name == "two_lanes") return QueueLayout::TwoLanes;
  if (name == "dense") return QueueLayout::Dense;
  throw std::invalid_argument("unknown queue layout '" + name + "' (expected two_lanes or dense)");
}

std::string queue_layout_name(QueueLayout layout) {
  return layout == QueueLayout::Dense ? "dense" : "two_lanes";
}

Scenario make_mini_game(MiniGame game, int agents, QueueLayout layout) {
  if (agents < 1) throw std::invalid_argument("mini-game needs at least 1 agent");
  Scenario s;
  const std::string dense = layout == QueueLayout::Dense ? "dense " : "";
  s.name = mini_game_name(game) + (dense.empty() ? "" : "_dense") + "_n" + std::to_string(agents);
  s.description = "generated " + dense + mini_game_name(game) + " with " + std::to_string(agents) + " agents";
  s.source = "<generated>";
  const QueueShape q = queue_shape(game, layout);
  switch (game) {
    case MiniGame::Doorway: doorway(s, agents, q); break;
    case MiniGame::Intersection: intersection(s, agents, q); break;
    case MiniGame::Hallway: hallway(s, agents, q); break;
    case MiniGame::LCorner: l_corner(s, agents, q); break;
  }
  s.run.time_limit = mini_game_time_limit(agents);
  return s;
}

}  // namespace fleet
