// Hostile scenario files (issue 12): limits, size cap, duplicate keys, number
// messages, positions of geometric errors, and the pairwise checks' scaling.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <set>
#include <sstream>

#include "fleet/scenario/mini_games.hpp"
#include "fleet/scenario/scenario_generator.hpp"
#include "fleet/scenario/scenario_limits.hpp"
#include "fleet/scenario/scenario_loader.hpp"
#include "fleet/scenario/scenario_validation.hpp"
#include "fleet/scenario/scenario_writer.hpp"
#include "fleet/sim/simulator.hpp"
#include "scenario_test_support.hpp"

using namespace fleet;
using namespace fleet::test;

namespace {

void expect_parse_error(const std::string& yaml, const std::vector<std::string>& fragments) {
  expect_scenario_error([&] { parse_scenario(yaml, "case.yaml"); }, fragments);
}
void expect_invalid(const std::string& yaml, const std::vector<std::string>& fragments) {
  expect_scenario_error([&] { validate_scenario(parse_scenario(yaml, "case.yaml")); }, fragments);
}

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "/scenario_limits_" + name;
}

// `n` agents in rows 1 m apart: pairwise clear for radius 0.2, with goals shifted.
std::string grid_yaml(std::size_t n, double side) {
  std::ostringstream y;
  y << "name: grid\nworld:\n  bounds: {min: [0, 0], max: [" << side << ", " << side << "]}\nagents:\n";
  const auto per_row = static_cast<std::size_t>(side) - 2;
  for (std::size_t i = 0; i < n; ++i) {
    const double x = 1.0 + static_cast<double>(i % per_row), yy = 1.0 + static_cast<double>(i / per_row);
    y << "  - {id: a" << i << ", start: [" << x << ", " << yy << "], goal: [" << x + 0.5 << ", " << yy << "]}\n";
  }
  return y.str();
}

}  // namespace

// The case: passed check, then the simulator and fleet_launch crashed.
TEST(ScenarioLimits, HugeBoundsAndCoordinatesAreOutOfRange) {
  const std::string y =
      "name: huge\nworld:\n  bounds: {min: [-1e308, -1e308], max: [1e308, 1e308]}\n"
      "agents:\n  - {id: a, start: [-9e307, 0], goal: [9e307, 0]}\n";
  expect_parse_error(y, {"case.yaml:3:18: world.bounds.min[0]: out of range", "coordinates are within",
                         "case.yaml:5:21: agents[0] (id 'a').start[0]: out of range"});
}

TEST(ScenarioLimits, WorldExtentIsBounded) {
  // Each coordinate is fine, the world is not: 20 km wide.
  expect_parse_error(replace(valid_yaml(), "max: [10, 10]", "max: [20000, 10]"),
                     {"case.yaml:3:", "world.bounds", "out of range", "each side at most 10000 m"});
  // 2000 m x 2000 m: sides fine, area over 1 km^2.
  expect_parse_error(replace(valid_yaml(), "max: [10, 10]", "max: [2000, 2000]"),
                     {"world.bounds", "the area at most 1e+06 m^2"});
  // A wall far outside the bounds grows the wall index just as much.
  expect_parse_error(replace(valid_yaml(), "{from: [0, 8], to: [3, 8]", "{from: [0, 8], to: [30000, 8]"),
                     {"case.yaml:6:7: world.walls[1] ('walls[1]')", "with this wall", "out of range"});
}

TEST(ScenarioLimits, PerFieldLimitsNameTheField) {
  expect_parse_error(replace(valid_yaml(), "radius: 0.2,", "radius: 51,"),
                     {"case.yaml:8:", "agents[0] (id 'a').radius: out of range, got 51 (at most 50 m)"});
  expect_parse_error(replace(valid_yaml(), "max_speed: 0.5", "max_speed: 1e300"),
                     {"agents[0] (id 'a').max_speed: out of range"});
  expect_parse_error(replace(valid_yaml(), "max_accel: 1.0", "max_accel: 101"), {"max_accel: out of range"});
  expect_parse_error(replace(valid_yaml(), "dt: 0.05", "dt: 2"), {"controller.dt: out of range", "at most 1 s"});
  expect_parse_error(replace(valid_yaml(), "dt: 0.05", "dt: 1e-9"), {"controller.dt: out of range", "at least"});
  expect_parse_error(replace(valid_yaml(), "time_limit: 30", "time_limit: 1e9"), {"run.time_limit: out of range"});
  expect_parse_error(replace(valid_yaml(), "barrier_gain: 1.0", "barrier_gain: 1e300"),
                     {"controller.barrier_gain: out of range"});
  expect_parse_error(replace(valid_yaml(), "seed: 4", "seed: 18446744073709551616"),
                     {"run.seed", "below 2^64"});
}

