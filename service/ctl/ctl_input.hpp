#pragma once
// What fleet_ctl accepts on its command line beyond what CLI11 checks: coordinates
// and agent ids are checked before anything is sent, so a typo never reaches the fleet.
#include <cstdint>
#include <stdexcept>
#include <string>

namespace fleet::ctl {

/// Bad usage or input (exit code 2): the message names the argument.
struct UsageError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

/// A coordinate in metres: a finite decimal number and nothing else (no spaces,
/// no trailing characters, no hex, NaN or infinity). Throws UsageError naming `name`.
double parse_coordinate(const std::string& name, const std::string& text);

/// Throws UsageError unless `id` can name an agent of the daemon (1 to
/// dds::kMaxAgentIdLength bytes: the daemon answers nothing for other ids).
void check_agent_id(const std::string& id);

/// A request id for a GoalRequest: nonzero, and unlikely to repeat across processes
/// (the answer is recognised by it).
std::uint32_t fresh_request_id();

}  // namespace fleet::ctl
