#pragma once
// The real-time certificate: a new plan is sent to a robot only if its future keeps
// the robot off the walls and apart from every way every other robot may move (each
// robot's PossibleFutures, and the plans accepted earlier in the same tick). Checked
// exactly on the robots' own integration (committed_future.hpp), between ticks too.
// A robot already touching something (a joiner that appeared inside another's path, a
// frozen robot) may take a plan that makes it no worse than the plan it follows.
// docs/math.md, "Real time: committed futures".
#include <cstdint>
#include <memory>
#include <unordered_map>
#include <vector>

#include "fleet/geometry/wall_map.hpp"
#include "fleet/realtime/committed_future.hpp"
#include "fleet/realtime/possible_futures.hpp"

namespace fleet {

class PlanVerifier {
 public:
  PlanVerifier(const WallMap& walls, double dt) : walls_(walls), dt_(dt) {}

  /// Starts a tick: `robots[i]` is robot i's possible futures (all must outlive the tick).
  void begin(const std::vector<const PossibleFutures*>& robots);
  /// Whether robot i may take the plan whose future is `f`; `current` is the future it
  /// follows now (the reference when it is already too close to something).
  bool admissible(std::size_t i, const Future& f, const Future& current) const;
  /// Robot i will be sent the plan whose future is `f`: later candidates are checked
  /// against it too.
  void accept(std::size_t i, const Future& f);

 private:
  struct Entry {
    std::size_t robot;
    const Future* future;
  };
  void insert(std::size_t robot, const Future* f);
  template <typename Visit>
  void for_each_near(const Aabb& box, Visit visit) const;

  const WallMap& walls_;
  double dt_;
  double cell_ = 2.0;  ///< m
  std::vector<Entry> entries_;
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> cells_;  ///< cell -> entries
  std::vector<std::unique_ptr<Future>> accepted_;
  mutable std::vector<std::size_t> seen_;
  mutable std::uint64_t stamp_ = 0;
  mutable std::vector<std::uint64_t> visited_;
};

}  // namespace fleet
