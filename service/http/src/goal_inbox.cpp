#include "fleet/http/goal_inbox.hpp"

#include <algorithm>
#include <chrono>

namespace fleet::http {

GoalOutcome GoalInbox::submit(const std::string& agent_id, const Vec2& goal, double timeout_s) {
  auto p = std::make_shared<Pending>();
  p->agent_id = agent_id;
  p->goal = goal;
  std::unique_lock<std::mutex> lock(m_);
  if (closed_) return {GoalOutcome::Kind::Unanswered, "the daemon is stopping"};
  if (queue_.size() >= capacity_)
    return {GoalOutcome::Kind::Unanswered, std::to_string(capacity_) + " goals are already waiting for the daemon"};
  queue_.push_back(p);
  if (decided_.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] { return p->decided; }))
    return p->outcome;
  // Not decided in time: withdrawn, so a goal the client was told failed is never applied later.
  queue_.erase(std::remove(queue_.begin(), queue_.end(), p), queue_.end());
  return {GoalOutcome::Kind::Unanswered, "the daemon did not decide within " + std::to_string(timeout_s) + " s"};
}

void GoalInbox::drain(const Decide& decide) {
  std::unique_lock<std::mutex> lock(m_);
  while (!queue_.empty()) {
    std::shared_ptr<Pending> p = queue_.front();
    queue_.pop_front();
    // Decided under the lock: a waiter that times out meanwhile finds it decided.
    p->outcome = decide(p->agent_id, p->goal);
    p->decided = true;
  }
  lock.unlock();
  decided_.notify_all();
}

void GoalInbox::close() {
  std::lock_guard<std::mutex> lock(m_);
  closed_ = true;
  for (auto& p : queue_) {
    p->outcome = {GoalOutcome::Kind::Unanswered, "the daemon is stopping"};
    p->decided = true;
  }
  queue_.clear();
  decided_.notify_all();
}

}  // namespace fleet::http
