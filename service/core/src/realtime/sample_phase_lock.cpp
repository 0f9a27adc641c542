#include "fleet/realtime/sample_phase_lock.hpp"

#include <algorithm>
#include <cmath>

namespace fleet {

SamplePhaseLock::SamplePhaseLock(double dt, double target_wait, double gain, double max_shift_fraction)
    : dt_(dt), target_(target_wait), gain_(gain), max_shift_(max_shift_fraction * dt) {}

double SamplePhaseLock::next_sample(double last_sample, double wait, bool own_tick) const {
  if (!std::isfinite(wait) || !(dt_ > 0.0)) return next_sample(last_sample);
  // A state that waited longer than the target was sent too early: sample later.
  double error = wait - target_;
  if (!own_tick) {  // answered by another tick: its wait says where we are only modulo a period
    error = std::fmod(error, dt_);
    if (error > 0.5 * dt_) error -= dt_;
    if (error < -0.5 * dt_) error += dt_;
  }
  return last_sample + dt_ + std::clamp(gain_ * error, -max_shift_, max_shift_);
}

void SampleClock::start(double now) {
  sampled_at_ = now;
  next_ = lock_.next_sample(now);
}

int SampleClock::take_due(double now) {
  if (now < next_) return 0;
  const double late = (now - next_) / dt_;
  if (late >= kMaxCatchUpSteps) {
    start(now);
    return kMaxCatchUpSteps;
  }
  const int steps = 1 + static_cast<int>(late);
  for (int k = 0; k < steps; ++k) start(next_);
  return steps;
}

}  // namespace fleet
