// fleet_bench_qp (Google Benchmark): one component QP of the safety filter, solved
// by the fast path (dual Newton + certificate) and by Ipopt. The components are
// recorded from a generated 100-agent warehouse under SPGP (every component that
// held a violated row during the first 200 ticks), so the mix is the real one.
// The *Random/N pair is the worst case behind SafetyFilterParams::max_fast_agents:
// random components of N agents and 2N rows with many rows and discs active
// (tests/core/qp_test_support.hpp); their random pairs, unlike a crowd's neighbours,
// give the sparse Newton system's factor the most fill.
#include <benchmark/benchmark.h>

#include <map>
#include <random>

#include "fleet/qp/dual_newton_qp_solver.hpp"
#include "fleet/qp/ipopt_qp_solver.hpp"
#include "fleet/qp/kkt_certificate.hpp"
#include "fleet/qp/safety_filter.hpp"
#include "fleet/runtime/allocator_setup.hpp"
#include "fleet/scenario/scenario_generator.hpp"
#include "fleet/sim/simulator.hpp"
#include "qp_test_support.hpp"  // tests/core: the random problems of the solver tests

namespace {

using namespace fleet;

const std::vector<QpProblem>& recorded() {
  static const std::vector<QpProblem> problems = [] {
    GeneratorParams gp;
    gp.kind = GeneratedKind::Warehouse;
    gp.agents = 100;
    const Scenario s = generate_scenario(gp);
    SimulatorOptions o;
    Simulator sim(s, o);
    const WallMap walls = s.world.enclosed_wall_map();  // the controller's filter's
    SafetyFilterParams fp;
    fp.barrier.gamma = s.controller.barrier_gain;
    fp.barrier.dt = s.controller.dt;
    SafetyFilter filter(walls, fp);
    std::vector<QpProblem> out;
    for (int k = 0; k < 200 && !sim.done(); ++k) {
      sim.step();
      const auto& agents = sim.controller().last_barrier_agents();
      const auto& u_hat = sim.controller().last_nominal();
      const FilterOutput f = filter.filter(agents, u_hat);
      if (f.stats.qp_solves == 0) continue;
      for (std::size_t c = 0; c < filter.last_components().size(); ++c) {
        QpProblem qp;
        filter.extract(agents, u_hat, c, qp);
        bool violated = false;
        for (const LinearRow& r : qp.rows) violated |= r.slack(qp.u_hat) < 0.0;
        if (violated) out.push_back(std::move(qp));
      }
    }
    return out;
  }();
  return problems;
}

void BM_DualNewton(benchmark::State& state) {
  const auto& ps = recorded();
  DualNewtonQpSolver solver;
  std::vector<Vec2> u;
  std::vector<double> lambda;
  std::size_t k = 0;
  long iterations = 0;
  for (auto _ : state) {
    lambda.clear();
    solver.solve(ps[k], u, lambda);
    iterations += solver.iterations();
    benchmark::DoNotOptimize(u.data());
    k = (k + 1) % ps.size();
  }
  state.counters["components"] = static_cast<double>(ps.size());
  state.counters["iterations"] = benchmark::Counter(static_cast<double>(iterations), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_DualNewton);

void BM_DualNewtonAndCertificate(benchmark::State& state) {
  const auto& ps = recorded();
  DualNewtonQpSolver solver;
  std::vector<Vec2> u;
  std::vector<double> lambda;
  std::size_t k = 0;
  for (auto _ : state) {
    lambda.clear();
    solver.solve(ps[k], u, lambda);
    benchmark::DoNotOptimize(check_kkt(ps[k], u, lambda).distance_bound);
    k = (k + 1) % ps.size();
  }
}
BENCHMARK(BM_DualNewtonAndCertificate);

void BM_Ipopt(benchmark::State& state) {
  const auto& ps = recorded();
  IpoptQpSolver solver;
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(solver.solve(ps[k]).u.data());
    k = (k + 1) % ps.size();
  }
}
BENCHMARK(BM_Ipopt)->Unit(benchmark::kMillisecond);

const QpProblem& random_component(int agents) {
  static std::map<int, QpProblem> cache;
  auto it = cache.find(agents);
  if (it == cache.end()) {
    std::mt19937 rng(static_cast<unsigned>(agents));
    it = cache.emplace(agents, test::random_problem(rng, agents, 2 * agents)).first;
  }
  return it->second;
}

void BM_DualNewtonRandom(benchmark::State& state) {
  const QpProblem& p = random_component(static_cast<int>(state.range(0)));
  DualNewtonQpSolver solver;
  std::vector<Vec2> u;
  std::vector<double> lambda;
  bool certified = true;
  for (auto _ : state) {
    lambda.clear();
    const DualNewtonStatus status = solver.solve(p, u, lambda);
    certified &= (status == DualNewtonStatus::Converged || status == DualNewtonStatus::Stalled) &&
                 check_kkt(p, u, lambda).certified(SafetyFilterParams{}.certificate);
  }
  state.counters["iterations"] = solver.iterations();
  state.counters["certified"] = certified;
}
BENCHMARK(BM_DualNewtonRandom)->Arg(10)->Arg(50)->Arg(100)->Arg(200)->Arg(400)->Arg(800)->Arg(1600)->Unit(benchmark::kMillisecond);

void BM_IpoptRandom(benchmark::State& state) {
  const QpProblem& p = random_component(static_cast<int>(state.range(0)));
  IpoptQpSolver solver;
  for (auto _ : state) benchmark::DoNotOptimize(solver.solve(p).u.data());
}
BENCHMARK(BM_IpoptRandom)->Arg(10)->Arg(50)->Arg(100)->Arg(200)->Arg(400)->Arg(800)->Arg(1600)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  fleet::configure_allocator();  // as the shipped programs do
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
