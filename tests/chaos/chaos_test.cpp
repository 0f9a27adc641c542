// The real-time fleet under seeded faults, in virtual time (fleet_chaos's runs): the
// certificate must hold in every run, measured on the robots' own states. Each run is
// deterministic; a failure prints the command that replays it.
#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "fleet/chaos/chaos_run.hpp"
#include "fleet/scenario/crowd_scenarios.hpp"
#include "fleet/scenario/mini_games.hpp"
#include "fleet/scenario/scenario_generator.hpp"
#include "fleet/scenario/scenario_loader.hpp"

namespace fleet {
namespace {

/// The fault levels within the envelope the safety claim covers (docs/math.md).
const std::vector<std::string> kEnvelope{"none",   "loss10", "loss30",      "loss50",    "bursts",
                                         "delay",  "daemon_load", "agent_load", "envelope"};

Scenario tjunction(int agents) {
  Scenario s = load_scenario(std::string(FLEET_SCENARIO_DIR) + "/tjunction_6.yaml");
  s.agents.resize(static_cast<std::size_t>(agents));
  s.name = "tjunction_" + std::to_string(agents);
  return s;
}

/// The 50-agent warehouse of the swarm tests (fleet_scenario generate --kind warehouse
/// --agents 50 --seed 3).
Scenario warehouse_50() {
  GeneratorParams g;
  g.kind = GeneratedKind::Warehouse;
  g.agents = 50;
  g.seed = 3;
  return generate_scenario(g);
}

struct Tally {
  int runs = 0, overlapping = 0, all_arrived = 0;
  double agent_seconds = 0.0;
  std::vector<std::string> failures;  ///< replay commands, with what went wrong
};

/// Runs `seeds` seeded runs of `s` under `level`; every 8th also checks every pair of
/// futures the daemon holds (the certificate from outside).
void run_cell(const Scenario& s, const std::string& spec, const std::string& level, int seeds, Tally& t,
              std::size_t per_process = 1, double time_limit = 0.0) {
  for (int k = 0; k < seeds; ++k) {
    ChaosOptions o;
    o.faults = fault_level(level);
    o.seed = static_cast<std::uint64_t>(k + 1);
    o.agents_per_process = per_process;
    o.time_limit = time_limit > 0.0 ? time_limit : 3.0 * s.run.time_limit;
    o.check_pairs = k % 8 == 0 && s.agents.size() <= 8;
    const ChaosResult r = run_chaos(s, o);
    ++t.runs;
    t.all_arrived += r.all_arrived;
    t.agent_seconds += r.virtual_seconds * static_cast<double>(s.agents.size());
    std::ostringstream why;
    if (r.metrics.collisions > 0)
      why << "overlap: " << r.worst_pair.what << " " << r.worst_pair.gap << " m at tick " << r.worst_pair.tick << ", "
          << r.worst_wall.what << " " << r.worst_wall.gap << " m; ";
    if (r.off_futures > 0) why << "off its futures: " << r.first_off_future << "; ";
    if (r.pair_violations > 0) why << "certificate: " << r.first_pair_violation << "; ";
    if (why.str().empty()) continue;
    ++t.overlapping;
    t.failures.push_back(why.str() + "replay: fleet_chaos run " + spec + " --faults " + level + " --seed " +
                         std::to_string(o.seed) + " --per-process " + std::to_string(per_process) + " --out-dir chaos_out");
  }
}

void expect_safe(const Tally& t) {
  EXPECT_EQ(t.overlapping, 0) << [&] {
    std::string all;
    for (const std::string& f : t.failures) all += "\n  " + f;
    return all;
  }();
}

/// A mini-game of every size from 2 to 6 agents, under every level of the envelope.
Tally across_the_envelope(MiniGame game, int seeds) {
  Tally t;
  for (int n = 2; n <= 6; ++n) {
    const Scenario s = make_mini_game(game, n);
    for (const std::string& level : kEnvelope)
      run_cell(s, mini_game_name(game) + ":" + std::to_string(n), level, seeds, t);
  }
  return t;
}

// 4 x 5 x 9 x 56 = 10,080 runs of 2 to 6 agents.
constexpr int kSmallSeeds = 56;

TEST(Chaos, DoorwaysAcrossTheEnvelopeNeverOverlapAndArrive) {
  const Tally t = across_the_envelope(MiniGame::Doorway, kSmallSeeds);
  expect_safe(t);
  EXPECT_GE(t.all_arrived, t.runs * 95 / 100) << t.all_arrived << " of " << t.runs << " runs had every robot arrive";
  RecordProperty("runs", t.runs);
}

TEST(Chaos, HallwaysAcrossTheEnvelopeNeverOverlapAndArrive) {
  const Tally t = across_the_envelope(MiniGame::Hallway, kSmallSeeds);
  expect_safe(t);
  EXPECT_GE(t.all_arrived, t.runs * 95 / 100) << t.all_arrived << " of " << t.runs;
}

TEST(Chaos, LCornersAcrossTheEnvelopeNeverOverlapAndArrive) {
  const Tally t = across_the_envelope(MiniGame::LCorner, kSmallSeeds);
  expect_safe(t);
  EXPECT_GE(t.all_arrived, t.runs * 95 / 100) << t.all_arrived << " of " << t.runs;
}

TEST(Chaos, TJunctionsAcrossTheEnvelopeNeverOverlapAndArrive) {
  Tally t;
  for (int n = 2; n <= 6; ++n)
    for (const std::string& level : kEnvelope) {
      const Scenario s = tjunction(n);
      run_cell(s, s.name, level, kSmallSeeds, t);
    }
  expect_safe(t);
  EXPECT_GE(t.all_arrived, t.runs * 95 / 100) << t.all_arrived << " of " << t.runs;
}

TEST(Chaos, FiftyAgentWarehousesInSwarmsNeverOverlap) {
  // 200 runs of 50 agents in two swarm processes, 40 s each, across the envelope.
  const Scenario s = warehouse_50();
  Tally t;
  for (const char* level : {"none", "loss30", "loss50", "bursts", "delay", "daemon_load", "agent_load", "envelope"})
    run_cell(s, "warehouse_50.yaml", level, 25, t, 25, 40.0);
  expect_safe(t);
  EXPECT_EQ(t.runs, 200);
}

TEST(Chaos, BeyondTheEnvelopeNoRobotOverlapsAndADeadDaemonLeavesEveryRobotAtRest) {
  Tally t;
  for (const MiniGame game : {MiniGame::Doorway, MiniGame::Hallway, MiniGame::LCorner})
    for (int n : {2, 4}) run_cell(make_mini_game(game, n), mini_game_name(game) + ":" + std::to_string(n), "beyond", 20, t);
  expect_safe(t);
  // The daemon dies and nobody restarts it: the robots' plans run out, and they stop.
  int resting = 0, runs = 0;
  for (const MiniGame game : {MiniGame::Doorway, MiniGame::Hallway, MiniGame::LCorner})
    for (int seed = 1; seed <= 10; ++seed) {
      const Scenario s = make_mini_game(game, 4);
      ChaosOptions o;
      o.faults = fault_level("daemon_dies");
      o.seed = static_cast<std::uint64_t>(seed);
      o.time_limit = s.run.time_limit;
      const ChaosResult r = run_chaos(s, o);
      ++runs;
      EXPECT_EQ(r.metrics.collisions, 0) << mini_game_name(game) << ":4 daemon_dies seed " << seed;
      EXPECT_EQ(r.off_futures, 0u);
      resting += r.all_at_rest || r.all_arrived;
    }
  EXPECT_EQ(resting, runs) << "every robot at rest (or arrived) once its plan ran out";
}

// Before: a daemon restarted in real time ticked before any robot's state had come (it
// took them for a fresh fleet, at rest, and numbered from 0), found every robot a
// hundred ticks ahead of its numbering and held them all: no robot got a command again
// (seen with fleet_daemon killed and restarted beside two fleet_agents, issue 22). Now
// it waits for a first state and carries the robots' numbering on; and one that ticks
// first anyway (startup timeout 0 here) answers the robots it holds that far ahead, at
// rest, so that they realign to its numbering, as robots far behind it did. Those
// robots renumber their ticks backwards, which the run's record (by tick) cannot show
// (their later states take the keys of their earlier ones): there the certificate is
// checked from outside instead (every pair of futures the daemon holds, every tick).
TEST(ChaosRegression, ADaemonRestartedBeforeItHearsTheRobotsDrivesThemOn) {
  for (const double startup_timeout : {30.0, 0.0})
    for (const MiniGame game : {MiniGame::Doorway, MiniGame::Hallway})
      for (const double crash : {2.0, 4.0}) {
        const Scenario s = make_mini_game(game, 4);
        ChaosOptions o;
        o.faults = fault_level("none");
        o.faults.crashes.daemon_crash_at = {crash};
        o.faults.crashes.daemon_restart = 1.0;
        o.coordinator.startup_timeout = startup_timeout;
        o.check_pairs = startup_timeout == 0.0;
        o.seed = 1;
        o.time_limit = s.run.time_limit;
        const ChaosResult r = run_chaos(s, o);
        const std::string what = mini_game_name(game) + ":4, crash at " + std::to_string(crash) +
                                 " s, startup timeout " + std::to_string(startup_timeout) + " s";
        EXPECT_EQ(r.daemon_crashes, 1u) << what;
        if (!o.check_pairs) {
          EXPECT_EQ(r.metrics.collisions, 0) << what;
        }
        EXPECT_EQ(r.pair_violations, 0u) << what << ": " << r.first_pair_violation;
        EXPECT_EQ(r.off_futures, 0u) << what << ": " << r.first_off_future;
        EXPECT_TRUE(r.all_arrived) << what;
      }
}

// Before: a robot that renumbered its ticks backwards took a late copy of a plan that
// the coordinator had settled as not taken in the old numbering (its anchor tick came
// round again), and ran on a future the coordinator no longer held (3 robot-ticks, r38
// at tick 126, 0.105 m off; no overlap). Plans now carry the numbering they were
// computed in (docs/math.md, "Renumbering").
TEST(ChaosRegression, ARenumberedRobotTakesOnlyPlansOfItsNumbering) {
  const Scenario s = warehouse_50();
  ChaosOptions o;
  o.faults = fault_level("envelope");
  o.seed = 18;
  o.agents_per_process = 25;
  o.time_limit = 40.0;
  const ChaosResult r = run_chaos(s, o);
  EXPECT_EQ(r.metrics.collisions, 0);
  EXPECT_EQ(r.off_futures, 0u) << r.first_off_future;
}

}  // namespace
}  // namespace fleet

