// fleet_ctl task add | list | cancel (docs/operations.md, "Tasks").
#include <unistd.h>

#include <chrono>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>

#include "ctl_commands.hpp"
#include "ctl_format.hpp"
#include "ctl_input.hpp"
#include "fleet/dds/convert.hpp"
#include "fleet/dds/task_json.hpp"

namespace fleet::ctl {

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

/// Task statuses are transient-local: a moment after the match, the stored ones are in.
constexpr double kListGather = 1.0;

/// "X,Y" or "X,Y,DWELL": metres, metres, seconds.
msg::TaskStop parse_stop(const std::string& text, std::size_t n) {
  std::vector<std::string> parts;
  std::stringstream ss(text);
  for (std::string p; std::getline(ss, p, ',');) parts.push_back(p);
  const std::string name = "--stop " + std::to_string(n);
  if (parts.size() < 2 || parts.size() > 3)
    throw UsageError(name + " must be X,Y or X,Y,DWELL (metres, metres, seconds), not '" + text + "'");
  msg::TaskStop s;
  s.position().x(parse_coordinate(name + " X", parts[0]));
  s.position().y(parse_coordinate(name + " Y", parts[1]));
  s.dwell(parts.size() == 3 ? parse_coordinate(name + " DWELL", parts[2]) : 0.0);
  if (s.dwell() < 0.0) throw UsageError(name + " DWELL must be >= 0 s, not '" + parts[2] + "'");
  return s;
}

std::string requester_name(std::uint32_t request_id) {
  char host[64] = {0};
  gethostname(host, sizeof host - 1);
  std::ostringstream os;
  os << "fleet_ctl@" << host << "/" << getpid() << "/" << std::hex << request_id;
  return os.str();
}

/// Sends one request and waits for its reply: prints the reason, exit 0 accepted,
/// 1 rejected, 3 no answer.
int request(const CtlOptions& o, msg::TaskRequest req, double timeout, const std::atomic<bool>& stop) {
  req.request_id(fresh_request_id());
  req.requester(requester_name(req.request_id()));
  return with_view(o, stop, [&](FleetView& view) {
    if (!found_daemon(view, o)) return kExitNoAnswer;
    const Clock::time_point start = Clock::now();
    dds::Writer<msg::TaskRequest> writer = view.participant().task_request_writer();
    dds::Reader<msg::TaskReply> replies = view.participant().task_reply_reader();
    // Both ways matched first: requests and replies are volatile, so a reply sent
    // before our reader matched would be lost.
    while (writer.matched() < 1 || replies.matched() < 1) {
      if (view.stopped() || since(start) >= timeout) {
        std::cerr << "fleet_ctl: the daemon did not match the task topics within " << timeout
                  << " s (a daemon older than the task API?)\n";
        return kExitNoAnswer;
      }
      view.wait(0.01);
    }
    if (!writer.write(req)) throw std::runtime_error("the task request could not be written");
    msg::TaskReply reply;
    while (!stop && since(start) < timeout) {
      while (replies.take(reply)) {
        if (reply.requester() != req.requester() || reply.request_id() != req.request_id()) continue;
        std::cout << reply.reason() << "\n";
        return reply.accepted() ? kExitOk : kExitRejected;
      }
      replies.wait(0.05);
    }
    std::cerr << "fleet_ctl: no answer from the daemon to task request " << req.request_id() << " within " << timeout
              << " s\n";
    return kExitNoAnswer;
  });
}

std::string fmt_time(double s) {
  if (s < 0.0) return "-";
  std::ostringstream os;
  os << std::fixed << std::setprecision(1) << s;
  return os.str();
}
}  // namespace

