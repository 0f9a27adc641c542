#pragma once
// How many of an agent's control steps one command may drive, chosen from the lags
// the agent reports (AgentState.command_lag: how many steps old the command that
// drove its last step was). A command answering the state of step s is valid for
// steps s .. s + L - 1; past it the agent brakes on its own. Over those L - 1 extra
// steps the agent may travel v_max (L - 1) dt beyond what the barrier saw, so its
// barrier radius grows by that much (docs/math.md, "Delayed commands"): the margin
// follows the measured delay and is bounded by max_steps.
#include <cstdint>
#include <deque>

namespace fleet {

struct CommandValidityParams {
  int min_steps = 2;   ///< one late or lost command is ridden through
  int max_steps = 4;   ///< the bound: margin at most v_max 3 dt
  int headroom = 1;    ///< steps beyond the largest recent lag
  int window = 40;     ///< reports remembered (2 s at 20 Hz)
};

inline constexpr std::uint32_t kNoCommandLag = 0xFFFFFFFFu;  ///< braked on its own

class CommandValidity {
 public:
  explicit CommandValidity(CommandValidityParams p = {}) : p_(p) {}
  /// A reported lag; kNoCommandLag (the agent found no valid command) counts as
  /// more than any validity.
  void report(std::uint32_t lag);
  /// L, in [min_steps, max_steps].
  int steps() const;
  /// The barrier margin for an agent with speed limit v_max, dt the period: m.
  double margin(double v_max, double dt) const { return v_max * (steps() - 1) * dt; }

 private:
  CommandValidityParams p_;
  std::deque<std::uint32_t> lags_;
};

}  // namespace fleet