// The failures of the protocol before committed futures (delay margins, command expiry,
// growing discs), replayed: the same worlds, fault levels and seeds overlapped there
// (fleet_chaos at commit d1853a3, with one channel per agent process); the seeds fix
// the fault distributions, not each packet, since the two protocols send differently.

namespace fleet {
namespace {

TEST(ChaosRegression, AWarehouseQueueInSwarmsUnderLateTicksNoLongerOverlaps) {
  // Before: seeds 3, 4 and 7 overlapped, by 0.015, 0.035 and 0.018 m (followers driving
  // into leaders that stopped a tick sooner, agents split over two swarm processes).
  const Scenario s = warehouse_50();
  for (const std::uint64_t seed : {3, 4, 7}) {
    ChaosOptions o;
    o.faults = fault_level("daemon_load");
    o.seed = seed;
    o.agents_per_process = 25;
    o.time_limit = 3.0 * s.run.time_limit;
    const ChaosResult r = run_chaos(s, o);
    EXPECT_EQ(r.metrics.collisions, 0) << "seed " << seed << ": " << r.worst_pair.what << " " << r.worst_pair.gap;
    EXPECT_TRUE(r.all_arrived) << "seed " << seed;
  }
}

TEST(ChaosRegression, TheTJunctionCornerUnderLateTicksStaysOffTheWalls) {
  // Before: 21 of 30 seeds overlapped, s2 up to 0.13 m inside the stem's corner.
  const Scenario s = load_scenario(std::string(FLEET_SCENARIO_DIR) + "/tjunction_6.yaml");
  for (const std::uint64_t seed : {1, 2, 4, 6, 10}) {
    ChaosOptions o;
    o.faults = fault_level("daemon_load");
    o.seed = seed;
    o.time_limit = 3.0 * s.run.time_limit;
    o.check_pairs = true;
    const ChaosResult r = run_chaos(s, o);
    EXPECT_EQ(r.metrics.collisions, 0) << "seed " << seed << ": " << r.worst_wall.what << " " << r.worst_wall.gap;
    EXPECT_GE(r.worst_wall.gap, 0.0);
    EXPECT_EQ(r.pair_violations, 0u) << r.first_pair_violation;
    EXPECT_TRUE(r.all_arrived) << "seed " << seed;
  }
}

TEST(ChaosRegression, TheDoorwayPairUnderSustained30PercentLossArrives) {
  // Before: none of 30 seeds had both agents arrive within three times the time limit
  // (the delay margins grew until the agents no longer fitted through the doorway).
  const Scenario s = make_mini_game(MiniGame::Doorway, 2);
  int arrived = 0;
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    ChaosOptions o;
    o.faults = fault_level("loss30");
    o.seed = seed;
    o.time_limit = 3.0 * s.run.time_limit;
    const ChaosResult r = run_chaos(s, o);
    EXPECT_EQ(r.metrics.collisions, 0) << "seed " << seed;
    arrived += r.all_arrived;
  }
  EXPECT_EQ(arrived, 30);
  // The doorway of four under sustained 30 % loss, seed 145: a1 drove 0.11 m into a3
  // there before (of 200 seeds, the one that overlapped; the pair of
  // deploy/netfault.sh --case loss30, where a1 and a3 overlapped by 0.09-0.12 m).
  const Scenario four = make_mini_game(MiniGame::Doorway, 4);
  ChaosOptions o;
  o.faults = fault_level("loss30");
  o.seed = 145;
  o.time_limit = 3.0 * four.run.time_limit;
  o.check_pairs = true;
  const ChaosResult r = run_chaos(four, o);
  EXPECT_EQ(r.metrics.collisions, 0) << r.worst_pair.what << " " << r.worst_pair.gap;
  EXPECT_EQ(r.pair_violations, 0u) << r.first_pair_violation;
  EXPECT_TRUE(r.all_arrived);
}

TEST(ChaosRegression, TheDoorwayOfFourNoLongerLocksUpUnderLossAndBursts) {
  // Before, of 200 seeds each: under loss30 seed 144, a1 ran 20 ticks ahead of the
  // coordinator after answers to its old states shifted it three times, and was never
  // commanded again (3 of 4 arrived); under bursts seeds 78, 116 and 157, two robots at
  // rest and touching in the doorway got every plan refused (the chord bound of the gap
  // was negative for any plan that drove one off sideways): 2, 2 and 0 of 4 arrived.
  const Scenario s = make_mini_game(MiniGame::Doorway, 4);
  for (const auto& [level, seed] : std::vector<std::pair<std::string, std::uint64_t>>{
           {"loss30", 144}, {"bursts", 78}, {"bursts", 116}, {"bursts", 157}}) {
    ChaosOptions o;
    o.faults = fault_level(level);
    o.seed = seed;
    o.time_limit = 3.0 * s.run.time_limit;
    const ChaosResult r = run_chaos(s, o);
    EXPECT_EQ(r.metrics.collisions, 0) << level << " " << seed;
    EXPECT_TRUE(r.all_arrived) << level << " " << seed << ": " << r.metrics.arrived << " of 4 arrived";
  }
}

TEST(ChaosRegression, TheLCornerPairsWhoseArcsLeftTheirBoundsNoLongerTouch) {
  // Before: the bounds of a future held its tick positions only, so the verifier skipped
  // a pair that came within the arcs' sagitta between ticks; a "no worse than now" rule
  // then let both dig in by 0.35-0.5 mm (Future.BoundsHoldItsDiscAtEveryInstant...).
  const Scenario s = make_mini_game(MiniGame::LCorner, 6);
  for (const auto& [level, seed] : std::vector<std::pair<std::string, std::uint64_t>>{{"envelope", 47}, {"bursts", 18}}) {
    ChaosOptions o;
    o.faults = fault_level(level);
    o.seed = seed;
    o.time_limit = 3.0 * s.run.time_limit;
    o.check_pairs = true;
    const ChaosResult r = run_chaos(s, o);
    EXPECT_EQ(r.metrics.collisions, 0) << level << " " << seed << ": " << r.worst_pair.what << " " << r.worst_pair.gap;
    EXPECT_EQ(r.pair_violations, 0u) << level << " " << seed << ": " << r.first_pair_violation;
    EXPECT_EQ(r.off_futures, 0u) << level << " " << seed << ": " << r.first_off_future;
  }
}

/// The filter's budget on a clock that advances 1/1024 s per reading (exact in binary):
/// which solves the budget cuts is then the same on every run.
std::uint64_t g_clock_readings = 0;
double counting_clock() { return static_cast<double>(g_clock_readings++) / 1024.0; }

TEST(ChaosBudget, ACrowdTheFilterBudgetLeavesUnsolvedKeepsItsPlansNeverOverlapsAndArrives) {
  // A circle swap of 16: its robots meet in one coupled component whose solves take more
  // clock readings than the budget allows, so on many ticks its robots get no plan and
  // keep theirs (docs/math.md, "Time budget"). The certificate must hold all the same,
  // and the solves cut by the deadline must still add up to answers: every robot arrives.
  const Scenario s = make_crowd(CrowdKind::CircleSwap, 16, AgentSpec{}, 4.0);
  std::uint64_t deferred = 0;
  for (const std::string level : {"none", "loss30", "envelope"})
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      ChaosOptions o;
      o.faults = fault_level(level);
      o.seed = seed;
      o.time_limit = 3.0 * s.run.time_limit;
      o.check_pairs = seed == 1;
      o.coordinator.filter_budget = 8.0 / 1024.0 / s.controller.dt;  // eight clock readings
      o.coordinator.controller.filter_clock = counting_clock;
      const ChaosResult r = run_chaos(s, o);
      const std::string what = "circle of 16, " + level + ", seed " + std::to_string(seed);
      deferred += r.qp_deferred;
      EXPECT_EQ(r.metrics.collisions, 0) << what << ": " << r.worst_pair.what << " " << r.worst_pair.gap;
      EXPECT_EQ(r.off_futures, 0u) << what << ": " << r.first_off_future;
      EXPECT_EQ(r.pair_violations, 0u) << what << ": " << r.first_pair_violation;
      EXPECT_TRUE(r.all_arrived) << what << ": " << r.metrics.arrived << " of 16 arrived, " << r.qp_deferred
                                 << " components deferred";
      std::printf("%s: deferred %llu components, %llu robot-ticks; makespan %.2f s\n", what.c_str(),
                  static_cast<unsigned long long>(r.qp_deferred), static_cast<unsigned long long>(r.agents_deferred),
                  r.makespan);
    }
  EXPECT_GT(deferred, 0u) << "the budget never cut a solve: the test shows nothing";
}

