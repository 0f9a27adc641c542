#pragma once
// The paper's four social mini-games with any number of agents, for the
// scalability study. Agents queue in two lanes (corridors: 0.8 m apart, i.e.
// 2 x radius 0.2 m plus 0.4 m clearance; doorway: 1.0 m apart), rows 0.8 m apart
// along the approach leg, or, in the dense layout, in three lanes with lanes and rows
// 0.5 m apart (0.1 m between discs); the queue's front agent heads
// for the farthest goal, so that no agent has to pass one already parked.
// Units: metres, seconds. World frame: x east, y north; the choke point (gap,
// crossing, corner) is at the origin.
#include <string>

#include "fleet/scenario/scenario.hpp"

namespace fleet {

enum class MiniGame {
  Doorway,       ///< wall x = 0 with a 0.6 m gap; everyone crosses west to east
  Intersection,  ///< 1.6 m corridors crossing; half go west->east, half south->north
  Hallway,       ///< 1.6 m corridor; half go west->east, half east->west
  LCorner        ///< 2 m L-shaped corridor; half go west->south, half south->west
};

/// How the queues stand at the start (docs/scenarios.md, "Generated mini-games").
enum class QueueLayout {
  TwoLanes,  ///< two lanes, rows 0.8 m apart (the scalability study's first layout)
  Dense      ///< three lanes 0.5 m apart, rows 0.5 m apart: 2.4x the agents per metre of leg
};

/// "two_lanes", "dense"; throws std::invalid_argument.
QueueLayout parse_queue_layout(const std::string& name);
std::string queue_layout_name(QueueLayout layout);

/// "doorway", "intersection", "hallway", "l_corner"; throws std::invalid_argument.
MiniGame parse_mini_game(const std::string& name);
std::string mini_game_name(MiniGame game);

/// Simulated-time limit given to a generated game of `agents` agents: 60 s plus
/// 6 s per agent (2 agents: 72 s; 10 agents: 120 s, as the shipped N-agent files).
double mini_game_time_limit(int agents);

/// The game with `agents` agents (>= 1; throws std::invalid_argument otherwise),
/// named "<game>_n<agents>" ("<game>_dense_n<agents>" in the dense layout), with the
/// shipped scenarios' agent limits and controller parameters (radius 0.2 m, alpha
/// 1 m/s^2, v_max 0.5 m/s, delta 1 m).
Scenario make_mini_game(MiniGame game, int agents, QueueLayout layout = QueueLayout::TwoLanes);

}  // namespace fleet
