#include "fleet/http/view_server.hpp"

#include <httplib.h>
#include <sys/socket.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <random>
#include <stdexcept>

#include "tls_files.hpp"

namespace fleet::http {
namespace {

constexpr std::size_t kMaxAgentId = 256;  // the wire's limit is lower; the daemon names which

void reply_json(httplib::Response& res, int status, const nlohmann::json& body) {
  res.status = status;
  res.set_content(body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace), "application/json");
}

void reply_goal(httplib::Response& res, int status, bool accepted, const std::string& reason) {
  reply_json(res, status, {{"accepted", accepted}, {"reason", reason}});
}

std::string bearer(const httplib::Request& req) {
  const std::string h = req.get_header_value("Authorization");
  const std::string scheme = "Bearer ";
  return h.compare(0, scheme.size(), scheme) == 0 ? h.substr(scheme.size()) : std::string();
}

// The value of field `name` of a goal body as metres, or an error saying what it is.
bool coordinate(const nlohmann::json& body, const char* name, double& out, std::string& error) {
  const auto it = body.find(name);
  if (it == body.end()) {
    error = std::string("'") + name + "' is missing (metres, world frame)";
    return false;
  }
  if (!it->is_number()) {
    std::string got = it->dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    if (got.size() > 40) got = got.substr(0, 40) + "...";
    error = std::string("'") + name + "' must be a number (metres), got " + got;
    return false;
  }
  out = it->get<double>();
  if (!std::isfinite(out)) {
    error = std::string("'") + name + "' is not finite";
    return false;
  }
  return true;
}

/// A task body's stops: [[x, y], [x, y, dwell], ...] (m, m, s), 1 to 100 of them.
bool stops_of(const nlohmann::json& body, std::vector<TaskStop>& out, std::string& error) {
  const auto it = body.find("stops");
  if (it == body.end() || !it->is_array() || it->empty() || it->size() > 100) {
    error = "'stops' must be an array of 1 to 100 stops [x, y] or [x, y, dwell] (metres, seconds)";
    return false;
  }
  for (std::size_t k = 0; k < it->size(); ++k) {
    const nlohmann::json& s = (*it)[k];
    const std::string name = "stop " + std::to_string(k + 1);
    if (!s.is_array() || s.size() < 2 || s.size() > 3) {
      error = name + " must be [x, y] or [x, y, dwell]";
      return false;
    }
    double v[3] = {0.0, 0.0, 0.0};
    for (std::size_t c = 0; c < s.size(); ++c) {
      if (!s[c].is_number() || !std::isfinite(s[c].get<double>())) {
        error = name + ": " + (c == 2 ? "dwell" : c == 0 ? "x" : "y") + " must be a finite number";
        return false;
      }
      v[c] = s[c].get<double>();
    }
    out.push_back({Vec2(v[0], v[1]), v[2]});
  }
  return true;
}

int status_of(TaskOutcome::Kind k) {
  switch (k) {
    case TaskOutcome::Kind::Accepted: return 200;
    case TaskOutcome::Kind::Rejected: return 422;
    case TaskOutcome::Kind::Unanswered: return 504;
  }
  return 500;
}

int status_of(GoalOutcome::Kind k) {
  switch (k) {
    case GoalOutcome::Kind::Accepted: return 200;
    case GoalOutcome::Kind::Rejected: return 422;
    case GoalOutcome::Kind::UnknownAgent: return 404;
    case GoalOutcome::Kind::Unanswered: return 504;
  }
  return 500;
}

}  // namespace