/// doorway:8 with a standby daemon; the fault hits the primary at 5 s (none: no fault).
/// doorway:8 with a standby, under a fault level, for twice the scenario's time limit.
ChaosOptions standby_options(const std::string& level, std::uint64_t seed) {
  ChaosOptions o;
  o.faults = fault_level(level);
  o.seed = seed;
  o.time_limit = 2.0 * make_mini_game(MiniGame::Doorway, 8).run.time_limit;
  o.standby = true;
  return o;
}

ChaosResult run_with_standby(const std::string& level, std::uint64_t seed, bool stop_instead_of_kill,
                             double restart = -1.0, bool fault = true) {
  ChaosOptions o = standby_options(level, seed);
  // The pair check holds one daemon's futures against each other; after handovers under
  // the envelope's loss the commander may hold a robot's older report than the daemon
  // that certified a plan near it had (a future that one had already ruled out), so it
  // is checked where command changes hands once. The robots' own states (collisions,
  // and each on a future the commander holds) are checked everywhere.
  o.check_pairs = seed == 1 && level != "envelope";
  if (!fault) {
  } else if (stop_instead_of_kill) {
    o.primary_stops = {{5.0, 2.0}};
  } else {
    o.faults.crashes.daemon_crash_at = {5.0};
    o.faults.crashes.daemon_restart = restart;
  }
  return run_chaos(make_mini_game(MiniGame::Doorway, 8), o);
}

