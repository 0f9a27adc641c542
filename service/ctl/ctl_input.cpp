#include "ctl_input.hpp"

#include <charconv>
#include <chrono>
#include <cmath>
#include <random>

#include "fleet/dds/id_filter.hpp"

namespace fleet::ctl {

double parse_coordinate(const std::string& name, const std::string& text) {
  // from_chars: locale-independent and strict (no leading spaces); a '+' it does not take.
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (first != last && *first == '+' && first + 1 != last && first[1] != '-') ++first;
  double v = 0.0;
  const auto [end, ec] = std::from_chars(first, last, v, std::chars_format::general);
  if (text.empty() || ec == std::errc::invalid_argument || end != last)
    throw UsageError(name + " must be a number in metres, not '" + text + "'");
  if (ec == std::errc::result_out_of_range || !std::isfinite(v))
    throw UsageError(name + " must be a finite number in metres, not '" + text + "'");
  return v;
}

void check_agent_id(const std::string& id) {
  if (id.empty() || id.size() > dds::kMaxAgentIdLength)
    throw UsageError("ID must be 1-" + std::to_string(dds::kMaxAgentIdLength) + " bytes long (got " +
                     std::to_string(id.size()) + ")");
}

std::uint32_t fresh_request_id() {
  // random_device alone may be deterministic on some platforms; the clock breaks ties.
  std::random_device rd;
  const auto t = static_cast<std::uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count());
  std::mt19937 gen(rd() ^ static_cast<std::uint32_t>(t ^ (t >> 32)));
  std::uniform_int_distribution<std::uint32_t> pick(1, UINT32_MAX);
  return pick(gen);
}

}  // namespace fleet::ctl
