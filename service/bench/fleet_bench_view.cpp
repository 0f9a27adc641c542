// fleet_bench_view (Google Benchmark): what the live web view costs. At most 5 times
// a second the daemon's loop builds the agents' views and moves them into a snapshot
// (BM_ViewPublish: the copy of N views, as the loop makes them, and the swap); the
// first HTTP thread that wants it encodes it as JSON (BM_ViewEncode), the others
// share the text. N agents, each with a 6-waypoint nominal path.
#include <benchmark/benchmark.h>

#include "fleet/http/live_view.hpp"

namespace {

using namespace fleet;

std::vector<http::AgentView> fleet_of(int n) {
  std::vector<http::AgentView> agents(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    http::AgentView& a = agents[static_cast<std::size_t>(i)];
    a.id = "agent_" + std::to_string(i);
    a.position = Vec2(0.37 * i, -0.11 * i);
    a.velocity = Vec2(0.3, -0.2);
    a.radius = 0.2;
    a.max_speed = 0.5;
    a.mode = "navigating";
    a.goal = Vec2(12.5, 3.25);
    a.reason = "goal request 12 accepted: goal (12.5, 3.25)";
    for (int w = 0; w < 6; ++w) a.path.emplace_back(0.5 * w, 0.25 * w);
  }
  return agents;
}

void BM_ViewPublish(benchmark::State& state) {
  const auto agents = fleet_of(static_cast<int>(state.range(0)));
  http::LiveView view("{}", 0.0);
  double now = 0.0;
  for (auto _ : state) {
    view.publish(1, 0.05, agents, http::DiagnosticsView{}, now += 1.0);  // copies, as the loop builds them
    benchmark::DoNotOptimize(view.latest());
  }
}
BENCHMARK(BM_ViewPublish)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);

void BM_ViewEncode(benchmark::State& state) {
  const auto agents = fleet_of(static_cast<int>(state.range(0)));
  std::size_t bytes = 0;
  for (auto _ : state) {
    const http::LiveView::Snapshot snap(1, 1, 0.05, agents, http::DiagnosticsView{});
    bytes = snap.event().size();
    benchmark::DoNotOptimize(bytes);
  }
  state.counters["bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_ViewEncode)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
