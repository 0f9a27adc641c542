// The text GET /metrics serves: Prometheus's exposition format, checked line by line,
// and served by the view server beside the API.
#include "fleet/http/metrics.hpp"
#include "fleet/http/view_server.hpp"  // first of the httplib users: its macros trip Eigen

#include <gtest/gtest.h>
#include <httplib.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fleet::http {
namespace {

bool has_line(const std::string& text, const std::string& line) {
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);)
    if (l == line) return true;
  return false;
}

TEST(Histogram, CountsCumulativelyAndIgnoresWhatIsNotANumber) {
  Histogram h({0.001, 0.01, 0.1});
  for (const double v : {0.0005, 0.001, 0.002, 0.05, 3.0, std::nan("")}) h.observe(v);
  EXPECT_EQ(h.cumulative(), (std::vector<std::uint64_t>{2, 3, 4, 5}));  // le is inclusive; the last is +Inf
  EXPECT_EQ(h.count(), 5u);
  EXPECT_DOUBLE_EQ(h.sum(), 0.0005 + 0.001 + 0.002 + 0.05 + 3.0);
}

TEST(PrometheusText, EveryFigureHasItsHelpTypeAndValue) {
  DaemonMetrics m;
  m.name = "fleet_daemon@host-a";
  m.world = "door\"way\\1\n";
  m.domain = 14;
  m.journal = true;
  m.ticks = 120;
  m.overruns = 2;
  m.on_time_ratio = 0.975;
  m.agents_served = 8;
  m.qp_fast = 40;
  m.qp_ipopt = 3;
  m.journal_writes = 1;
  m.compute_seconds.observe(0.0004);
  m.compute_seconds.observe(0.03);
  const std::string t = prometheus_text(m);
  EXPECT_TRUE(has_line(t, "# TYPE fleet_ticks_total counter")) << t;
  EXPECT_TRUE(has_line(t, "fleet_ticks_total 120")) << t;
  EXPECT_TRUE(has_line(t, "fleet_overruns_total 2")) << t;
  EXPECT_TRUE(has_line(t, "# TYPE fleet_on_time_ratio gauge")) << t;
  EXPECT_TRUE(has_line(t, "fleet_on_time_ratio 0.975")) << t;
  EXPECT_TRUE(has_line(t, "fleet_agents_served 8")) << t;
  EXPECT_TRUE(has_line(t, "fleet_qp_components_total{path=\"fast\"} 40")) << t;
  EXPECT_TRUE(has_line(t, "fleet_qp_components_total{path=\"ipopt\"} 3")) << t;
  EXPECT_TRUE(has_line(t, "fleet_goal_journal_writes_total 1")) << t;
  // Label values escaped as the format says: \\, \" and \n.
  EXPECT_TRUE(has_line(t, "fleet_daemon_info{daemon=\"fleet_daemon@host-a\",role=\"primary\",world=\"door\\\"way\\\\1\\n\",domain=\"14\","
                          "mode=\"real-time\",secured=\"false\",journal=\"true\"} 1"))
      << t;
  EXPECT_TRUE(has_line(t, "# TYPE fleet_tick_compute_seconds histogram")) << t;
  EXPECT_TRUE(has_line(t, "fleet_tick_compute_seconds_bucket{le=\"0.0005\"} 1")) << t;
  EXPECT_TRUE(has_line(t, "fleet_tick_compute_seconds_bucket{le=\"0.02\"} 1")) << t;
  EXPECT_TRUE(has_line(t, "fleet_tick_compute_seconds_bucket{le=\"0.05\"} 2")) << t;
  EXPECT_TRUE(has_line(t, "fleet_tick_compute_seconds_bucket{le=\"+Inf\"} 2")) << t;
  EXPECT_TRUE(has_line(t, "fleet_tick_compute_seconds_count 2")) << t;
  EXPECT_TRUE(has_line(t, "fleet_tick_compute_seconds_sum 0.0304")) << t;
  // Every sample line belongs to a metric declared before it, and ends with a value.
  std::istringstream in(t);
  std::string declared;
  for (std::string l; std::getline(in, l);) {
    if (l.rfind("# TYPE ", 0) == 0) declared = l.substr(7, l.find(' ', 7) - 7);
    if (l.empty() || l[0] == '#') continue;
    EXPECT_EQ(l.rfind(declared, 0), 0u) << l << " is not of " << declared;
    EXPECT_NE(l.find_last_of(' '), std::string::npos) << l;
  }
  EXPECT_EQ(t.back(), '\n');
}

TEST(PrometheusText, IsServedAtSlashMetricsWithItsContentType) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("fleet_metrics_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "index.html") << "<html></html>";
  LiveView view("{}");
  GoalInbox goals;
  MetricsBoard board;
  board.update([](DaemonMetrics& m) { m.ticks = 7; });
  ViewServerOptions o;
  o.port = 0;
  o.token = "0123456789abcdef0123";
  o.assets_dir = dir.string();
  {
    ViewServer server(view, goals, o, &board);
    httplib::Client c("127.0.0.1", server.port());
    auto r = c.Get("/metrics");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200);
    EXPECT_EQ(r->get_header_value("Content-Type"), "text/plain; version=0.0.4; charset=utf-8");
    EXPECT_TRUE(has_line(r->body, "fleet_ticks_total 7")) << r->body;
    board.update([](DaemonMetrics& m) { m.ticks = 8; });
    EXPECT_TRUE(has_line(c.Get("/metrics")->body, "fleet_ticks_total 8"));
  }
  {
    ViewServer server(view, goals, o);  // no board: no /metrics
    httplib::Client c("127.0.0.1", server.port());
    EXPECT_EQ(c.Get("/metrics")->status, 404);
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace fleet::http