/// Safe and live whatever happened; within the envelope's stalls (up to 1 s) a stalled
/// commander is replaced like a dead one, so command may change hands several times.
void expect_safe_takeover(const ChaosResult& r, const std::string& level, const std::string& what) {
  EXPECT_EQ(r.metrics.collisions, 0) << what << ": " << r.worst_pair.what << " " << r.worst_pair.gap;
  EXPECT_GE(r.worst_wall.gap, -1e-6) << what << ": " << r.worst_wall.what;
  EXPECT_EQ(r.off_futures, 0u) << what << ": " << r.first_off_future;
  EXPECT_EQ(r.pair_violations, 0u) << what << ": " << r.first_pair_violation;
  EXPECT_TRUE(r.all_arrived) << what << ": " << r.metrics.arrived << " of 8 arrived";
  EXPECT_GE(r.takeovers, 1u) << what;
  if (level != "envelope") {
    EXPECT_GE(r.first_takeover, 5.0) << what << ": the standby took over an undisturbed fleet";
  }
}

void print_takeover(const ChaosResult& r, const std::string& what) {
  std::printf("%s: first takeover at %.2f s (%llu takeovers, %llu step-downs), longest command gap %.3f s, makespan "
              "%.2f s, %llu commands fenced, %llu dropped by ownership; SPGP state: %llu of %llu robot-ticks differ "
              "(%llu perturbing; at most %llu in a row) %s\n",
              what.c_str(), r.first_takeover, static_cast<unsigned long long>(r.takeovers),
              static_cast<unsigned long long>(r.step_downs), r.longest_command_gap, r.makespan,
              static_cast<unsigned long long>(r.fenced_commands), static_cast<unsigned long long>(r.ownership_dropped),
              static_cast<unsigned long long>(r.controller_disagreements),
              static_cast<unsigned long long>(r.controller_robot_ticks),
              static_cast<unsigned long long>(r.controller_perturbing_ticks),
              static_cast<unsigned long long>(r.longest_controller_disagreement), r.first_controller_disagreement.c_str());
}

