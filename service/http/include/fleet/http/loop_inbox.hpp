#pragma once
// Requests from web threads handed to the daemon's loop, which decides each one as it
// decides the same request from DDS; the web thread waits for that decision, so the
// page shows the daemon's own reason. A request not decided in time is withdrawn (a
// client told it failed never sees it applied later). `Outcome` must have a static
// `unanswered(reason)`.
#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

namespace fleet::http {

template <class Request, class Outcome>
class LoopInbox {
 public:
  /// At most `capacity` requests wait at once; more are unanswered at once, the reason
  /// naming them as `plural` ("goals").
  LoopInbox(std::size_t capacity, std::string plural) : capacity_(capacity), plural_(std::move(plural)) {}

  /// A web thread: queues `r` and waits up to `timeout_s` for the loop's decision.
  Outcome submit(Request r, double timeout_s) {
    auto p = std::make_shared<Pending>();
    p->request = std::move(r);
    std::unique_lock<std::mutex> lock(m_);
    if (closed_) return Outcome::unanswered("the daemon is stopping");
    if (queue_.size() >= capacity_)
      return Outcome::unanswered(std::to_string(capacity_) + " " + plural_ + " are already waiting for the daemon");
    queue_.push_back(p);
    if (decided_.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] { return p->decided; }))
      return p->outcome;
    queue_.erase(std::remove(queue_.begin(), queue_.end(), p), queue_.end());
    return Outcome::unanswered("the daemon did not decide within " + std::to_string(timeout_s) + " s");
  }
  /// The daemon's loop: decides every queued request.
  void drain(const std::function<Outcome(const Request&)>& decide) {
    std::unique_lock<std::mutex> lock(m_);
    while (!queue_.empty()) {
      std::shared_ptr<Pending> p = queue_.front();
      queue_.pop_front();
      // Decided under the lock: a waiter that times out meanwhile finds it decided.
      p->outcome = decide(p->request);
      p->decided = true;
    }
    lock.unlock();
    decided_.notify_all();
  }
  /// Answers every waiting request unanswered, and every later one.
  void close() {
    std::lock_guard<std::mutex> lock(m_);
    closed_ = true;
    for (auto& p : queue_) {
      p->outcome = Outcome::unanswered("the daemon is stopping");
      p->decided = true;
    }
    queue_.clear();
    decided_.notify_all();
  }

 private:
  struct Pending {
    Request request;
    bool decided = false;
    Outcome outcome;
  };
  const std::size_t capacity_;
  const std::string plural_;
  std::mutex m_;
  std::condition_variable decided_;
  std::deque<std::shared_ptr<Pending>> queue_;
  bool closed_ = false;
};

}  // namespace fleet::http
