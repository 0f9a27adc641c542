#pragma once
// The daemon's live web view (docs/operations.md): the page's static files, a JSON
// API under /api/, server-sent events a few times a second, goals and tasks from the
// page, and, given a MetricsBoard, /metrics for Prometheus. Reading is open; sending a
// goal or a task, or cancelling one, needs the token ("Authorization: Bearer TOKEN"). Binds to loopback unless told
// otherwise.
#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include "fleet/http/goal_inbox.hpp"
#include "fleet/http/live_view.hpp"
#include "fleet/http/metrics.hpp"
#include "fleet/http/run_library.hpp"
#include "fleet/http/task_inbox.hpp"

namespace httplib {
class Server;
}

namespace fleet::http {

struct ViewServerOptions {
  std::string host = "127.0.0.1";
  int port = 8080;              ///< 0: any free port (see ViewServer::port)
  std::string token;            ///< needed to send goals; never empty
  std::string assets_dir;       ///< index.html, app.js, style.css
  std::string runs_dir;         ///< recorded runs to replay; empty: none
  int max_streams = 128;        ///< event streams at once; one more gets 503
  double goal_timeout_s = 3.0;  ///< a goal the daemon has not decided by then: 504
  std::size_t max_body = 4096;  ///< bytes of a request body; more: 413
};

/// "HOST:PORT" (or ":PORT", or "PORT", for 127.0.0.1) into host and port; throws
/// std::invalid_argument naming what is wrong.
void parse_listen_address(const std::string& text, std::string& host, int& port);

/// A random token of 32 hex digits.
std::string random_token();

class ViewServer {
 public:
  /// Binds and starts serving; throws std::runtime_error naming the address when it cannot.
  /// With `metrics` (it must outlive the server), GET /metrics serves them for Prometheus;
  /// with `tasks`, /api/tasks lists, adds and cancels tasks (docs/operations.md, "Tasks").
  ViewServer(LiveView& view, GoalInbox& goals, ViewServerOptions options, const MetricsBoard* metrics = nullptr,
             TaskInbox* tasks = nullptr);
  ~ViewServer();
  ViewServer(const ViewServer&) = delete;
  ViewServer& operator=(const ViewServer&) = delete;

  int port() const { return port_; }
  std::string url() const;
  int open_streams() const { return streams_.load(); }

 private:
  void routes();
  void route_goal();
  void route_events();
  void route_runs();
  void route_tasks();

  LiveView& view_;
  GoalInbox& goals_;
  const MetricsBoard* metrics_;
  TaskInbox* tasks_;
  ViewServerOptions o_;
  RunLibrary runs_;
  std::unique_ptr<httplib::Server> server_;
  std::thread thread_;
  int port_ = 0;
  std::atomic<int> streams_{0};
};

}  // namespace fleet::http