void parse_listen_address(const std::string& text, std::string& host, int& port) {
  const auto colon = text.rfind(':');
  host = colon == std::string::npos ? "127.0.0.1" : text.substr(0, colon);
  if (host.empty()) host = "127.0.0.1";
  const std::string p = colon == std::string::npos ? text : text.substr(colon + 1);
  std::size_t used = 0;
  long v = -1;
  try {
    v = std::stol(p, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (p.empty() || used != p.size() || v < 0 || v > 65535)
    throw std::invalid_argument("--http '" + text + "': expected HOST:PORT with a port of 0-65535");
  port = static_cast<int>(v);
}

std::string random_token() {
  std::random_device rd;
  std::string t;
  char buf[9];
  for (int i = 0; i < 4; ++i) {
    std::snprintf(buf, sizeof buf, "%08x", static_cast<unsigned>(rd()));
    t += buf;
  }
  return t;
}

ViewServer::ViewServer(LiveView& view, GoalInbox& goals, ViewServerOptions options, const MetricsBoard* metrics,
                       TaskInbox* tasks)
    : view_(view),
      goals_(goals),
      metrics_(metrics),
      tasks_(tasks),
      o_(std::move(options)),
      runs_(o_.runs_dir),
      tokens_(o_.tokens_file.empty() ? OperatorTokens::fixed(o_.operator_name, o_.token)
                                     : OperatorTokens::from_file(o_.tokens_file)),
      refusals_(o_.warn, o_.refusal_log_interval_s) {
  if (o_.tokens_file.empty() && o_.token.empty()) throw std::invalid_argument("the web view needs a token");
  check_tls_files(o_.cert_file, o_.key_file);
  if (o_.cert_file.empty()) {
    server_ = std::make_unique<httplib::Server>();
  } else {
    std::string error;
    auto tls = std::make_unique<httplib::SSLServer>([this, &error](SSL_CTX& ctx) {
      return setup_tls_server(ctx, o_.cert_file, o_.key_file, error);
    });
    if (!tls->is_valid())
      throw std::runtime_error("web view: cannot serve HTTPS: " + (error.empty() ? "no TLS context" : error));
    server_ = std::move(tls);
  }
  const std::size_t workers = static_cast<std::size_t>(o_.max_streams) + 32;
  server_->new_task_queue = [workers] { return new httplib::ThreadPool(workers); };
  server_->set_payload_max_length(o_.max_body);
  // The page loads nothing from elsewhere and runs no inline code: say so to the browser.
  server_->set_default_headers({{"Content-Security-Policy",
                                 "default-src 'self'; img-src 'self' data:; style-src 'self'; script-src 'self'; "
                                 "connect-src 'self'; frame-ancestors 'none'"},
                                {"X-Content-Type-Options", "nosniff"}});
  server_->set_read_timeout(5, 0);
  server_->set_write_timeout(5, 0);
  routes();
  // httplib's default socket options set SO_REUSEPORT: a second daemon on the same
  // port would then share it silently. SO_REUSEADDR only (a restart is not held up by
  // the old socket's TIME_WAIT), and the socket is kept to widen its backlog below.
  int listener = -1;
  server_->set_socket_options([&listener](socket_t sock) {
    int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    listener = sock;
  });
  port_ = o_.port == 0 ? server_->bind_to_any_port(o_.host) : (server_->bind_to_port(o_.host, o_.port) ? o_.port : -1);
  if (port_ < 0)
    throw std::runtime_error("web view: cannot listen on " + o_.host + ":" + std::to_string(o_.port) +
                             " (address in use, or not an address of this host)");
  // Debian's cpp-httplib listens with a backlog of 5: a hundred pages opening at once
  // lost SYNs and waited for TCP's retries (1, 3, 7 s). Listening again widens it.
  if (listener >= 0) ::listen(listener, SOMAXCONN);
  thread_ = std::thread([this] { server_->listen_after_bind(); });
}

ViewServer::~ViewServer() {
  view_.close();  // ends the event streams
  goals_.close();
  if (tasks_) tasks_->close();
  server_->stop();
  if (thread_.joinable()) thread_.join();
}

std::string ViewServer::url() const {
  return (https() ? "https://" : "http://") + o_.host + ":" + std::to_string(port_) + "/";
}

void ViewServer::routes() {
  auto& s = *server_;
  if (!o_.assets_dir.empty() && !s.set_mount_point("/", o_.assets_dir))
    throw std::runtime_error("web view: the page's files are not in " + o_.assets_dir + " (--http-assets)");
  s.Get("/api/world", [this](const httplib::Request&, httplib::Response& res) {
    res.set_content(view_.world(), "application/json");
  });
  s.Get("/api/agents", [this](const httplib::Request&, httplib::Response& res) {
    res.set_content(view_.latest()->agents(), "application/json");
  });
  s.Get("/api/diagnostics", [this](const httplib::Request&, httplib::Response& res) {
    res.set_content(view_.latest()->diagnostics(), "application/json");
  });
  if (metrics_)
    s.Get("/metrics", [this](const httplib::Request&, httplib::Response& res) {
      res.set_content(metrics_->text() + refusals_.prometheus(), "text/plain; version=0.0.4; charset=utf-8");
    });
  route_events();
  route_goal();
  route_tasks();
  route_runs();
  s.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
    if (!res.body.empty()) return;
    const std::string what = res.status == 413 ? "the request body is too large"
                             : res.status == 404 ? "no such resource: " + req.path
                                                 : "HTTP " + std::to_string(res.status);
    if (req.path.rfind("/api/", 0) == 0)
      reply_json(res, res.status, {{"accepted", false}, {"reason", what}, {"error", what}});
    else
      res.set_content(what + "\n", "text/plain");
  });
}

