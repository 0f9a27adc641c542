// fleet_ctl: the operator's command line for a running fleet_daemon over DDS: list
// the agents, send a goal, add, list and cancel tasks, watch statuses and diagnostics,
// print the map.
#include <fastdds/dds/log/Log.hpp>
#include <fastdds/dds/log/StdoutErrConsumer.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <iostream>

#include "ctl_commands.hpp"
#include "ctl_input.hpp"

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

constexpr const char* kFooter =
    "Exit codes: 0 ok; 1 goal or task request rejected by the daemon; 2 bad usage or input (nothing sent); "
    "3 no daemon within --wait, or no answer within --timeout; 4 DDS or credentials failure.\n"
    "Transports come from FASTRTPS_DEFAULT_PROFILES_FILE, as for fleet_daemon "
    "(e.g. deploy/fastdds/local_host.xml).";

/// stdout is for results (tables, JSON): every log line, ours and Fast DDS's, goes to stderr.
void logs_to_stderr() {
  spdlog::set_default_logger(spdlog::stderr_color_mt("fleet_ctl"));
  spdlog::set_pattern("[fleet_ctl] %l %v");
  spdlog::set_level(spdlog::level::warn);
  using eprosima::fastdds::dds::Log;
  auto consumer = std::make_unique<eprosima::fastdds::dds::StdoutErrConsumer>();
  consumer->stderr_threshold(Log::Kind::Info);
  Log::ClearConsumers();
  Log::RegisterConsumer(std::move(consumer));
}

void add_common(CLI::App& app, fleet::ctl::CtlOptions& o) {
  app.add_option("--domain", o.domain, "DDS domain id of the daemon (0-232)")->check(CLI::Range(0, 232))
      ->capture_default_str();
  app.add_option("--wait", o.wait, "Seconds to wait for the daemon")->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--capacity", o.capacity, "Agents the fleet is sized for (as fleet_daemon --capacity)")
      ->check(CLI::Range(1, fleet::dds::kMaxCapacity))->capture_default_str();
  app.add_option("--security", o.security.dir,
                 "DDS Security: the fleet's credentials (make-fleet-pki.sh OUT, with --operators ctl); off when unset");
  o.security.identity = "operator-ctl";
  app.add_option("--identity", o.security.identity, "Identity under DIR/identities to present")
      ->capture_default_str();
}
}  // namespace

int main(int argc, char** argv) {
  using namespace fleet::ctl;
  CLI::App app{"fleet_ctl: the operator's command line for a fleet daemon over DDS"};
  app.footer(kFooter);
  app.require_subcommand(1);
  app.fallthrough();  // common options may follow the subcommand
  CtlOptions o;
  add_common(app, o);
  bool json = false, all = false;
  GoalArgs goal;
  WatchArgs watch;
  CLI::App* agents = app.add_subcommand("agents", "List the agents the daemon serves: mode, position, goal, reason");
  agents->add_flag("--json", json, "A JSON array instead of a table");
  agents->add_flag("--all", all, "Also the ids the daemon rejected (unknown ids, a full fleet)");
  CLI::App* go = app.add_subcommand("goal", "Send agent ID to (X, Y) and print the daemon's answer");
  go->add_option("ID", goal.id, "Agent id")->required();
  go->add_option("X", goal.x, "Goal x, metres")->required();
  go->add_option("Y", goal.y, "Goal y, metres")->required();
  go->add_option("--timeout", goal.timeout, "Seconds to wait for the answer once the daemon is found")
      ->check(CLI::PositiveNumber)->capture_default_str();
  CLI::App* watching = app.add_subcommand("watch", "Stream status and diagnostics changes until Ctrl-C");
  watching->add_flag("--json", watch.json, "JSON lines even on a terminal");
  watching->add_option("--count", watch.count, "Exit after N lines (or redraws)");
  watching->add_option("--interval", watch.interval, "Seconds between diagnostics lines")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  TaskAddArgs task;
  std::string cancel_id;
  double cancel_timeout = 5.0;
  CLI::App* tasks = app.add_subcommand("task", "Tasks: ordered stops an agent visits (docs/operations.md, \"Tasks\")");
  tasks->require_subcommand(1);
  CLI::App* task_add = tasks->add_subcommand("add", "Queue a task and print the daemon's answer");
  task_add->add_option("--stop", task.stops, "A stop X,Y or X,Y,DWELL (metres, metres, seconds); repeat in order")
      ->required()->take_all();
  task_add->add_option("--id", task.id, "Task id (default: made up, printed in the answer)");
  task_add->add_option("--agent", task.agent, "The agent that must do it (default: the nearest free one)");
  task_add->add_option("--priority", task.priority, "Higher first")->capture_default_str();
  task_add->add_flag("--repeat", task.repeat, "A patrol: after the last stop, the first again, until cancelled");
  task_add->add_option("--timeout", task.timeout, "Seconds to wait for the answer once the daemon is found")
      ->check(CLI::PositiveNumber)->capture_default_str();
  CLI::App* task_list = tasks->add_subcommand("list", "Every task the daemon holds: state, agent, stop, reason");
  task_list->add_flag("--json", json, "A JSON array instead of a table");
  CLI::App* task_cancel = tasks->add_subcommand("cancel", "Cancel a queued or active task");
  task_cancel->add_option("ID", cancel_id, "Task id")->required();
  task_cancel->add_option("--timeout", cancel_timeout, "Seconds to wait for the answer once the daemon is found")
      ->check(CLI::PositiveNumber)->capture_default_str();
  CLI::App* world = app.add_subcommand("world", "Print the map the daemon serves: bounds and walls");
  world->add_flag("--json", json, "JSON instead of text");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitUsage;  // --help is not an error
  }
  std::signal(SIGINT, on_signal);  // watch ends cleanly; the other commands stop waiting
  std::signal(SIGTERM, on_signal);
  try {
    logs_to_stderr();
    if (agents->parsed()) return run_agents(o, json, all, g_stop);
    if (go->parsed()) return run_goal(o, goal, g_stop);
    if (watching->parsed()) return run_watch(o, watch, g_stop);
    if (task_add->parsed()) return run_task_add(o, task, g_stop);
    if (task_list->parsed()) return run_task_list(o, json, g_stop);
    if (task_cancel->parsed()) return run_task_cancel(o, cancel_id, cancel_timeout, g_stop);
    return run_world(o, json, g_stop);
  } catch (const UsageError& e) {
    std::cerr << "fleet_ctl: " << e.what() << "\n";
    return kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "fleet_ctl: " << e.what() << "\n";
    return kExitFailure;
  }
}