int run_task_add(const CtlOptions& o, const TaskAddArgs& a, const std::atomic<bool>& stop) {
  if (a.stops.empty()) throw UsageError("a task needs at least one --stop X,Y[,DWELL]");
  if (a.stops.size() > 100) throw UsageError("a task has at most 100 stops");
  msg::TaskRequest req;
  req.action(msg::TASK_ADD);
  for (std::size_t k = 0; k < a.stops.size(); ++k) req.stops().push_back(parse_stop(a.stops[k], k + 1));
  if (!a.agent.empty()) check_agent_id(a.agent);
  std::string id = a.id;
  if (id.empty()) {
    std::ostringstream os;
    os << "task-" << std::hex << fresh_request_id();
    id = os.str();
  }
  if (id.size() > dds::kMaxAgentIdLength)
    throw UsageError("--id must be 1-" + std::to_string(dds::kMaxAgentIdLength) + " bytes long");
  req.task_id(id);
  req.repeat(a.repeat);
  req.priority(a.priority);
  req.agent_id(a.agent);
  return request(o, req, a.timeout, stop);
}

int run_task_cancel(const CtlOptions& o, const std::string& id, double timeout, const std::atomic<bool>& stop) {
  if (id.empty() || id.size() > dds::kMaxAgentIdLength)
    throw UsageError("ID must be 1-" + std::to_string(dds::kMaxAgentIdLength) + " bytes long");
  msg::TaskRequest req;
  req.action(msg::TASK_CANCEL);
  req.task_id(id);
  return request(o, req, timeout, stop);
}

int run_task_list(const CtlOptions& o, bool json, const std::atomic<bool>& stop) {
  return with_view(o, stop, [&](FleetView& view) {
    if (!found_daemon(view, o)) return kExitNoAnswer;
    dds::Reader<msg::TaskStatus> reader = view.participant().task_status_reader();
    const Clock::time_point start = Clock::now();
    while (reader.matched() < 1 && since(start) < o.wait && !view.stopped()) view.wait(0.01);
    std::map<std::string, msg::TaskStatus> tasks;
    const Clock::time_point matched = Clock::now();
    msg::TaskStatus s;
    while (since(matched) < kListGather && !view.stopped()) {
      while (reader.take(s)) tasks[s.task_id()] = s;
      reader.wait(0.05);
    }
    while (reader.take(s)) tasks[s.task_id()] = s;
    std::vector<const msg::TaskStatus*> rows;
    for (const auto& [id, t] : tasks) rows.push_back(&t);
    std::stable_sort(rows.begin(), rows.end(),
                     [](const msg::TaskStatus* a, const msg::TaskStatus* b) { return a->accepted_at() < b->accepted_at(); });
    if (json) {
      std::vector<msg::TaskStatus> sorted;
      for (const msg::TaskStatus* t : rows) sorted.push_back(*t);
      std::cout << dds::task_statuses_json(sorted) << "\n";
      return kExitOk;
    }
    std::ostringstream os;
    os << std::left << std::setw(16) << "TASK" << std::setw(11) << "STATE" << std::setw(12) << "AGENT" << std::setw(8)
       << "STOP" << std::setw(18) << "TARGET" << std::setw(6) << "LAPS" << std::setw(10) << "ACCEPTED" << std::setw(10)
       << "FINISHED"
       << "REASON\n";
    for (const msg::TaskStatus* t : rows) {
      const std::string stop_col = std::to_string(t->stop() + 1) + "/" + std::to_string(t->stops());
      os << std::setw(16) << t->task_id() << std::setw(11)
         << (dds::task_state_name(t->state()) + (t->stalled() ? "!" : "")) << std::setw(12)
         << (t->agent_id().empty() ? "-" : t->agent_id()) << std::setw(8) << stop_col << std::setw(18)
         << text_point(t->target()) << std::setw(6) << t->laps() << std::setw(10) << fmt_time(t->accepted_at())
         << std::setw(10) << fmt_time(t->finished_at()) << t->reason() << "\n";
    }
    os << rows.size() << " task" << (rows.size() == 1 ? "" : "s") << "\n";
    std::cout << os.str();
    return kExitOk;
  });
}

}  // namespace fleet::ctl
