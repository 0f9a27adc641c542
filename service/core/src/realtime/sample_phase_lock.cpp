#include "fleet/realtime/sample_phase_lock.hpp"

#include <algorithm>
#include <cmath>

namespace fleet {

SamplePhaseLock::SamplePhaseLock(double dt, double target_wait, double gain, double max_shift_fraction)
    : dt_(dt), target_(target_wait), gain_(gain), max_shift_(max_shift_fraction * dt) {}

void SamplePhaseLock::observe_wait(double wait) {
  if (!std::isfinite(wait)) return;
  // A state that waited longer than the target was sent too early: sample later.
  correction_ = std::clamp(gain_ * (wait - target_), -max_shift_, max_shift_);
}

double SamplePhaseLock::next_sample(double last_sample) {
  const double next = last_sample + dt_ + correction_;
  correction_ = 0.0;
  return next;
}

}  // namespace fleet
