#pragma once
// The nominal controller u_hat_i: tracks the current waypoint of the agent's path
// at up to v_max and comes to rest at the last one, always within alpha_i.
#include <vector>

#include "fleet/dynamics/double_integrator.hpp"

namespace fleet {

struct NominalControllerParams {
  double velocity_gain = 3.0;     ///< 1/s: u = k (v_des - v)
  double position_gain = 1.0;     ///< 1/s: desired approach speed near the end, k_p * distance
  double braking_fraction = 0.5;  ///< plan stops with this fraction of alpha
  double switch_radius = 0.3;     ///< m: move to the next waypoint within this distance
  double control_period = 0.05;   ///< s: the cruise speed stays within the speed barrier's limit
};

struct AgentLimits {
  double max_accel = 1.0;  ///< alpha_i, m/s^2
  double max_speed = 0.5;  ///< v_max, m/s
};

/// Follows a waypoint path; the last waypoint is where the agent stops.
class WaypointTracker {
 public:
  void set_path(std::vector<Vec2> waypoints);
  const std::vector<Vec2>& path() const { return path_; }
  bool empty() const { return path_.empty(); }
  /// Advances past waypoints within the switch radius; returns the current target.
  const Vec2& update(const Vec2& position, double switch_radius);
  const Vec2& target() const { return path_[index_]; }
  bool at_last() const { return index_ + 1 >= path_.size(); }
  const Vec2& end() const { return path_.back(); }
  /// The path still to drive from `position`: it, then the current target and the
  /// waypoints after it.
  std::vector<Vec2> remaining(const Vec2& position) const {
    std::vector<Vec2> r{position};
    if (!path_.empty()) r.insert(r.end(), path_.begin() + static_cast<std::ptrdiff_t>(index_), path_.end());
    return r;
  }
  /// The way back from `position`: it, then the waypoints already passed, nearest first.
  std::vector<Vec2> travelled(const Vec2& position) const {
    std::vector<Vec2> r{position};
    r.insert(r.end(), path_.rbegin() + static_cast<std::ptrdiff_t>(path_.size() - index_), path_.rend());
    return r;
  }

 private:
  std::vector<Vec2> path_;
  std::size_t index_ = 0;
};

/// The velocity the agent would like (m/s): towards `target` at up to v_max, slowing
/// so that it can stop there when `stop_there`. ORCA and NH-TTC use it directly.
Vec2 desired_velocity(const AgentState& s, const Vec2& target, bool stop_there,
                      const AgentLimits& limits, const NominalControllerParams& p);

/// Nominal acceleration towards `target`: k (v_des - v) within alpha.
Vec2 nominal_acceleration(const AgentState& s, const Vec2& target, bool stop_there,
                          const AgentLimits& limits, const NominalControllerParams& p);

/// Clamps u to the disc of radius alpha.
Vec2 clamp_norm(const Vec2& u, double alpha);

}  // namespace fleet
