// fleet_bench_journal (Google Benchmark): what recording an accepted goal costs the
// daemon's loop (fleet_daemon --journal): one SQLite upsert in its own transaction,
// durable on return (write-ahead log, synchronous FULL: an fsync of the log). The file
// is in $TMPDIR (default /tmp); give the journal's own disk to measure that one.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "fleet/journal/sqlite_goal_journal.hpp"

namespace {

std::string scratch_file() {
  const char* tmp = std::getenv("TMPDIR");
  return std::string(tmp ? tmp : "/tmp") + "/fleet_bench_journal_" + std::to_string(getpid()) + ".sqlite";
}

void remove_journal(const std::string& f) {
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(f + suffix);
}

void BM_RecordGoal(benchmark::State& state) {
  const std::string file = scratch_file();
  remove_journal(file);
  {
    fleet::SqliteGoalJournal journal(file, "bench");
    const int agents = static_cast<int>(state.range(0));
    int k = 0;
    std::string error;
    for (auto _ : state) {
      const fleet::JournaledGoal g{"agent_" + std::to_string(k % agents), fleet::Vec2(0.01 * k, -0.02 * k),
                                   "goal request " + std::to_string(k)};
      if (!journal.record(g, &error)) state.SkipWithError(error.c_str());
      ++k;
    }
  }
  remove_journal(file);
}
BENCHMARK(BM_RecordGoal)->Arg(10)->Arg(1000)->Unit(benchmark::kMicrosecond)->UseRealTime();

void BM_ReadBack(benchmark::State& state) {
  const std::string file = scratch_file();
  remove_journal(file);
  const int agents = static_cast<int>(state.range(0));
  {
    fleet::SqliteGoalJournal journal(file, "bench");
    std::string error;
    for (int k = 0; k < agents; ++k)
      journal.record({"agent_" + std::to_string(k), fleet::Vec2(0.5 * k, 0.25), "goal request " + std::to_string(k)},
                     &error);
  }
  for (auto _ : state) {
    fleet::SqliteGoalJournal journal(file, "bench");  // what a daemon does at start
    benchmark::DoNotOptimize(journal.goals());
  }
  remove_journal(file);
}
BENCHMARK(BM_ReadBack)->Arg(10)->Arg(1000)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
