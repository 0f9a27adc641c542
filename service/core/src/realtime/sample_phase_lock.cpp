#include "fleet/realtime/sample_phase_lock.hpp"

#include <algorithm>
#include <cmath>

namespace fleet {

SamplePhaseLock::SamplePhaseLock(double dt, double target_wait, double gain, double max_shift_fraction)
    : dt_(dt), target_(target_wait), gain_(gain), max_shift_(max_shift_fraction * dt) {}

double SamplePhaseLock::next_sample(double last_sample, double wait) const {
  if (!std::isfinite(wait) || !(dt_ > 0.0)) return next_sample(last_sample);
  // A state that waited longer than the target was sent too early: sample later.
  double error = std::fmod(wait - target_, dt_);
  if (error > 0.5 * dt_) error -= dt_;
  if (error < -0.5 * dt_) error += dt_;
  return last_sample + dt_ + std::clamp(gain_ * error, -max_shift_, max_shift_);
}

}  // namespace fleet