TEST(ScenarioLimits, TicksAreBounded) {
  // 80000 s and 0.01 s are each within limits; 8e6 ticks are not.
  std::string y = replace(valid_yaml(), "time_limit: 30", "time_limit: 80000");
  y = replace(y, "dt: 0.05", "dt: 0.01");
  expect_parse_error(y, {"case.yaml:11:19: run.time_limit", "8e+06 ticks (at most 1e+06)"});
}

TEST(ScenarioLimits, AgentAndWallCountsAreCappedBeforeWalking) {
  std::string many = "name: many\nworld: {bounds: {min: [0, 0], max: [10, 10]}}\nagents: [";
  for (std::size_t i = 0; i <= limits::kMaxAgents; ++i) many += "{},";
  many += "]\n";
  const auto t0 = std::chrono::steady_clock::now();
  try {
    parse_scenario(many, "case.yaml");
    FAIL() << "expected a ScenarioError";
  } catch (const ScenarioError& e) {
    // One problem, not one per (empty) agent: the list is refused by its length.
    ASSERT_EQ(e.problems().size(), 1u) << e.what();
    EXPECT_NE(std::string(e.what()).find("agents: out of range: at most 100000 agents, got 100001"),
              std::string::npos)
        << e.what();
  }
  // Speed is measured in benchmarks, not asserted here (docs/scenario-format.md).
  std::printf("[ measure  ] %.3f s\n", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  std::string poly = "[";
  for (std::size_t k = 0; k <= limits::kMaxPolygonVertices; ++k)
    poly += "[" + std::to_string(std::cos(k * 0.01)) + ", " + std::to_string(std::sin(k * 0.01)) + "],";
  poly += "]";
  expect_parse_error(replace(valid_yaml(), "[[4, 4], [6, 4], [6, 6], [4, 6]]", poly),
                     {"world.walls[0] ('pillar').polygon: out of range: at most 256 points, got 257"});
}

TEST(ScenarioLimits, IdsAndNamesAreSafe) {
  expect_parse_error(replace(valid_yaml(), "id: b", "id: \"../b\""), {"case.yaml:9:", "agents[1].id", "letters"});
  expect_parse_error(replace(valid_yaml(), "id: b", "id: --help"), {"agents[1].id", "not start with '-'"});
  expect_parse_error(replace(valid_yaml(), "id: b", "id: " + std::string(201, 'b')),
                     {"agents[1].id: out of range: at most 200 characters, got 201"});
  expect_parse_error(replace(valid_yaml(), "name: box", "name: ../../tmp/x"), {"case.yaml:1:7: name", "letters"});
  expect_parse_error(replace(valid_yaml(), "name: pillar", "name: \"a\\nb\""),
                     {"world.walls[0].name", "printable"});
  EXPECT_NO_THROW(parse_scenario(replace(valid_yaml(), "id: b", "id: robot-7.left_arm"), "case.yaml"));
}

TEST(ScenarioLimits, FileOverTheCapIsRefusedBeforeParsing) {
  const std::string path = temp_path("big.yaml");
  {
    // Sparse, one byte over the cap, and not YAML: were it parsed, the message
    // would be about that.
    std::ofstream out(path, std::ios::binary);
    out << "[";
    out.seekp(static_cast<std::streamoff>(limits::kMaxFileBytes));
    out << "[";
  }
  const auto t0 = std::chrono::steady_clock::now();
  expect_scenario_error([&] { load_scenario(path); }, {path, "file too large", "33554432 bytes (32 MiB)"});
  // Speed is measured in benchmarks, not asserted here (docs/scenario-format.md).
  std::printf("[ measure  ] %.3f s\n", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  std::remove(path.c_str());
  expect_scenario_error([] { parse_scenario(std::string(limits::kMaxFileBytes + 1, ' '), "case.yaml"); },
                        {"case.yaml", "file too large"});
  expect_scenario_error([] { load_scenario(::testing::TempDir()); }, {"is a directory"});
}

TEST(ScenarioLimits, DuplicateKeysNameKeyAndBothPositions) {
  expect_parse_error(valid_yaml() + "name: other\n",
                     {"case.yaml:12:1: name: duplicate key (first given at line 1:1)"});
  expect_parse_error(replace(valid_yaml(), "goal: [1, 5]", "goal: [1, 5], goal: [2, 2]"),
                     {"case.yaml:9:42: agents[1] (id 'b').goal: duplicate key (first given at line 9:28)"});
  expect_parse_error(replace(valid_yaml(), "max: [10, 10]", "max: [10, 10], max: [3, 3]"),
                     {"world.bounds.max: duplicate key"});
  expect_parse_error(replace(valid_yaml(), "seed: 4", "seed: 4, seed: 5"), {"run.seed: duplicate key"});
}

TEST(ScenarioLimits, NumberMessagesSaySpecificallyWhatIsWrong) {
  const auto start = [](const std::string& x) { return replace(valid_yaml(), "start: [9, 1]", "start: [" + x + ", 1]"); };
  expect_parse_error(start("1e309"), {"case.yaml:9:21: agents[1] (id 'b').start[0]: out of range, got 1e309",
                                      "beyond the largest double"});
  expect_parse_error(start("-1e309"), {"start[0]: out of range, got -1e309"});
  for (const char* nan : {"NaN", ".nan", ".NaN", "nan", ".inf", "-.inf", "+.inf", "inf", "-Infinity"})
    expect_parse_error(start(nan), {"start[0]: not finite, got " + std::string(nan)});
  expect_parse_error(start("abc"), {"start[0]: must be a number, got abc"});
  expect_parse_error(start("0x10"), {"start[0]: must be a number"});
  // A tiny number is a number: it underflows to (about) zero.
  EXPECT_NO_THROW(parse_scenario(replace(valid_yaml(), "barrier_gain: 1.0", "barrier_gain: 1.0, planner_margin: 1e-400"), "c"));
  EXPECT_DOUBLE_EQ(parse_scenario(replace(valid_yaml(), "seed: 4", "seed: +7"), "c").run.seed, 7u);
}

TEST(ScenarioLimits, MalformedStructureIsReportedNotCrashed) {
  expect_parse_error(std::string(2000, '[') + std::string(2000, ']'), {"case.yaml:1:", "nested more than"});
  expect_parse_error("a: &x [*x]\n", {"case.yaml:1:8:", "alias"});
  expect_parse_error(valid_yaml() + "---\nname: second\n", {"more than one document"});
  // Aliases of a whole agent are fine as YAML, and caught as duplicate ids.
  expect_parse_error(replace(valid_yaml(), "  - {id: b, start: [9, 1], goal: [1, 5]}\n",
                             "  - &b {id: b, start: [9, 1], goal: [1, 5]}\n  - *b\n"),
                     {"agents[2]", "duplicate agent id 'b'"});
}

TEST(ScenarioLimits, GeometricErrorsCarryTheirPosition) {
  expect_invalid(replace(valid_yaml(), "start: [9, 1]", "start: [5, 5]"),
                 {"case.yaml:9:20: agents[1] (id 'b').start: starts inside or touching wall 'pillar'"});
  expect_invalid(replace(valid_yaml(), "goal: [1, 5]", "goal: [1.5, 8.05]"),
                 {"case.yaml:9:34: agents[1] (id 'b').goal: goal is inside"});
  expect_invalid(replace(valid_yaml(), "start: [9, 1]", "start: [9.9, 1]"),
                 {"case.yaml:9:20: agents[1] (id 'b').start: must lie inside world.bounds"});
  expect_invalid(replace(valid_yaml(), "start: [9, 1]", "start: [1.3, 1]"),
                 {"case.yaml:8:20: agents[0] (id 'a').start: overlaps the start of agents[1] (id 'b') at line 9:20"});
  expect_invalid(replace(valid_yaml(), "goal: [1, 5]", "goal: [8.8, 9]"),
                 {"case.yaml:8:34: agents[0] (id 'a').goal: shares its goal with agents[1] (id 'b') at line 9:34"});
  // Goal enclosed by four thick walls: the planner's message, at the goal.
  std::string y = replace(valid_yaml(), "goal: [1, 5]", "goal: [8, 2]");
  y = replace(y, "    - {from: [0, 8]",
              "    - {from: [7, 1], to: [9, 1], thickness: 0.1}\n    - {from: [9, 1], to: [9, 3], thickness: 0.1}\n"
              "    - {from: [9, 3], to: [7, 3], thickness: 0.1}\n    - {from: [7, 3], to: [7, 1], thickness: 0.1}\n"
              "    - {from: [0, 8]");
  y = replace(y, "start: [9, 1]", "start: [9, 0.5]");
  y = replace(y, "controller: {dt: 0.05,", "controller: {planner_time_limit: 0.2, dt: 0.05,");
  expect_invalid(y, {"case.yaml:13:36: agents[1] (id 'b').goal:", "unreachable"});
}

TEST(ScenarioLimits, PairChecksMatchBruteForceWithMixedRadii) {
  // Random discs of radius 0.05-0.6 m, dense enough for many overlaps.
  Scenario s;
  s.name = "mixed";
  s.source = "mixed";
  s.world.bounds = {Vec2(0, 0), Vec2(60, 60)};
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> pos(1.0, 59.0), rad(0.05, 0.6);
  for (int i = 0; i < 400; ++i) {
    AgentSpec a;
    a.id = "a" + std::to_string(i);
    a.start = Vec2(pos(rng), pos(rng));
    a.goal = Vec2(pos(rng), pos(rng));
    a.radius = i % 50 == 0 ? 0.6 : rad(rng);
    s.agents.push_back(a);
  }
  std::set<std::string> expected;  // "S3/17": starts of agents 3 and 17 overlap
  for (std::size_t i = 0; i < s.agents.size(); ++i)
    for (std::size_t j = i + 1; j < s.agents.size(); ++j) {
      const AgentSpec &a = s.agents[i], &b = s.agents[j];
      const double sep = a.radius + b.radius;
      if ((a.start - b.start).norm() < sep) expected.insert("S" + std::to_string(i) + "/" + std::to_string(j));
      if ((a.goal - b.goal).norm() < sep) expected.insert("G" + std::to_string(i) + "/" + std::to_string(j));
    }
  ASSERT_GT(expected.size(), 20u);
  for (const char kind : {'S', 'G'})  // none left unlisted
    ASSERT_LT(std::count_if(expected.begin(), expected.end(), [&](const std::string& e) { return e[0] == kind; }),
              static_cast<long>(limits::kMaxPairProblems));
  std::set<std::string> found;
  for (const ScenarioProblem& p : find_scenario_problems(s, {false})) {
    unsigned i = 0, j = 0;
    char tail[64];
    if (std::sscanf(p.path.c_str(), "agents[%u] (id '%*[^']').%63s", &i, tail) != 2) continue;
    const std::string what = p.what;
    const auto at = what.find("agents[");
    if (at == std::string::npos || std::sscanf(what.c_str() + at, "agents[%u]", &j) != 1) continue;
    found.insert((std::string(tail) == "start" ? "S" : "G") + std::to_string(i) + "/" + std::to_string(j));
  }
  EXPECT_EQ(found, expected);
}

TEST(ScenarioLimits, EveryAgentOnOnePointStopsListingEarly) {
  // 20000 agents on one spot: 2e8 overlapping pairs, listed up to the cap.
  Scenario s;
  s.name = "pile";
  s.source = "pile";
  s.world.bounds = {Vec2(0, 0), Vec2(100, 100)};
  for (int i = 0; i < 20000; ++i) {
    AgentSpec a;
    a.id = "a" + std::to_string(i);
    a.start = Vec2(50, 50);
    a.goal = Vec2(1 + (i % 196) * 0.5, 1 + (i / 196) * 0.5);  // clear of each other
    s.agents.push_back(a);
  }
  const auto t0 = std::chrono::steady_clock::now();
  const auto problems = find_scenario_problems(s, {false});
  // Speed is measured in benchmarks, not asserted here (docs/scenario-format.md).
  std::printf("[ measure  ] %.3f s\n", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  ASSERT_FALSE(problems.empty());
  std::size_t overlaps = 0;
  for (const auto& p : problems) overlaps += p.what.find("overlaps the start") != std::string::npos;
  EXPECT_EQ(overlaps, limits::kMaxPairProblems);
  bool noted = false;
  for (const auto& p : problems) noted |= p.what.find("more overlapping starts not listed") != std::string::npos;
  EXPECT_TRUE(noted);
}

TEST(ScenarioLimits, TwentyThousandValidAgentsCheckQuickly) {
  // 20k agents 1 m apart in a 150 m square: no problems; the old all-pairs check
  // made 2e8 comparisons here.
  const std::string y = grid_yaml(20000, 150);
  const auto t0 = std::chrono::steady_clock::now();
  const Scenario s = parse_scenario(y, "grid.yaml");
  const auto problems = find_scenario_problems(s, {false});
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(problems.empty()) << ScenarioError(problems).what();
  EXPECT_EQ(s.agents.size(), 20000u);
  EXPECT_EQ(s.marks.starts.size(), 20000u);
  std::printf("[ measure  ] parse + limits + geometry of 20000 agents: %.3f s\n", seconds);
}

TEST(ScenarioLimits, WhatCheckAcceptsAtTheLimitsCanBeSimulated) {
  // The largest world (1 km^2) at the largest coordinates, walls spanning it (the
  // wall index then has 1e6 cells), the largest radius and speed, the smallest dt.
  const std::string y =
      "name: edge\nworld:\n  bounds: {min: [999000, 999000], max: [1000000, 1000000]}\n"
      "  walls:\n    - {from: [999000, 999500], to: [999800, 999500], thickness: 1}\n"
      "    - {polygon: [[999990, 999990], [999995, 999990], [999995, 999995]]}\n"
      "agents:\n"
      "  - {id: a, start: [999100, 999100], goal: [999500, 999900], radius: 40, max_speed: 100, max_accel: 100}\n"
      "  - {id: b, start: [999300, 999100], goal: [999100, 999900], radius: 0.01}\n"
      "controller: {dt: 0.0001, perturbation_radius: 10000}\nrun: {time_limit: 100}\n";
  const Scenario s = parse_scenario(y, "edge.yaml");
  ASSERT_NO_THROW(validate_scenario(s));
  SimulatorOptions o;
  o.controller = ControllerKind::Spgp;
  Simulator sim(s, o);
  for (int t = 0; t < 20; ++t) sim.step();
  EXPECT_EQ(sim.record().ticks, 20);
}

TEST(ScenarioLimits, GeneratorsStayWithinTheLimits) {
  GeneratorParams p;
  p.agents = limits::kMaxAgents + 1;
  EXPECT_THROW(generate_scenario(p), std::invalid_argument);
  p.agents = 100000;
  p.area_per_agent = 20.0;  // 2 km^2
  EXPECT_THROW(generate_scenario(p), std::invalid_argument);
  p.agents = 50;
  p.area_per_agent = 6.0;
  p.agent_template.max_speed = 1000.0;  // beyond kMaxSpeed
  EXPECT_THROW(generate_scenario(p), std::invalid_argument);
  p.agent_template = AgentSpec{};
  p.kind = GeneratedKind::Warehouse;
  const Scenario w = generate_scenario(p);
  EXPECT_TRUE(find_limit_problems(w).empty());
  // A long mini-game queue outgrows the world limit: refused, not written.
  EXPECT_FALSE(find_limit_problems(make_mini_game(MiniGame::Hallway, 20000)).empty());
  // What the writer writes, the loader reads back (ids, names, numbers).
  EXPECT_NO_THROW(parse_scenario(scenario_to_yaml(w), "w.yaml"));
}

TEST(ScenarioLimits, InCodeScenariosAreCheckedToo) {
  Scenario s = parse_scenario(valid_yaml(), "case.yaml");
  s.agents[1].radius = 1e300;
  s.agents[0].start = Vec2(std::nan(""), 0);
  s.controller.dt = 0.0;
  const auto problems = find_scenario_problems(s);
  const std::string all = ScenarioError(problems).what();
  EXPECT_NE(all.find("agents[1] (id 'b').radius: out of range"), std::string::npos) << all;
  EXPECT_NE(all.find("agents[0] (id 'a').start[0]: out of range"), std::string::npos) << all;
  EXPECT_NE(all.find("controller.dt: must be >= 0.0001"), std::string::npos) << all;
}
