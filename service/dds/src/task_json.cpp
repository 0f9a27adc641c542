#include "fleet/dds/task_json.hpp"

#include <nlohmann/json.hpp>

#include "fleet/dds/convert.hpp"

namespace fleet::dds {

std::string task_statuses_json(const std::vector<msg::TaskStatus>& tasks) {
  nlohmann::json out = nlohmann::json::array();
  for (const msg::TaskStatus& t : tasks)
    out.push_back({{"id", t.task_id()}, {"state", task_state_name(t.state())}, {"agent", t.agent_id()},
                   {"stop", t.stop() + 1}, {"stops", t.stops()}, {"target", {t.target().x(), t.target().y()}},
                   {"laps", t.laps()}, {"repeat", t.repeat()}, {"priority", t.priority()},
                   {"accepted_at", t.accepted_at()}, {"assigned_at", t.assigned_at()},
                   {"finished_at", t.finished_at()}, {"stalled", t.stalled()}, {"reason", t.reason()}});
  return out.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace fleet::dds
