#pragma once
// The daemon's live web view (--http): the page's snapshot, the inbox of goals
// from the page, the figures /metrics serves, and the HTTP server, built from the
// command-line options.
#include <memory>
#include <string>

#include "fleet/http/goal_inbox.hpp"
#include "fleet/http/live_view.hpp"
#include "fleet/http/view_server.hpp"
#include "FleetMsgs.h"
#include "fleet/scenario/scenario.hpp"

namespace fleet {

struct WebViewOptions {
  std::string listen;      ///< HOST:PORT; empty: no web view
  std::string token_file;  ///< the goal token's file; empty: a random token, printed at start
  std::string tokens_file; ///< "NAME TOKEN" per operator, revocable while running (instead of token_file)
  std::string cert_file;   ///< PEM certificate (chain) for HTTPS; empty: plain HTTP
  std::string key_file;    ///< its unencrypted PEM key
  std::string assets_dir;  ///< the page's files; empty: installed, else the source tree's
  std::string runs_dir;    ///< recorded runs to replay; empty: none
  bool enabled() const { return !listen.empty(); }
};

class DaemonWebView {
 public:
  /// Starts serving; throws std::runtime_error (or invalid_argument) naming what is wrong:
  /// the address, the token file, the page's directory.
  DaemonWebView(const Scenario& scenario, const WebViewOptions& options);

  http::LiveView& view() { return view_; }
  http::GoalInbox& goals() { return goals_; }
  http::MetricsBoard& metrics() { return metrics_; }
  http::TaskInbox& tasks() { return tasks_; }
  /// Requests refused so far (no token, a wrong or revoked one, an unusable tokens file).
  std::uint64_t refused_requests() const { return server_->refusals().total(); }

 private:
  http::LiveView view_;
  http::GoalInbox goals_;
  http::MetricsBoard metrics_;
  http::TaskInbox tasks_{64, "task requests"};
  std::unique_ptr<http::ViewServer> server_;  ///< last: stops before the view and inbox go
};

/// A tick's diagnostics sample as the view shows it.
http::DiagnosticsView diagnostics_view(const msg::TickDiagnostics& d, bool lockstep, bool secured);

/// Throws (naming the option and the file) when the web options cannot work: the
/// address, a token file, the tokens file, the certificate and its key.
void check_web_options(const WebViewOptions& options);

/// The token in `path`: its first line, without surrounding blanks; throws naming
/// the file when it is missing, unreadable, empty or shorter than 16 characters.
std::string read_token_file(const std::string& path);

}  // namespace fleet
