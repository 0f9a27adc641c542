#include "web_view.hpp"

#include <spdlog/spdlog.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "fleet/report/world_json.hpp"

namespace fleet {
namespace {

namespace fs = std::filesystem;

// Installed beside the daemon (PREFIX/bin/fleet_daemon, PREFIX/share/fleet/web),
// else the source tree's (a build that was not installed).
std::string default_assets_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "fleet" / "web";
    if (fs::exists(installed / "index.html", ec)) return installed.string();
  }
  return FLEET_WEB_SOURCE_DIR;
}

http::ViewServerOptions server_options(const WebViewOptions& o) {
  http::ViewServerOptions s;
  http::parse_listen_address(o.listen, s.host, s.port);
  s.tokens_file = o.tokens_file;
  if (o.tokens_file.empty()) s.token = o.token_file.empty() ? http::random_token() : read_token_file(o.token_file);
  s.cert_file = o.cert_file;
  s.key_file = o.key_file;
  s.warn = [](const std::string& line) { spdlog::warn("{}", line); };
  s.info = [](const std::string& line) { spdlog::info("{}", line); };
  s.assets_dir = o.assets_dir.empty() ? default_assets_dir() : o.assets_dir;
  if (!fs::exists(fs::path(s.assets_dir) / "index.html"))
    throw std::runtime_error("web view: no index.html in " + s.assets_dir + " (--http-assets)");
  s.runs_dir = o.runs_dir;
  if (!s.runs_dir.empty() && !fs::is_directory(s.runs_dir))
    throw std::runtime_error("web view: --http-runs " + s.runs_dir + " is not a directory");
  return s;
}

}  // namespace

http::DiagnosticsView diagnostics_view(const msg::TickDiagnostics& d, bool lockstep, bool secured) {
  http::DiagnosticsView v;
  v.coordinator = d.coordinator();
  v.tick = d.tick();
  v.period = d.period();
  v.compute_ms = d.compute_ms();
  v.late_ms = d.late_ms();
  v.agents_served = d.agents_served();
  v.stale_agents = d.stale_agents();
  v.qp_components = d.qp_components();
  v.qp_fast = d.qp_fast();
  v.qp_ipopt = d.qp_ipopt();
  v.fallbacks = d.fallbacks();
  v.qp_deferred = d.qp_deferred();
  v.ipopt_ms = d.ipopt_ms();
  v.overruns = d.overruns();
  v.on_time_ratio = d.on_time_ratio();
  v.oldest_state_ms = d.oldest_state_ms();
  v.violations = d.violations();
  v.violations_active = d.violations_active();
  v.tasks_queued = d.tasks_queued();
  v.tasks_active = d.tasks_active();
  v.tasks_stalled = d.tasks_stalled();
  v.tasks_done = d.tasks_done();
  v.refused_participants = d.refused_participants();
  v.refused_endpoints = d.refused_endpoints();
  v.refused_impostor_samples = d.refused_impostor_samples();
  v.refused_web_requests = d.refused_web_requests();
  v.lockstep = lockstep;
  v.secured = secured;
  return v;
}

void check_web_options(const WebViewOptions& o) {
  std::string host;
  int port = 0;
  http::parse_listen_address(o.listen, host, port);
  if (!o.token_file.empty() && !o.tokens_file.empty())
    throw std::invalid_argument("--http-token-file and --http-tokens: give one of them");
  if (!o.token_file.empty()) (void)read_token_file(o.token_file);
  if (!o.tokens_file.empty()) (void)http::OperatorTokens::from_file(o.tokens_file);
  http::check_tls_files(o.cert_file, o.key_file);
}

std::string read_token_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("--http-token-file " + path + ": cannot be read");
  std::string line;
  std::getline(in, line);
  const auto first = line.find_first_not_of(" \t\r");
  const auto last = line.find_last_not_of(" \t\r");
  const std::string token = first == std::string::npos ? std::string() : line.substr(first, last - first + 1);
  if (token.size() < 16)
    throw std::runtime_error("--http-token-file " + path + ": the token (first line) must have 16 characters or more");
  return token;
}

DaemonWebView::DaemonWebView(const Scenario& scenario, const WebViewOptions& options)
    : view_(world_json(scenario, false)) {
  const http::ViewServerOptions o = server_options(options);
  server_ = std::make_unique<http::ViewServer>(view_, goals_, o, &metrics_, &tasks_);
  if (o.host != "127.0.0.1" && o.host != "localhost" && o.host != "::1")
    spdlog::warn("web view listens on {}, not on loopback: anyone who can reach it can watch the fleet{}", o.host,
                 server_->https() ? "" : ", and the tokens travel in clear (give --http-cert and --http-key)");
  if (!options.tokens_file.empty())
    spdlog::info("web view on {} ; goals need an operator's token from {} (read again at every request: delete a "
                 "line to revoke it)",
                 server_->url(), options.tokens_file);
  else if (options.token_file.empty())
    spdlog::info("web view on {} ; goals need the token {} (open {}#token={})", server_->url(), o.token,
                 server_->url(), o.token);
  else
    spdlog::info("web view on {} ; goals need the token in {}", server_->url(), options.token_file);
}

}  // namespace fleet
