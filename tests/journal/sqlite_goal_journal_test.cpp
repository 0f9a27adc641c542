// The daemon's goal journal on real files: what is recorded is read back by the next
// process, even after a crash, and a file that is not this world's journal is refused
// by name before anything is written.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "fleet/journal/sqlite_goal_journal.hpp"

namespace fleet {
namespace {

struct Journal : ::testing::Test {
  std::string dir;
  std::string file;
  void SetUp() override {
    dir = std::filesystem::temp_directory_path().string() + "/fleet_journal_test_" + std::to_string(getpid()) + "_" +
          ::testing::UnitTest::GetInstance()->current_test_info()->name();
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    file = dir + "/goals.sqlite";
  }
  void TearDown() override { std::filesystem::remove_all(dir); }
  /// Runs `sql` on the file with SQLite itself (a tampered or foreign file).
  void sql(const std::string& text) const {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(file.c_str(), &db), SQLITE_OK);
    char* error = nullptr;
    const int rc = sqlite3_exec(db, text.c_str(), nullptr, nullptr, &error);
    const std::string why = error ? error : "";
    sqlite3_free(error);
    sqlite3_close(db);
    ASSERT_EQ(rc, SQLITE_OK) << why;
  }
  std::string refusal(const std::string& world) const {
    try {
      SqliteGoalJournal j(file, world);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(Journal, TheNextProcessReadsTheNewestGoalOfEachAgentInTheOrderTheyWereAccepted) {
  {
    SqliteGoalJournal j(file, "doorway");
    EXPECT_TRUE(j.goals().empty());
    std::string error;
    ASSERT_TRUE(j.record({"a", Vec2(-3, 2), "goal request 1"}, &error)) << error;
    ASSERT_TRUE(j.record({"b", Vec2(1.5, -0.25), "web goal 1"}, &error)) << error;
    ASSERT_TRUE(j.record({"a", Vec2(3, -2), "goal request 2"}, &error)) << error;
    EXPECT_EQ(j.records(), 3u);
  }
  SqliteGoalJournal j(file, "doorway");
  const std::vector<JournaledGoal> g = j.goals();
  ASSERT_EQ(g.size(), 2u);
  EXPECT_EQ(g[0].agent_id, "b");
  EXPECT_EQ(g[0].goal, Vec2(1.5, -0.25));
  EXPECT_EQ(g[0].request, "web goal 1");
  EXPECT_EQ(g[1].agent_id, "a");
  EXPECT_EQ(g[1].goal, Vec2(3, -2)) << "the newest goal of a supersedes its older one";
  EXPECT_EQ(g[1].request, "goal request 2");
  EXPECT_EQ(j.records(), 0u);
}

TEST_F(Journal, ARecordSurvivesTheProcessDyingWithoutClosingTheFile) {
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    SqliteGoalJournal j(file, "doorway");
    std::string error;
    const bool ok = j.record({"a", Vec2(-3, 2), "goal request 535331855"}, &error);
    _exit(ok ? 0 : 1);  // no destructor, no close: as kill -9 right after the answer
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  SqliteGoalJournal j(file, "doorway");
  const std::vector<JournaledGoal> g = j.goals();
  ASSERT_EQ(g.size(), 1u);
  EXPECT_EQ(g[0].agent_id, "a");
  EXPECT_EQ(g[0].goal, Vec2(-3, 2));
}

TEST_F(Journal, AnotherWritersLockFailsARecordQuicklyWithTheReasonAndReadersDoNotBlockIt) {
  SqliteGoalJournal j(file, "doorway");
  std::string error;
  ASSERT_TRUE(j.record({"a", Vec2(-3, 2), "goal request 1"}, &error)) << error;
  sqlite3* other = nullptr;
  ASSERT_EQ(sqlite3_open(file.c_str(), &other), SQLITE_OK);
  // A reader in the middle of a read transaction: the write-ahead log lets the record through.
  ASSERT_EQ(sqlite3_exec(other, "BEGIN; SELECT count(*) FROM goals;", nullptr, nullptr, nullptr), SQLITE_OK);
  EXPECT_TRUE(j.record({"a", Vec2(3, -2), "goal request 2"}, &error)) << error;
  ASSERT_EQ(sqlite3_exec(other, "COMMIT; BEGIN IMMEDIATE;", nullptr, nullptr, nullptr), SQLITE_OK);  // a writer
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(j.record({"b", Vec2(1, 1), "goal request 3"}, &error));
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_NE(error.find(file + ": database is locked"), std::string::npos) << error;
  EXPECT_LT(waited, 1.0) << "a record held the daemon's loop for " << waited << " s";
  sqlite3_exec(other, "ROLLBACK", nullptr, nullptr, nullptr);
  sqlite3_close(other);
  EXPECT_TRUE(j.record({"b", Vec2(1, 1), "goal request 4"}, &error)) << error;
  EXPECT_EQ(j.goals().size(), 2u);
}

TEST_F(Journal, AnotherWorldsJournalIsRefusedByName) {
  { SqliteGoalJournal j(file, "doorway"); }
  EXPECT_EQ(refusal("hallway"), "goal journal " + file +
                                    ": holds the goals of world 'doorway', not of 'hallway': give each world its "
                                    "own journal file");
  EXPECT_EQ(refusal("doorway"), "");
}

TEST_F(Journal, AFileThatIsNotAJournalIsRefusedAndLeftAsItWas) {
  std::ofstream(file) << "name: doorway\nworld: {}\n this is a scenario, not a database\n";
  const auto size = std::filesystem::file_size(file);
  EXPECT_EQ(refusal("doorway"), "goal journal " + file + ": file is not a database");
  EXPECT_EQ(std::filesystem::file_size(file), size);

  std::filesystem::remove(file);
  sql("CREATE TABLE orders(id INTEGER PRIMARY KEY, item TEXT);");
  EXPECT_EQ(refusal("doorway"),
            "goal journal " + file + ": is an SQLite database of something else, not a fleet goal journal");

  std::filesystem::remove(file);
  { SqliteGoalJournal j(file, "doorway"); }
  sql("PRAGMA user_version = 7;");
  EXPECT_EQ(refusal("doorway"), "goal journal " + file + ": is in format 7, newer than this daemon's (2)");
}

TEST_F(Journal, AFileThatCannotBeCreatedIsNamed) {
  file = dir + "/no/such/dir/goals.sqlite";
  EXPECT_EQ(refusal("doorway").rfind("goal journal " + file + ": cannot be opened: ", 0), 0u) << refusal("doorway");
}

TEST_F(Journal, RowsThatAreNotGoalsAreLeftOutWithTheReason) {
  {
    SqliteGoalJournal j(file, "doorway");
    std::string error;
    ASSERT_TRUE(j.record({"a", Vec2(-3, 2), "goal request 1"}, &error)) << error;
  }
  sql("INSERT INTO goals VALUES('b', 'left', 2, 'goal request 2', '2026-12-24T00:00:00Z', 5);"
      "INSERT INTO goals VALUES('', 1, 2, 'goal request 3', '2026-12-24T00:00:00Z', 6);");
  SqliteGoalJournal j(file, "doorway");
  std::vector<std::string> skipped;
  const std::vector<JournaledGoal> g = j.goals(&skipped);
  ASSERT_EQ(g.size(), 1u);
  EXPECT_EQ(g[0].agent_id, "a");
  EXPECT_EQ(skipped, (std::vector<std::string>{"agent 'b': x or y is not a number", "a row with an empty agent id"}));
}

// Issue 23: tasks in the same file, where each stands, read back by the next process.
TEST_F(Journal, TheNextProcessReadsEveryTaskWhereItStood) {
  Task patrol{"patrol-1", {{Vec2(1.0 / 3.0, -2.5), 1.5}, {Vec2(4, 1e-9), 0.0}}, true, 3, "b"};
  Task pick{"t7", {{Vec2(-1, 2), 2.0}}, false, 0, ""};
  {
    SqliteGoalJournal j(file, "doorway");
    std::string error;
    ASSERT_TRUE(j.record_task({patrol, TaskState::Queued, 0, 0, "", ""}, &error)) << error;
    ASSERT_TRUE(j.record_task({pick, TaskState::Queued, 0, 0, "", ""}, &error)) << error;
    ASSERT_TRUE(j.record_task({patrol, TaskState::Active, 1, 4, "b", ""}, &error)) << error;
    ASSERT_TRUE(j.record_task({pick, TaskState::Cancelled, 0, 0, "a", "unreachable from a"}, &error)) << error;
    ASSERT_TRUE(j.record({"a", Vec2(3, -2), "goal request 2"}, &error)) << error;
  }
  SqliteGoalJournal j(file, "doorway");
  const std::vector<JournaledTask> t = j.tasks();
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[0].task.id, "patrol-1") << "in the order first accepted";
  ASSERT_EQ(t[0].task.stops.size(), 2u);
  EXPECT_EQ(t[0].task.stops[0].position, Vec2(1.0 / 3.0, -2.5)) << "coordinates round-trip exactly";
  EXPECT_EQ(t[0].task.stops[0].dwell_s, 1.5);
  EXPECT_EQ(t[0].task.stops[1].position, Vec2(4, 1e-9));
  EXPECT_TRUE(t[0].task.repeat);
  EXPECT_EQ(t[0].task.priority, 3);
  EXPECT_EQ(t[0].task.agent, "b");
  EXPECT_EQ(t[0].state, TaskState::Active);
  EXPECT_EQ(t[0].stop, 1u);
  EXPECT_EQ(t[0].laps, 4u);
  EXPECT_EQ(t[0].agent, "b");
  EXPECT_EQ(t[1].state, TaskState::Cancelled);
  EXPECT_EQ(t[1].reason, "unreachable from a");
  EXPECT_EQ(j.goals().size(), 1u) << "goals and tasks side by side";
}

TEST_F(Journal, AFormatOneJournalGainsTheTasksTableAndKeepsItsGoals) {
  sql("CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);"
      "CREATE TABLE goals(agent_id TEXT PRIMARY KEY, x REAL NOT NULL, y REAL NOT NULL, request TEXT NOT NULL,"
      " accepted_at TEXT NOT NULL, seq INTEGER NOT NULL);"
      "INSERT INTO meta VALUES('world', 'doorway');"
      "INSERT INTO goals VALUES('a', 1, 2, 'goal request 1', '2026-12-01T00:00:00Z', 1);"
      "PRAGMA application_id = 1179404116; PRAGMA user_version = 1;");
  SqliteGoalJournal j(file, "doorway");
  ASSERT_EQ(j.goals().size(), 1u);
  std::string error;
  EXPECT_TRUE(j.record_task({Task{"t1", {{Vec2(0, 0), 0.0}}, false, 0, ""}, TaskState::Queued, 0, 0, "", ""}, &error))
      << error;
  EXPECT_EQ(j.tasks().size(), 1u);
}

TEST_F(Journal, TaskRowsThatAreNotTasksAreLeftOutWithTheReason) {
  { SqliteGoalJournal j(file, "doorway"); }
  sql("INSERT INTO tasks VALUES('t1', '1 2 0;3 x 1', 0, 0, '', 'queued', 0, 0, '', '', '', 1);"
      "INSERT INTO tasks VALUES('t2', '1 2 0', 0, 0, '', 'lost', 0, 0, '', '', '', 2);"
      "INSERT INTO tasks VALUES('t3', '1 2 0', 0, 0, '', 'done', 0, 0, 'a', '', '', 3);");
  SqliteGoalJournal j(file, "doorway");
  std::vector<std::string> skipped;
  const std::vector<JournaledTask> t = j.tasks(&skipped);
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0].task.id, "t3");
  EXPECT_EQ(skipped, (std::vector<std::string>{"task 't1': its stops are not \"x y dwell\" numbers",
                                               "task 't2': unknown state 'lost'"}));
}

}  // namespace
}  // namespace fleet
