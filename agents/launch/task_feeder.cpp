#include "task_feeder.hpp"

#include <unistd.h>

#include <algorithm>

#include "fleet/dds/convert.hpp"

namespace fleet {

namespace {
constexpr std::size_t kKeys = 32;  ///< requester keys in turn (the daemon keeps 256 apart)
}

TaskFeeder::TaskFeeder(dds::FleetParticipant& participant, std::vector<std::pair<double, Task>> tasks,
                       const std::string& name)
    : queue_(std::move(tasks)),
      requests_(participant.task_request_writer()),
      replies_(participant.task_reply_reader()),
      statuses_(participant.task_status_reader()) {
  std::stable_sort(queue_.begin(), queue_.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (std::size_t k = 0; k < kKeys; ++k) keys_.push_back(name + "/" + std::to_string(getpid()) + "/" + std::to_string(k));
  waiting_on_.assign(kKeys, "");
}

bool TaskFeeder::matched() const { return requests_.matched() > 0 && replies_.matched() > 0 && statuses_.matched() > 0; }

void TaskFeeder::take() {
  msg::TaskReply r;
  while (replies_.take(r)) {
    const auto it = by_request_.find(r.request_id());
    if (it == by_request_.end()) continue;
    FedTask& f = fed_[it->second];
    f.answered = true;
    f.accepted = r.accepted();
    f.reply = r.reason();
    for (std::string& w : waiting_on_)
      if (w == it->second) w.clear();
    by_request_.erase(it);
  }
  msg::TaskStatus s;
  while (statuses_.take(s)) {
    const auto it = fed_.find(s.task_id());
    if (it == fed_.end()) continue;
    it->second.has_status = true;
    it->second.stalled_seen |= s.stalled();
    it->second.status = s;
  }
}

void TaskFeeder::step(double clock) {
  take();
  for (std::size_t k = 0; k < keys_.size() && next_ < queue_.size() && queue_[next_].first <= clock; ++k) {
    if (!waiting_on_[k].empty()) continue;
    const auto& [due, task] = queue_[next_++];
    msg::TaskRequest req = dds::task_to_msg(task);
    req.requester(keys_[k]);
    req.request_id(++request_);
    if (!requests_.write(req)) {  // counted and logged by the writer; tried again next step
      --next_;
      break;
    }
    FedTask& f = fed_[task.id];
    f.due = due;
    f.sent = true;
    ++sent_;
    waiting_on_[k] = task.id;
    by_request_[req.request_id()] = task.id;
  }
}

std::size_t TaskFeeder::behind(double clock) const {
  std::size_t n = 0;
  for (std::size_t i = next_; i < queue_.size() && queue_[i].first <= clock; ++i) ++n;
  for (const auto& [id, f] : fed_) n += f.sent && !f.answered;
  return n;
}

std::size_t TaskFeeder::accepted() const {
  return static_cast<std::size_t>(
      std::count_if(fed_.begin(), fed_.end(), [](const auto& kv) { return kv.second.accepted; }));
}

std::size_t TaskFeeder::done() const {
  return static_cast<std::size_t>(std::count_if(fed_.begin(), fed_.end(), [](const auto& kv) {
    return kv.second.has_status && kv.second.status.state() == msg::TASK_DONE;
  }));
}

}  // namespace fleet
