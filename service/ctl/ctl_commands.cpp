#include "ctl_commands.hpp"

#include <chrono>
#include <iostream>

#include "ctl_format.hpp"
#include "ctl_input.hpp"

namespace fleet::ctl {

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

/// Gathering the stored statuses and a state of each agent takes a moment, not more;
/// secured, this tool authenticates with each agent process in turn before its states come.
constexpr double kGatherMax = 1.0;
constexpr double kGatherMaxSecured = 3.0;

enum class Answer { Accepted, Rejected, None };

/// The daemon's answer to request `req` for agent `id`, once its status says it.
Answer answer_of(const FleetView& view, const std::string& id, const std::string& prefix, std::string& reason) {
  const auto it = view.agents().find(id);
  if (it == view.agents().end() || !it->second.status) return Answer::None;
  const std::string& r = it->second.status->reason();
  if (r.compare(0, prefix.size(), prefix) != 0) return Answer::None;
  reason = r;
  return r.compare(prefix.size(), 8, "accepted") == 0 ? Answer::Accepted : Answer::Rejected;
}
}  // namespace

bool found_daemon(FleetView& view, const CtlOptions& o) {
  if (view.wait_for_daemon(o.wait)) return true;
  std::cerr << "fleet_ctl: no fleet daemon on DDS domain " << o.domain << " within " << o.wait
            << " s (is fleet_daemon running with --domain " << o.domain
            << ", with the same FASTRTPS_DEFAULT_PROFILES_FILE and --security?)\n";
  return false;
}

int run_agents(const CtlOptions& o, bool json, bool all, const std::atomic<bool>& stop) {
  return with_view(o, stop, [&](FleetView& view) {
    if (!found_daemon(view, o)) return kExitNoAnswer;
    view.gather(o.security.enabled() ? kGatherMaxSecured : kGatherMax);
    std::cout << (json ? agents_json(view.agents(), all) + "\n" : agents_table(view.agents(), all));
    // Which daemon commands them (a standby takes over under its own name), and whether
    // anyone else could: a secured fleet admits only participants with its credentials,
    // so this tool, which heard the daemon, is secured exactly when the fleet is.
    if (!json && view.diagnostics()) {
      std::string standing_by;
      for (const std::string& s : view.standbys())
        if (s != view.diagnostics()->coordinator()) standing_by += (standing_by.empty() ? "" : ", ") + s;
      std::cout << (view.diagnostics()->commanding() ? "commanded by " : "no daemon commands; heard ")
                << view.diagnostics()->coordinator() << ", tick " << view.diagnostics()->tick()
                << (view.diagnostics()->term() > 1 ? ", term " + std::to_string(view.diagnostics()->term()) : "")
                << (standing_by.empty() ? "" : "; standing by: " + standing_by)
                << (o.security.enabled() ? "; DDS Security on"
                                         : "; DDS Security off: anyone on domain " + std::to_string(o.domain) +
                                               " can command this fleet")
                << "\n";
    }
    return kExitOk;
  });
}

int run_world(const CtlOptions& o, bool json, const std::atomic<bool>& stop) {
  return with_view(o, stop, [&](FleetView& view) {
    if (!found_daemon(view, o)) return kExitNoAnswer;
    const std::optional<msg::World> w = view.world(o.wait);
    if (!w) {
      std::cerr << "fleet_ctl: the daemon sent no map within " << o.wait << " s\n";
      return kExitNoAnswer;
    }
    std::cout << (json ? world_json(*w) + "\n" : world_text(*w));
    return kExitOk;
  });
}

namespace {
/// The request, its input checked before DDS is touched.
msg::GoalRequest goal_request(const GoalArgs& g) {
  check_agent_id(g.id);
  msg::GoalRequest req;
  req.agent_id(g.id);
  req.goal().x(parse_coordinate("X", g.x));
  req.goal().y(parse_coordinate("Y", g.y));
  req.request_id(fresh_request_id());
  return req;
}

/// Waits for the daemon's goal reader (a sample written before it matches is only
/// delivered from the history) and for our status reader (or the answer could be
/// missed behind a newer status).
bool ready_to_send(FleetView& view, const dds::Writer<msg::GoalRequest>& writer, Clock::time_point start,
                   double timeout_s) {
  while (writer.matched() < 1 || !view.statuses_matched()) {
    if (view.stopped() || since(start) >= timeout_s) return false;
    view.take_statuses();  // the stored ones: an unread sample would end every wait at once
    view.wait(0.01);
  }
  return true;
}
}  // namespace

int run_goal(const CtlOptions& o, const GoalArgs& g, const std::atomic<bool>& stop) {
  const msg::GoalRequest req = goal_request(g);
  return with_view(o, stop, [&](FleetView& view) {
    if (!found_daemon(view, o)) return kExitNoAnswer;
    const Clock::time_point start = Clock::now();
    dds::Writer<msg::GoalRequest> writer = view.participant().goal_writer();
    const std::string prefix = "goal request " + std::to_string(req.request_id()) + " ";
    if (ready_to_send(view, writer, start, g.timeout) && !writer.write(req))
      throw std::runtime_error("the goal request could not be written");
    std::string reason;
    // The answer is the proof of delivery: only then may the process (and its writer) go.
    while (!stop && since(start) < g.timeout) {
      view.take_statuses();
      const Answer a = answer_of(view, g.id, prefix, reason);
      if (a != Answer::None) {
        std::cout << reason << "\n";
        return a == Answer::Accepted ? kExitOk : kExitRejected;
      }
      view.wait(0.05);
    }
    std::cerr << "fleet_ctl: no answer from the daemon to " << prefix << "for agent '" << g.id << "' within "
              << g.timeout << " s\n";
    return kExitNoAnswer;
  });
}

}  // namespace fleet::ctl