// Issue 22: a standby that takes over is a daemon whose certificate must hold the plans
// its predecessor sent (docs/math.md, A3). The primary is killed at 5 s of doorway:8,
// with and without loss, and never comes back, or comes back 2 s later (as a standby:
// the newer term commands). Every robot's state must stay on the new commander's
// futures, nothing may touch, and every robot arrives.
TEST(ChaosStandby, APrimaryKilledMidRunIsReplacedWithoutAnOverlapOrAnOffFuture) {
  for (const std::string level : {"none", "loss30", "envelope"})
    for (std::uint64_t seed = 1; seed <= 3; ++seed)
      for (const double restart : {-1.0, 2.0}) {
        const ChaosResult r = run_with_standby(level, seed, false, restart);
        const std::string what = "doorway:8, " + level + ", seed " + std::to_string(seed) +
                                 (restart < 0 ? ", no restart" : ", restarted 2 s later");
        expect_safe_takeover(r, level, what);
        if (level != "envelope") {
          EXPECT_EQ(r.takeovers, 1u) << what << ": command changed hands " << r.takeovers << " times";
        }
        if (restart >= 0.0 && level != "envelope") {
          EXPECT_EQ(r.step_downs, 1u) << what << ": the restarted primary took command back";
        }
        // Without faults the robots do not notice: at most 3 periods between commands, and
        // the makespan within 5 % of the same seed's without the kill (virtual time
        // replays it; over DDS, runs differ by more than that on their own).
        if (level == "none") {
          EXPECT_LE(r.longest_command_gap, 3.0 * 0.05 + 0.005) << what;
          const ChaosResult calm = run_with_standby(level, seed, false, -1.0, /*fault=*/false);
          EXPECT_EQ(calm.takeovers, 0u) << what << ": the standby took over an undisturbed run";
          EXPECT_LE(r.makespan, 1.05 * calm.makespan) << what << ": undisturbed " << calm.makespan << " s";
        }
        print_takeover(r, what);
      }
}

