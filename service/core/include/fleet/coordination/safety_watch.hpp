#pragma once
// What the certificate forbids, watched on the states the coordinator accepts: two
// robots' discs overlapping in their states of one tick, a robot's disc in a wall, a
// robot in the disc of a stale robot where that one was last seen. A violation is
// reported when it begins (and counted) and when it ends, with the deepest overlap
// and how long it lasted, so that an overlap is an alarm at once, not a finding in a
// recording (docs/operations.md, "Safety alarms"). World frame, metres, the robots'
// ticks.
#include <cstdint>
#include <unordered_map>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "fleet/geometry/wall_map.hpp"

namespace fleet {

struct SafetyViolation {
  enum class Kind { Pair, Wall };
  Kind kind = Kind::Pair;
  std::size_t a = 0, b = 0;       ///< robots (b: the other robot of a pair)
  bool begins = true;             ///< false: it has ended
  std::uint64_t since = 0;        ///< tick it began
  std::uint64_t tick = 0;         ///< tick of this report
  double gap = 0.0;               ///< m, < 0: this tick's overlap (begins) or the deepest (ends)
};

class SafetyWatch {
 public:
  /// Overlaps beyond `tolerance` m count. `walls` must outlive the watch.
  explicit SafetyWatch(const WallMap& walls, double tolerance = 1e-6) : walls_(walls), tolerance_(tolerance) {}
  /// The next robot, of radius `radius` m; returns its index.
  std::size_t add(double radius);

  /// Robot i's measured position of tick `tick`; what begins or ends goes to `out`.
  void observe(std::size_t i, std::uint64_t tick, const Vec2& p, std::vector<SafetyViolation>& out);
  /// Robot i is stale (kept where it was last seen) or heard again.
  void set_stale(std::size_t i, bool stale);
  /// Violations begun so far.
  std::uint64_t count() const { return count_; }
  /// Violations going on now.
  std::size_t active() const { return active_.size(); }

 private:
  struct Active {
    std::uint64_t since = 0;
    double deepest = 0.0;
  };
  void check(std::size_t i, std::size_t j, std::uint64_t tick, double gap, std::vector<SafetyViolation>& out);
  void wall(std::size_t i, std::uint64_t tick, double gap, std::vector<SafetyViolation>& out);

  const WallMap& walls_;
  std::vector<double> radii_;
  double tolerance_;
  double reach_ = 1e-3;  ///< the largest sum of two radii, m: the grid's cell
  /// The positions of the last few ticks, by tick and grid cell of `reach_`.
  std::map<std::uint64_t, std::unordered_multimap<std::int64_t, std::pair<std::size_t, Vec2>>> ticks_;
  std::vector<Vec2> last_;  ///< each robot's newest position
  std::vector<bool> stale_;
  std::map<std::pair<std::size_t, std::size_t>, Active> active_;  ///< (i, j), i < j; (i, SIZE_MAX): a wall
  std::uint64_t count_ = 0;
};

}  // namespace fleet
