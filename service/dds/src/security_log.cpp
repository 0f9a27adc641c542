#include "fleet/dds/security_log.hpp"

#include <fastdds/dds/log/Log.hpp>
#include <fastdds/dds/log/StdoutConsumer.hpp>
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>

namespace fleet::dds {
namespace {

namespace edds = eprosima::fastdds::dds;

std::atomic<std::uint64_t> g_participants{0}, g_endpoints{0};

bool starts_with(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

class SecurityLogWatch : public edds::LogConsumer {
 public:
  explicit SecurityLogWatch(std::string who) : who_(std::move(who)) {}

  void Consume(const edds::Log::Entry& e) override {
    const SecurityRefusal kind =
        classify_security_entry(e.context.category ? e.context.category : "", e.message);
    if (kind == SecurityRefusal::None) return console_.Consume(e);
    std::atomic<std::uint64_t>& count = kind == SecurityRefusal::Participant ? g_participants : g_endpoints;
    const std::uint64_t n = ++count;
    Limit& limit = kind == SecurityRefusal::Participant ? participants_ : endpoints_;
    const auto now = std::chrono::steady_clock::now();
    std::lock_guard<std::mutex> lock(m_);
    if (now < limit.next) {
      ++limit.held_back;
      return;
    }
    spdlog::warn("{}: DDS Security refused a remote {}: {}; {} so far{}", who_,
                 kind == SecurityRefusal::Participant ? "participant" : "endpoint", e.message, n,
                 limit.held_back ? " (" + std::to_string(limit.held_back) + " since the last line)" : std::string());
    limit.next = now + std::chrono::seconds(1);
    limit.held_back = 0;
  }

 private:
  struct Limit {
    std::chrono::steady_clock::time_point next{};
    std::uint64_t held_back = 0;
  };
  std::string who_;
  edds::StdoutConsumer console_;  // Fast DDS's own default
  std::mutex m_;
  Limit participants_, endpoints_;
};

}  // namespace

SecurityRefusal classify_security_entry(const std::string& category, const std::string& message) {
  if (category != "SECURITY") return SecurityRefusal::None;
  // The wording of Fast DDS 2.9's SecurityManager (discovered_reader, discovered_writer,
  // participant_authorized).
  if (starts_with(message, "Error checking create remote writer") ||
      starts_with(message, "Error checking create remote reader"))
    return SecurityRefusal::Endpoint;
  if (starts_with(message, "Error checking remote participant") ||
      starts_with(message, "Error validating remote permissions") ||
      starts_with(message, "Not receive remote permissions"))
    return SecurityRefusal::Participant;
  return SecurityRefusal::None;
}

void watch_security_log(const std::string& who) {
  static std::once_flag once;
  std::call_once(once, [&] {
    edds::Log::ClearConsumers();
    edds::Log::RegisterConsumer(std::make_unique<SecurityLogWatch>(who));
  });
}

SecurityRefusalCounts security_refusals() { return {g_participants.load(), g_endpoints.load()}; }

}  // namespace fleet::dds
