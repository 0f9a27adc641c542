#include "fleet/realtime/possible_travel.hpp"

#include <algorithm>
#include <cmath>

namespace fleet {
namespace {

/// Distance and speed after accelerating at a from s0 for t, capped at v_max.
void accelerate(double s0, double t, const TravelLimits& l, double& distance, double& speed) {
  const double t_sat = std::max(0.0, (l.max_speed - s0) / l.max_accel);
  if (t <= t_sat) {
    distance = s0 * t + 0.5 * l.max_accel * t * t;
    speed = s0 + l.max_accel * t;
  } else {
    distance = s0 * t_sat + 0.5 * l.max_accel * t_sat * t_sat + l.max_speed * (t - t_sat);
    speed = l.max_speed;
  }
}

double sane_speed(double speed, const TravelLimits& l) {
  // A state faster than the limit is possible only through a fault; take it as seen.
  return std::isfinite(speed) ? std::max(0.0, speed) : l.max_speed;
}

}  // namespace

double possible_travel(double speed, double age, double drive_time, const TravelLimits& l) {
  const double s0 = sane_speed(speed, l);
  age = std::max(0.0, age);
  drive_time = std::max(0.0, drive_time);
  if (!(l.max_accel > 0.0)) return std::max(s0, l.max_speed) * age;  // cannot brake
  double d = 0.0, v = 0.0;
  accelerate(s0, std::min(age, drive_time), l, d, v);
  if (age <= drive_time) return d;
  const double braking = std::min(age - drive_time, v / l.max_accel);
  return d + v * braking - 0.5 * l.max_accel * braking * braking + 0.125 * l.max_accel * l.dt * l.dt;
}

double must_have_stopped_after(double speed, double drive_time, const TravelLimits& l) {
  if (!(l.max_accel > 0.0)) return INFINITY;
  double d = 0.0, v = 0.0;
  accelerate(sane_speed(speed, l), std::max(0.0, drive_time), l, d, v);
  return std::max(0.0, drive_time) + v / l.max_accel + l.dt;
}

}  // namespace fleet
