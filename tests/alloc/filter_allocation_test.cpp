// The safety filter's hot path allocates nothing in steady state: once its buffers
// have grown to a run's sizes, replaying that run's ticks calls operator new zero
// times on the fast path. A separate executable, because it replaces the global
// operator new to count calls.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "fleet/qp/safety_filter.hpp"
#include "fleet/scenario/scenario_generator.hpp"
#include "fleet/sim/simulator.hpp"

// operator delete frees what this operator new took from malloc; GCC cannot see that.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace fleet {
namespace {

struct TickInput {
  std::vector<BarrierAgent> agents;
  std::vector<Vec2> u_hat;
};

std::vector<TickInput> record_ticks(GeneratedKind kind, std::size_t n, int ticks) {
  GeneratorParams gp;
  gp.kind = kind;
  gp.agents = n;
  const Scenario s = generate_scenario(gp);
  Simulator sim(s, SimulatorOptions{});
  std::vector<TickInput> out;
  for (int k = 0; k < ticks && !sim.done(); ++k) {
    sim.step();
    out.push_back({sim.controller().last_barrier_agents(), sim.controller().last_nominal()});
  }
  return out;
}

void expect_replay_allocates_nothing(GeneratedKind kind, std::size_t n) {
  const std::vector<TickInput> ticks = record_ticks(kind, n, 150);
  GeneratorParams gp;
  gp.kind = kind;
  gp.agents = n;
  const Scenario s = generate_scenario(gp);
  const WallMap walls = s.world.wall_map();
  SafetyFilterParams p;
  p.barrier.gamma = s.controller.barrier_gain;
  p.barrier.dt = s.controller.dt;
  SafetyFilter filter(walls, p);
  FilterOutput out;
  for (const TickInput& t : ticks) filter.filter(t.agents, t.u_hat, out);  // buffers grow here
  long solving = 0, ipopt = 0;
  g_allocations = 0;
  g_counting = true;
  for (const TickInput& t : ticks) {
    filter.filter(t.agents, t.u_hat, out);
    solving += out.stats.qp_solves;
    ipopt += out.stats.ipopt_calls;
  }
  g_counting = false;
  ASSERT_EQ(ipopt, 0) << "Ipopt ran; it allocates by design";
  EXPECT_GT(solving, 100);
  EXPECT_EQ(g_allocations.load(), 0) << "operator new calls over " << ticks.size() << " ticks";
}

TEST(FilterAllocation, SteadyStateTicksAllocateNothingInAWarehouse) {
  expect_replay_allocates_nothing(GeneratedKind::Warehouse, 100);
}

TEST(FilterAllocation, SteadyStateTicksAllocateNothingInAnOpenField) {
  expect_replay_allocates_nothing(GeneratedKind::OpenField, 200);
}

TEST(FilterAllocation, TheCounterSeesAllocations) {
  g_allocations = 0;
  g_counting = true;
  auto* v = new std::vector<int>(10);
  g_counting = false;
  delete v;
  EXPECT_GE(g_allocations.load(), 2);
}

}  // namespace
}  // namespace fleet
