#include "fleet/realtime/command_validity.hpp"

#include <algorithm>

namespace fleet {

void CommandValidity::report(std::uint32_t lag) {
  lags_.push_back(lag);
  while (lags_.size() > static_cast<std::size_t>(std::max(1, p_.window))) lags_.pop_front();
  steps_ = worst_steps();
}

int CommandValidity::worst_steps() const {
  std::uint32_t worst = 0;
  for (const std::uint32_t l : lags_) worst = std::max(worst, l);
  const long wanted = worst == kNoCommandLag ? p_.max_steps : 1L + static_cast<long>(worst) + p_.headroom;
  return static_cast<int>(std::clamp<long>(wanted, p_.min_steps, p_.max_steps));
}

}  // namespace fleet