void ViewServer::route_events() {
  server_->Get("/api/events", [this](const httplib::Request&, httplib::Response& res) {
    if (streams_.fetch_add(1) >= o_.max_streams) {
      --streams_;
      reply_json(res, 503, {{"error", std::to_string(o_.max_streams) + " event streams are open already"}});
      return;
    }
    res.set_header("Cache-Control", "no-cache");
    res.set_chunked_content_provider(
        "text/event-stream",
        [this, seen = std::uint64_t{0}](std::size_t, httplib::DataSink& sink) mutable {
          const auto snap = view_.wait_newer(seen, 1.0);
          if (view_.closed()) {
            sink.done();
            return true;
          }
          // A ping when nothing changed (the daemon waits for its agents, or stalls): the page
          // sees the stream is alive, and a client that went away is noticed by the failed write.
          static const std::string idle = "event: ping\ndata: {}\n\n";
          const std::string& text = snap->version() > seen ? snap->event() : idle;
          seen = snap->version();
          return sink.write(text.data(), text.size());
        },
        [this](bool) { --streams_; });
  });
}

void ViewServer::route_goal() {
  server_->Post("/api/goal", [this](const httplib::Request& req, httplib::Response& res) {
    std::string who;
    if (!authorize(req, res, "sending a goal", who)) return;
    const auto body = nlohmann::json::parse(req.body, nullptr, false);
    if (body.is_discarded() || !body.is_object())
      return reply_goal(res, 400, false, R"(the body must be a JSON object {"agent": ID, "x": metres, "y": metres})");
    const auto agent = body.find("agent");
    if (agent == body.end() || !agent->is_string() || agent->get_ref<const std::string&>().empty() ||
        agent->get_ref<const std::string&>().size() > kMaxAgentId)
      return reply_goal(res, 400, false, "'agent' must be an agent id (a non-empty string)");
    double x = 0.0, y = 0.0;
    std::string error;
    if (!coordinate(body, "x", x, error) || !coordinate(body, "y", y, error)) return reply_goal(res, 400, false, error);
    const GoalOutcome out = goals_.submit(agent->get<std::string>(), Vec2(x, y), o_.goal_timeout_s);
    log_action(who, req, out.reason);
    reply_goal(res, status_of(out.kind), out.kind == GoalOutcome::Kind::Accepted, out.reason);
  });
}