// The split brain: the primary stopped for 2 s (SIGSTOP) and resumed. The standby takes
// over; the primary comes back, steps down on the newer term, and no robot takes its
// plans as ones the new commander did not hold.
TEST(ChaosStandby, AStoppedPrimaryThatResumesStepsDownAndNoRobotTakesItsPlans) {
  for (const std::string level : {"none", "loss30", "envelope"})
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      const ChaosResult r = run_with_standby(level, seed, true);
      const std::string what = "doorway:8, " + level + ", seed " + std::to_string(seed) + ", primary stopped 2 s";
      expect_safe_takeover(r, level, what);
      if (level != "envelope") {
        EXPECT_EQ(r.takeovers, 1u) << what << ": the resumed primary took command again";
        EXPECT_EQ(r.step_downs, 1u) << what;
      } else {
        EXPECT_GE(r.step_downs, 1u) << what;
      }
      print_takeover(r, what);
    }
}

// The split brain a clean-clone suite run found over DDS (the SIGSTOP test): a primary
// stopped for as long as the participant lease is dropped by the robots and by its
// successor, and drops them; resumed, it steps down on what was queued for it, then hears
// nobody until rediscovery. Counting that silence, it took command again in a newer term
// from the states it had before the stop, and the robots, hearing it again, took its
// plans: a4 and a5 came 0.15 m into each other over DDS. Replayed here with the rule
// that a takeover needs a robot heard (FailoverRole::robots_heard) switched off: the
// resumed primary takes command again, and the robots are off every future it holds
// (the certificate void). With the rule, the test above: one takeover, no off future.
TEST(ChaosStandby, WithoutHearingARobotAResumedPrimaryWouldCommandFromStaleStates) {
  for (const std::string level : {"none", "loss30"})
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      ChaosOptions o = standby_options(level, seed);
      o.primary_stops = {{5.0, 2.0}};
      o.failover.heard_robots_within = 1e9;  // the rule off
      o.rejoin_after_stops = false;          // as then: what was queued is taken
      const ChaosResult r = run_chaos(make_mini_game(MiniGame::Doorway, 8), o);
      const std::string what = "doorway:8, " + level + ", seed " + std::to_string(seed) +
                               ", primary stopped 2 s, a takeover without a robot heard";
      print_takeover(r, what);
      EXPECT_EQ(r.takeovers, 2u) << what << ": the resumed primary did not take command again";
      EXPECT_GT(r.off_futures, 0u) << what << ": its plans matched where the robots were";
    }
}

