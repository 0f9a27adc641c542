#pragma once
// How many of an agent's control steps one command may drive, chosen from the lags
// the agent reports (AgentState.command_lag: how many steps old the command that
// drove its last step was). A command answering the state of step s is valid for
// steps s .. s + L - 1; past it the agent brakes on its own. So a command may act on
// a state up to (L - 1) dt newer than the one it was computed from: that is the delay
// the barrier covers (BarrierAgent::delay, docs/math.md, "Delayed commands"), which
// follows the measured lags and is bounded by max_steps.
#include <cstdint>
#include <deque>

namespace fleet {

struct CommandValidityParams {
  int min_steps = 2;   ///< one late or lost command is ridden through
  int max_steps = 4;   ///< the bound: delay at most 3 dt
  int headroom = 1;    ///< steps beyond the largest recent lag
  int window = 40;     ///< reports remembered (2 s at 20 Hz)
};

inline constexpr std::uint32_t kNoCommandLag = 0xFFFFFFFFu;  ///< braked on its own

class CommandValidity {
 public:
  explicit CommandValidity(CommandValidityParams p = {}) : p_(p), steps_(worst_steps()) {}
  /// A reported lag; kNoCommandLag (the agent found no valid command) counts as
  /// more than any validity.
  void report(std::uint32_t lag);
  /// L, in [min_steps, max_steps].
  int steps() const { return steps_; }
  /// The delay a command may act with, (L - 1) dt, s.
  double delay(double dt) const { return (steps() - 1) * dt; }

 private:
  int worst_steps() const;  ///< from the remembered lags (once per report, not per use)

  CommandValidityParams p_;
  std::deque<std::uint32_t> lags_;
  int steps_;
};

}  // namespace fleet