void ViewServer::route_tasks() {
  // Refused before anything reaches the daemon: no inbox, no or a wrong token.
  auto refused = [this](const httplib::Request& req, httplib::Response& res, std::string& who) {
    if (!tasks_) return reply_goal(res, 404, false, "this daemon takes no tasks"), true;
    return !authorize(req, res, "tasks", who);
  };
  server_->Get("/api/tasks", [this](const httplib::Request&, httplib::Response& res) {
    if (!tasks_) return reply_goal(res, 404, false, "this daemon takes no tasks");
    const TaskOutcome out = tasks_->submit({TaskCall::Kind::List, {}, ""}, o_.goal_timeout_s);
    if (out.kind != TaskOutcome::Kind::Accepted) return reply_goal(res, 504, false, out.reason);
    res.set_content(out.list_json, "application/json");
  });
  server_->Post("/api/tasks", [this, refused](const httplib::Request& req, httplib::Response& res) {
    std::string who;
    if (refused(req, res, who)) return;
    const auto body = nlohmann::json::parse(req.body, nullptr, false);
    if (body.is_discarded() || !body.is_object())
      return reply_goal(res, 400, false,
                        R"(the body must be a JSON object {"stops": [[x, y, dwell], ...], "id": ..., "agent": ..., )"
                        R"("repeat": false, "priority": 0})");
    TaskCall call;
    call.kind = TaskCall::Kind::Add;
    std::string error;
    if (!stops_of(body, call.task.stops, error)) return reply_goal(res, 400, false, error);
    for (const char* field : {"id", "agent"}) {
      const auto it = body.find(field);
      if (it == body.end()) continue;
      if (!it->is_string() || it->get_ref<const std::string&>().size() > kMaxAgentId)
        return reply_goal(res, 400, false, std::string("'") + field + "' must be a string of at most " +
                                               std::to_string(kMaxAgentId) + " bytes");
      (std::string(field) == "id" ? call.task.id : call.task.agent) = it->get<std::string>();
    }
    if (call.task.id.empty()) call.task.id = "web-" + random_token().substr(0, 8);
    if (const auto it = body.find("repeat"); it != body.end()) {
      if (!it->is_boolean()) return reply_goal(res, 400, false, "'repeat' must be true or false");
      call.task.repeat = it->get<bool>();
    }
    if (const auto it = body.find("priority"); it != body.end()) {
      if (!it->is_number_integer() || it->get<long long>() < -1000000 || it->get<long long>() > 1000000)
        return reply_goal(res, 400, false, "'priority' must be an integer (higher first)");
      call.task.priority = it->get<int>();
    }
    const TaskOutcome out = tasks_->submit(call, o_.goal_timeout_s);
    log_action(who, req, out.reason);
    reply_json(res, status_of(out.kind),
               {{"accepted", out.kind == TaskOutcome::Kind::Accepted}, {"id", call.task.id}, {"reason", out.reason}});
  });
  server_->Post(R"(/api/tasks/([^/]+)/cancel)", [this, refused](const httplib::Request& req, httplib::Response& res) {
    std::string who;
    if (refused(req, res, who)) return;
    const TaskOutcome out = tasks_->submit({TaskCall::Kind::Cancel, {}, req.matches[1]}, o_.goal_timeout_s);
    log_action(who, req, out.reason);
    reply_goal(res, status_of(out.kind), out.kind == TaskOutcome::Kind::Accepted, out.reason);
  });
}

void ViewServer::log_action(const std::string& who, const httplib::Request& req, const std::string& outcome) const {
  if (o_.info) o_.info("web view: operator '" + who + "' (" + req.remote_addr + "): " + outcome);
}

bool ViewServer::authorize(const httplib::Request& req, httplib::Response& res, const std::string& what,
                           std::string& who) {
  const OperatorTokens::Verdict v = tokens_->check(bearer(req));
  if (const std::string change = tokens_->take_change(); !change.empty()) {
    const auto& sink = tokens_->operators() == 0 ? o_.warn : o_.info;
    if (sink) sink("web view: " + change);
  }
  if (v.ok()) {
    who = v.operator_name;
    return true;
  }
  std::string reason = v.reason;
  if (v.refusal == Refusal::NoToken)
    reason = what + " needs an operator's token: header 'Authorization: Bearer TOKEN' (the daemon prints it at start, "
                    "or reads it from --http-token-file or --http-tokens)";
  const double now =
      std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  const std::string logged = v.refusal == Refusal::RevokedToken ? "the revoked token of operator '" + v.operator_name + "'"
                                                                 : v.reason;
  refusals_.refused(v.refusal, req.remote_addr, req.method + " " + req.path, logged, now);
  reply_goal(res, 401, false, reason);
  return false;
}

void ViewServer::route_runs() {
  server_->Get("/api/runs", [this](const httplib::Request&, httplib::Response& res) {
    reply_json(res, 200, {{"runs", runs_.names()}});
  });
  server_->Get(R"(/api/runs/([^/]+)/trajectory\.csv)", [this](const httplib::Request& req, httplib::Response& res) {
    if (const auto text = runs_.trajectory(req.matches[1])) return res.set_content(*text, "text/csv");
    reply_json(res, 404, {{"error", "no recorded run named '" + std::string(req.matches[1]) + "'"}});
  });
  server_->Get(R"(/api/runs/([^/]+)/world\.json)", [this](const httplib::Request& req, httplib::Response& res) {
    if (const auto text = runs_.world(req.matches[1])) return res.set_content(*text, "application/json");
    reply_json(res, 404, {{"error", "no world file for the run '" + std::string(req.matches[1]) + "'"}});
  });
}

}  // namespace fleet::http
