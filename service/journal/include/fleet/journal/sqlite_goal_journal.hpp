#pragma once
// The daemon's journal of accepted goals and tasks: an SQLite database file (WAL,
// synchronous FULL: a goal or task recorded has reached the disk before the daemon
// answers "accepted"). One row per agent, its newest accepted goal; one row per task,
// where it stands; the world's name is kept beside them, so that a journal is never
// read back into another world. docs/operations.md.
#include <cstdint>
#include <string>
#include <vector>

#include "fleet/coordination/goal_journal.hpp"
#include "fleet/lifelong/task_journal.hpp"

struct sqlite3;

namespace fleet {

class SqliteGoalJournal final : public GoalJournal, public TaskJournal {
 public:
  /// Opens the journal at `path`, creating it (and nothing else: its directory must
  /// exist), for the world named `world`. Throws std::runtime_error naming the file
  /// and what is wrong: it cannot be opened or written, it is not a goal journal, it
  /// was written by a newer format, or it holds the goals of another world.
  SqliteGoalJournal(const std::string& path, const std::string& world);
  ~SqliteGoalJournal() override;
  SqliteGoalJournal(const SqliteGoalJournal&) = delete;
  SqliteGoalJournal& operator=(const SqliteGoalJournal&) = delete;

  /// Waits at most 50 ms for another process's write lock on the file (an operator's
  /// open transaction): past it, false with SQLite's reason ("database is locked").
  bool record(const JournaledGoal& g, std::string* error) override;

  /// Inserts or replaces the task's row (the same lock wait as record).
  bool record_task(const JournaledTask& t, std::string* error) override;
  /// The tasks recorded, in the order they were first accepted; a row that cannot be
  /// read back as a task is left out, and why is added to `skipped`.
  std::vector<JournaledTask> tasks(std::vector<std::string>* skipped = nullptr) const;

  /// The goals recorded, one per agent, in the order they were accepted. A row that is
  /// not a goal (an empty id, coordinates that are not numbers) is left out, and why
  /// is added to `skipped`.
  std::vector<JournaledGoal> goals(std::vector<std::string>* skipped = nullptr) const;
  const std::string& path() const { return path_; }
  /// Goals recorded by this process.
  std::uint64_t records() const { return records_; }

 private:
  void exec(const char* sql, const char* what) const;
  std::string path_;
  sqlite3* db_ = nullptr;
  std::uint64_t records_ = 0;
};

}  // namespace fleet
