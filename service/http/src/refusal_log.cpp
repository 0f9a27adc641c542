#include "fleet/http/refusal_log.hpp"

namespace fleet::http {
namespace {

// A request line comes from the client: no control characters into the log, and bounded.
std::string printable(const std::string& s, std::size_t max) {
  std::string out = s.substr(0, max);
  for (char& c : out)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  return s.size() > max ? out + "..." : out;
}

}  // namespace

RefusalLog::RefusalLog(Sink warn, double interval_s) : warn_(std::move(warn)), interval_s_(interval_s) {}

void RefusalLog::refused(Refusal kind, const std::string& remote, const std::string& request, const std::string& why,
                         double now_s) {
  std::string line;
  {
    std::lock_guard<std::mutex> lock(m_);
    ++counts_[static_cast<std::size_t>(kind)];
    if (seen_.size() > 4096) seen_.clear();  // bounded memory: a spoofed-address flood may repeat a line
    auto [it, first] = seen_.try_emplace({remote, kind});
    Seen& s = it->second;
    if (!first && now_s - s.logged_at < interval_s_) {
      ++s.held_back;
      return;
    }
    line = "web view refused " + printable(request, 160) + " from " + printable(remote, 64) + ": " + why;
    if (s.held_back > 0) line += " (and " + std::to_string(s.held_back) + " more like it since the last line)";
    s.logged_at = now_s;
    s.held_back = 0;
  }
  if (warn_) warn_(line);
}

std::uint64_t RefusalLog::count(Refusal kind) const {
  std::lock_guard<std::mutex> lock(m_);
  return counts_[static_cast<std::size_t>(kind)];
}

std::uint64_t RefusalLog::total() const {
  std::lock_guard<std::mutex> lock(m_);
  std::uint64_t n = 0;
  for (std::uint64_t c : counts_) n += c;
  return n;
}

std::string RefusalLog::prometheus() const {
  std::lock_guard<std::mutex> lock(m_);
  std::string t =
      "# HELP fleet_web_refused_total Web view requests refused: no token, a wrong or revoked one, or an unusable "
      "tokens file.\n# TYPE fleet_web_refused_total counter\n";
  for (int k = 1; k < kRefusalKinds; ++k)
    t += std::string("fleet_web_refused_total{reason=\"") + refusal_label(static_cast<Refusal>(k)) + "\"} " +
         std::to_string(counts_[static_cast<std::size_t>(k)]) + "\n";
  return t;
}

}  // namespace fleet::http
