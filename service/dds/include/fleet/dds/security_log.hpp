#pragma once
// What DDS Security refused, from Fast DDS's own log (docs/security.md, "Attacks leave
// a trace"). Fast DDS 2.9 has no listener callback for a remote participant whose
// permissions do not validate, or for a remote reader or writer its permissions do not
// grant: its security manager writes an error of category SECURITY instead. A log
// consumer classifies those entries, counts them, and logs each kind at most once a
// second (with how many followed); every other entry goes to the console as before.
#include <cstdint>
#include <string>

namespace fleet::dds {

enum class SecurityRefusal { None, Participant, Endpoint };

/// The kind of refusal a Fast DDS log entry of category `category` reports, if any.
SecurityRefusal classify_security_entry(const std::string& category, const std::string& message);

struct SecurityRefusalCounts {
  std::uint64_t participants = 0;  ///< authenticated, but permissions invalid or not for this domain
  std::uint64_t endpoints = 0;     ///< readers and writers their permissions do not grant
};

/// Installs the consumer in this process's Fast DDS log (the first call; later calls
/// do nothing). `who` names the program in its lines ("fleet_daemon").
void watch_security_log(const std::string& who);

/// The refusals seen so far by the watch (zero before it is installed).
SecurityRefusalCounts security_refusals();

}  // namespace fleet::dds
