#pragma once
// The daemon's live web view (docs/operations.md): the page's static files, a JSON
// API under /api/, server-sent events a few times a second, goals and tasks from the
// page, and, given a MetricsBoard, /metrics for Prometheus. Reading is open; sending a
// goal or a task, or cancelling one, needs an operator's token ("Authorization: Bearer
// TOKEN"); refusals are logged (rate-limited) and counted. Plain HTTP, or HTTPS given a
// certificate and its key. Binds to loopback unless told otherwise.
#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "fleet/http/goal_inbox.hpp"
#include "fleet/http/live_view.hpp"
#include "fleet/http/metrics.hpp"
#include "fleet/http/operator_tokens.hpp"
#include "fleet/http/refusal_log.hpp"
#include "fleet/http/run_library.hpp"
#include "fleet/http/task_inbox.hpp"

namespace httplib {
class Server;
struct Request;
struct Response;
}

namespace fleet::http {

struct ViewServerOptions {
  std::string host = "127.0.0.1";
  int port = 8080;              ///< 0: any free port (see ViewServer::port)
  std::string token;            ///< the one operator's token (when no tokens_file)
  std::string operator_name = "operator";  ///< whose `token` it is, for the log
  std::string tokens_file;      ///< "NAME TOKEN" per operator, read again at every request
  std::string cert_file;        ///< PEM certificate (chain): HTTPS; empty: plain HTTP
  std::string key_file;         ///< its unencrypted PEM private key
  std::function<void(const std::string&)> warn;  ///< refusals and an unusable tokens file
  std::function<void(const std::string&)> info;  ///< who sent what; tokens file changes
  double refusal_log_interval_s = 10.0;          ///< least time between two lines of one address and kind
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

/// Throws std::runtime_error naming the file and what is wrong unless `cert_file` holds
/// a PEM certificate valid now and `key_file` its unencrypted PEM key (both empty: fine,
/// plain HTTP; one of them: an error).
void check_tls_files(const std::string& cert_file, const std::string& key_file);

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
  bool https() const { return !o_.cert_file.empty(); }
  const RefusalLog& refusals() const { return refusals_; }

 private:
  void routes();
  void route_goal();
  void route_events();
  void route_runs();
  void route_tasks();
  /// "web view: operator 'NAME' (ADDRESS): OUTCOME" to the info log: who did what.
  void log_action(const std::string& who, const httplib::Request& req, const std::string& outcome) const;
  /// The operator a request speaks for; false (the 401 sent, the refusal logged) when none.
  bool authorize(const httplib::Request& req, httplib::Response& res, const std::string& what, std::string& who);

  LiveView& view_;
  GoalInbox& goals_;
  const MetricsBoard* metrics_;
  TaskInbox* tasks_;
  ViewServerOptions o_;
  RunLibrary runs_;
  std::unique_ptr<OperatorTokens> tokens_;
  RefusalLog refusals_;
  std::unique_ptr<httplib::Server> server_;
  std::thread thread_;
  int port_ = 0;
  std::atomic<int> streams_{0};
};

}  // namespace fleet::http
