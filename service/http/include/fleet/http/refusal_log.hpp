#pragma once
// Refused web requests leave a trace: a warning per remote address and kind of
// refusal at most every few seconds (a flood does not flood the log), and counts per
// kind for /metrics (fleet_web_refused_total).
#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <utility>

#include "fleet/http/operator_tokens.hpp"

namespace fleet::http {

class RefusalLog {
 public:
  using Sink = std::function<void(const std::string&)>;
  /// `warn` gets each line; `interval_s`: the least time between two lines of one
  /// address and kind (seconds).
  explicit RefusalLog(Sink warn, double interval_s = 10.0);

  /// Counts a refusal and, unless that address had a line of this kind less than the
  /// interval ago, logs "web view refused REQUEST from ADDRESS: WHY" (with how many
  /// were held back since the last line). `now_s`: a steady clock, seconds. Thread-safe.
  void refused(Refusal kind, const std::string& remote, const std::string& request, const std::string& why,
               double now_s);

  std::uint64_t count(Refusal kind) const;
  std::uint64_t total() const;
  /// fleet_web_refused_total{reason="..."} for every kind, in Prometheus's text format.
  std::string prometheus() const;

 private:
  struct Seen {
    double logged_at = 0.0;
    std::uint64_t held_back = 0;
  };
  Sink warn_;
  double interval_s_;
  mutable std::mutex m_;
  std::array<std::uint64_t, kRefusalKinds> counts_{};
  std::map<std::pair<std::string, Refusal>, Seen> seen_;
};

}  // namespace fleet::http