// The split brain's sequel, from a clean-clone suite run over DDS (the SIGSTOP test): the
// primary, stopped 2 s, was dropped by every robot, but resumed it kept two of them (their
// queued states came before its own lease check), and Fast DDS 2.9 never matched those
// pairs again (participant_lease.hpp). Standing by, it held a2 and a8 stale where they had
// been; had it taken command again (it did, 10 s later, when its own overrunning ticks hid
// the standby's diagnostics from it), it would never reach them: a2 and a8 braked for want
// of commands, and the fleet planned around where they no longer were. Replayed: links
// to robots 1 and 7 never come back to the resumed primary, and the standby crashes at
// 15 s, so that the primary must take command again.
ChaosOptions half_matched_options(const std::string& level, std::uint64_t seed, bool rejoin) {
  ChaosOptions o = standby_options(level, seed);
  o.primary_stops = {{5.0, 2.0}};
  o.half_matched = {1, 7};
  o.rejoin_after_stops = rejoin;
  o.standby_crash_at = {15.0};
  return o;
}

TEST(ChaosStandby, WithoutRejoiningAResumedPrimaryNeverReachesTheRobotsThatDroppedItOneSided) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const ChaosResult r = run_chaos(make_mini_game(MiniGame::Doorway, 8), half_matched_options("none", seed, false));
    const std::string what = "doorway:8, seed " + std::to_string(seed) + ", primary stopped 2 s, a2 and a8 "
                             "half-matched, standby crashed at 15 s, no rejoin";
    print_takeover(r, what);
    EXPECT_EQ(r.rejoins, 0u) << what;
    EXPECT_EQ(r.takeovers, 2u) << what << ": the primary did not take command again";
    // The two it cannot reach stop where their last plans brake them, and never arrive.
    EXPECT_LE(r.metrics.arrived, 6) << what << ": the robots it cannot reach arrived";
  }
}

