#include "fleet/coordination/failover_role.hpp"

#include <algorithm>
#include <cstdio>

namespace fleet {

namespace {
std::string seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f s", s);
  return buf;
}
}  // namespace

FailoverRole::FailoverRole(std::string name, bool primary, FailoverParams params)
    : name_(std::move(name)), params_(params), commanding_(primary), term_(primary ? 1 : 0) {}

void FailoverRole::heard(const std::string& name, bool commanding, std::uint32_t term, std::uint64_t tick,
                         double now) {
  if (name == name_) return;  // our own (the caller refuses another process with our name)
  peers_[name] = {commanding, term, tick, now};
  if (!commanding) return;
  if (now - commander_heard_ > params_.takeover_after) stream_since_ = now;  // a new stream
  commander_heard_ = std::max(commander_heard_, now);
}

const std::pair<const std::string, FailoverRole::Peer>* FailoverRole::stronger_commander(double now) const {
  for (const auto& entry : peers_) {
    const Peer& p = entry.second;
    if (!p.commanding || !live(p, now)) continue;
    if (p.term > term_ || (p.term == term_ && entry.first < name_)) return &entry;
  }
  return nullptr;
}

std::uint32_t FailoverRole::highest_term() const {
  std::uint32_t t = std::max(term_, robots_term_);
  for (const auto& entry : peers_) t = std::max(t, entry.second.term);
  return t;
}

std::string FailoverRole::commander(double now) const {
  if (commanding_) return name_;
  std::string best;
  std::uint32_t term = 0;
  for (const auto& [name, p] : peers_)
    if (p.commanding && live(p, now) && (best.empty() || p.term > term)) {
      best = name;
      term = p.term;
    }
  return best;
}

bool FailoverRole::standbys_reached(std::uint64_t tick, double now, double window) const {
  for (const auto& entry : peers_) {
    const Peer& p = entry.second;
    if (!p.commanding && now - p.at <= window && p.tick < tick) return false;
  }
  return true;
}

bool FailoverRole::may_send(std::uint64_t tick, double due, double period, double now) {
  if (!commanding_) return false;
  if (peers_.empty()) return true;
  if (fenced_) {
    // Each peer must have spoken since the fenced tick (it says whether it took over),
    // or be gone: silent for longer than a takeover, and given the time to speak.
    for (const auto& entry : peers_) {
      const bool spoke = entry.second.tick > fenced_tick_;
      const bool gone = !live(entry.second, now) && now - fenced_at_ > 2.0 * params_.takeover_after;
      if (!spoke && !gone) {
        ++fenced_ticks_;
        return false;
      }
    }
    fenced_ = false;
  }
  if (now <= due + period - params_.send_margin) return true;
  fenced_ = true;
  fenced_tick_ = tick;
  fenced_at_ = now;
  ++fenced_ticks_;
  return false;
}

void FailoverRole::deaf_for(double seconds, double now) {
  if (commanding_ || seconds <= 0.0) return;
  commander_heard_ = std::max(commander_heard_ + seconds, now - 0.5 * params_.takeover_after);
}

FailoverEvent FailoverRole::update(double now) {
  if (started_ < 0.0) {
    started_ = now;
    // A standby listens for the commander before it may replace it.
    if (!commanding_) {
      commander_heard_ = std::max(commander_heard_, now + params_.startup_grace - params_.takeover_after);
      stream_since_ = commander_heard_;  // no stream heard yet: no fast path
    }
  }
  if (commanding_) {
    std::string why;
    if (const auto* p = stronger_commander(now))
      why = "'" + p->first + "' commands in term " + std::to_string(p->second.term);
    else if (robots_term_ > term_)
      why = "robots have taken commands of term " + std::to_string(robots_term_) + " (this daemon's: " +
            std::to_string(term_) + ")";
    if (why.empty()) return FailoverEvent::None;
    commanding_ = false;
    term_ = highest_term();
    // A successor gets takeover_after to be heard; a daemon that just started (a
    // restarted primary meeting its successor) first listens out its startup grace.
    commander_heard_ = std::max(now, started_ + params_.startup_grace - params_.takeover_after);
    stream_since_ = commander_heard_;
    why_ = why;
    return FailoverEvent::SteppedDown;
  }
  for (const auto& entry : peers_)
    if (entry.second.commanding && live(entry.second, now)) term_ = std::max(term_, entry.second.term);
  if (now - commander_heard_ <= params_.takeover_after) return FailoverEvent::None;
  // Commanded by someone: a robot's state received within the window says it received a
  // command in the step before.
  const bool steady = commander_heard_ - stream_since_ >= params_.steady_after;
  const double window = (steady ? 0.75 : static_cast<double>(params_.unheard_ticks)) * params_.period;
  if (now - robots_commanded_ < window) return FailoverEvent::None;
  // (Lockstep robots speak only when answered, repeating an unanswered state every 0.2 s.)
  if (now - robots_heard_ > std::max(params_.heard_robots_within * params_.period, params_.takeover_after))
    return FailoverEvent::None;
  std::string last;
  for (const auto& [name, p] : peers_)
    if (p.commanding && (last.empty() || p.at > peers_.at(last).at)) last = name;
  why_ = last.empty() ? "no daemon commands (none heard for " + seconds(now - started_) + ")"
                      : "no diagnostics from '" + last + "' for " + seconds(now - peers_.at(last).at);
  term_ = highest_term() + 1;
  commanding_ = true;
  return FailoverEvent::TookOver;
}

}  // namespace fleet
