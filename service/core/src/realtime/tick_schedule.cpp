#include "fleet/realtime/tick_schedule.hpp"

namespace fleet {

TickSchedule::TickSchedule(double dt, double early_window) : dt_(dt), early_(early_window) {}

void TickSchedule::start(double now, std::uint64_t first_tick) {
  next_ = now;
  tick_ = first_tick;
  ticks_ = overruns_ = periods_ = 0;
}

TickTiming TickSchedule::finish(double start, double end) {
  TickTiming t;
  t.tick = tick_;
  t.scheduled = next_;
  t.late_s = start - next_;
  t.compute_s = end - start;
  t.overran = end > next_ + dt_;
  ++ticks_;
  ++periods_;
  if (t.overran) ++overruns_;
  // The next tick is due one period on; a period that ended entirely while this
  // tick ran is dropped rather than run late in a burst.
  next_ += dt_;
  ++tick_;
  while (end > next_ + dt_) {
    next_ += dt_;
    ++tick_;
    ++t.skipped;
    ++periods_;
    ++overruns_;
  }
  return t;
}

double TickSchedule::on_time_ratio() const {
  return periods_ == 0 ? 1.0 : static_cast<double>(periods_ - overruns_) / static_cast<double>(periods_);
}

}  // namespace fleet