// The rule: a daemon that did not run for long enough to have been dropped leaves the
// domain and joins it again as a new participant (CoordinatorNode::rejoin), which every
// peer discovers afresh. The same run: every robot is commanded again and arrives.
TEST(ChaosStandby, AResumedPrimaryThatRejoinsReachesEveryRobotAgain) {
  for (const std::string level : {"none", "loss30"})
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      const ChaosResult r = run_chaos(make_mini_game(MiniGame::Doorway, 8), half_matched_options(level, seed, true));
      const std::string what = "doorway:8, " + level + ", seed " + std::to_string(seed) +
                               ", primary stopped 2 s, a2 and a8 half-matched, standby crashed at 15 s, rejoined";
      print_takeover(r, what);
      EXPECT_EQ(r.rejoins, 1u) << what;
      expect_safe_takeover(r, level, what);
      EXPECT_EQ(r.takeovers, 2u) << what;
      EXPECT_LT(r.longest_command_gap, 8.0) << what;
    }
}

// Issue 22, continuity: standing by, a daemon's controller starts no perturbation of its
// own; it takes the commander's from its statuses (FleetController::follow_perturbation),
// so that a takeover goes on with the pseudo-goals the robots were sent to, on the same
// timers. Checked where it matters: the primary killed while the doorway's robots
// perturb (15, 17 and 20 s in), the standby's SPGP state compared with the commander's at
// every tick both ran: they differ only for the tick a status is on its way. (Computing
// its own, the standby had differed for up to 58 robot-ticks of a run under loss.)
TEST(ChaosStandby, TheStandbyFollowsTheCommandersPseudoGoalsToTheTakeover) {
  std::uint64_t perturbing = 0;
  for (const double kill_at : {15.0, 17.0, 20.0})
    for (const std::string level : {"none", "loss30", "envelope"})
      for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        ChaosOptions o = standby_options(level, seed);
        o.faults.crashes.daemon_crash_at = {kill_at};
        o.faults.crashes.daemon_restart = -1.0;
        const ChaosResult r = run_chaos(make_mini_game(MiniGame::Doorway, 8), o);
        const std::string what = "doorway:8, " + level + ", seed " + std::to_string(seed) + ", primary killed at " +
                                 std::to_string(kill_at) + " s";
        expect_safe_takeover(r, level, what);
        EXPECT_LE(r.longest_controller_disagreement, 1u) << what << ": " << r.first_controller_disagreement;
        EXPECT_GT(r.controller_robot_ticks, 200u * 8u) << what << ": compared at too few ticks";
        perturbing += r.controller_perturbing_ticks;
        print_takeover(r, what);
      }
  EXPECT_GT(perturbing, 300u) << "the kills did not come while robots perturbed";
}

}  // namespace
}  // namespace fleet
