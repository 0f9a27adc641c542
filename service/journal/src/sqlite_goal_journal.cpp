#include "fleet/journal/sqlite_goal_journal.hpp"

#include <sqlite3.h>

#include <algorithm>
#include <iomanip>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace fleet {

namespace {
/// Marks the file as ours (PRAGMA application_id), and its layout's version.
constexpr int kApplicationId = 0x464c4754;  // "FLGT"
constexpr int kFormat = 2;  // 2: the tasks table
/// ms a record waits for another writer's lock before it fails.
constexpr int kRecordWaitMs = 50;

struct Finalize {
  void operator()(sqlite3_stmt* s) const { sqlite3_finalize(s); }
};
using Statement = std::unique_ptr<sqlite3_stmt, Finalize>;

Statement prepare(sqlite3* db, const char* sql) {
  sqlite3_stmt* s = nullptr;
  if (sqlite3_prepare_v2(db, sql, -1, &s, nullptr) != SQLITE_OK) {
    sqlite3_finalize(s);
    throw std::runtime_error(sqlite3_errmsg(db));
  }
  return Statement(s);
}

int pragma_int(sqlite3* db, const char* sql) {
  Statement s = prepare(db, sql);
  const int rc = sqlite3_step(s.get());
  if (rc == SQLITE_ROW) return sqlite3_column_int(s.get(), 0);
  if (rc == SQLITE_DONE) return 0;
  throw std::runtime_error(sqlite3_errmsg(db));
}

bool is_number(sqlite3_stmt* s, int column) {
  const int t = sqlite3_column_type(s, column);
  return t == SQLITE_FLOAT || t == SQLITE_INTEGER;
}

std::string text(sqlite3_stmt* s, int column) {
  const unsigned char* p = sqlite3_column_text(s, column);
  return p ? std::string(reinterpret_cast<const char*>(p),
                         static_cast<std::size_t>(sqlite3_column_bytes(s, column)))
           : std::string();
}
}  // namespace

SqliteGoalJournal::SqliteGoalJournal(const std::string& path, const std::string& world)
    : path_(path) {
  auto failure = [&](const std::string& why) {
    return std::runtime_error("goal journal " + path + ": " + why);
  };
  const int flags = SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX;
  if (sqlite3_open_v2(path.c_str(), &db_, flags, nullptr) != SQLITE_OK) {
    const std::string why = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw failure("cannot be opened: " + why);
  }
  try {
    sqlite3_busy_timeout(db_, 2000);  // at start, another process's transaction may be finishing
    if (sqlite3_db_readonly(db_, "main") == 1) throw std::runtime_error("cannot be written");
    // A file that is not a database fails at its first read, here.
    const int app = pragma_int(db_, "PRAGMA application_id");
    const int format = pragma_int(db_, "PRAGMA user_version");
    const int tables = pragma_int(db_, "SELECT count(*) FROM sqlite_master");
    if (app != kApplicationId && tables > 0)
      throw std::runtime_error("is an SQLite database of something else, not a fleet goal journal");
    if (app == kApplicationId && format > kFormat)
      throw std::runtime_error("is in format " + std::to_string(format) +
                               ", newer than this daemon's (" + std::to_string(kFormat) + ")");
    exec("PRAGMA journal_mode=WAL", "cannot use write-ahead logging");
    exec("PRAGMA synchronous=FULL", "cannot be made durable");
    exec(
        "BEGIN IMMEDIATE;"
        "CREATE TABLE IF NOT EXISTS meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);"
        "CREATE TABLE IF NOT EXISTS goals(agent_id TEXT PRIMARY KEY, x REAL NOT NULL, y REAL NOT "
        "NULL,"
        " request TEXT NOT NULL, accepted_at TEXT NOT NULL, seq INTEGER NOT NULL);"
        "CREATE TABLE IF NOT EXISTS tasks(task_id TEXT PRIMARY KEY, stops TEXT NOT NULL, repeat INTEGER NOT NULL,"
        " priority INTEGER NOT NULL, agent TEXT NOT NULL, state TEXT NOT NULL, stop INTEGER NOT NULL,"
        " laps INTEGER NOT NULL, doer TEXT NOT NULL, reason TEXT NOT NULL, updated_at TEXT NOT NULL,"
        " seq INTEGER NOT NULL);"
        "PRAGMA application_id = 1179404116; PRAGMA user_version = 2;",
        "cannot be set up");
    static_assert(kApplicationId == 1179404116 && kFormat == 2, "the set-up above writes these");
    Statement get = prepare(db_, "SELECT value FROM meta WHERE key = 'world'");
    if (sqlite3_step(get.get()) == SQLITE_ROW) {
      const std::string theirs = text(get.get(), 0);
      if (theirs != world)
        throw std::runtime_error("holds the goals of world '" + theirs + "', not of '" + world +
                                 "': give each world its own journal file");
    } else {
      Statement put = prepare(db_, "INSERT INTO meta(key, value) VALUES('world', ?1)");
      sqlite3_bind_text(put.get(), 1, world.c_str(), static_cast<int>(world.size()),
                        SQLITE_TRANSIENT);
      if (sqlite3_step(put.get()) != SQLITE_DONE) throw std::runtime_error(sqlite3_errmsg(db_));
    }
    get.reset();
    exec("COMMIT", "cannot be set up");
    // On the daemon's loop a record waits at most this long for another process's write
    // lock (readers never block it in WAL mode): past it the goal is refused, named.
    sqlite3_busy_timeout(db_, kRecordWaitMs);
  } catch (const std::exception& e) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw failure(e.what());
  }
}

SqliteGoalJournal::~SqliteGoalJournal() { sqlite3_close(db_); }

void SqliteGoalJournal::exec(const char* sql, const char* what) const {
  char* message = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &message) == SQLITE_OK) return;
  const std::string why =
      std::string(what) + " (" + (message ? message : sqlite3_errmsg(db_)) + ")";
  sqlite3_free(message);
  sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);  // no-op outside a transaction
  throw std::runtime_error(why);
}

bool SqliteGoalJournal::record(const JournaledGoal& g, std::string* error) {
  try {
    // One statement: its own transaction, on the disk (synchronous FULL) when it returns.
    Statement s = prepare(
        db_,
        "INSERT INTO goals(agent_id, x, y, request, accepted_at, seq) VALUES(?1, ?2, ?3, ?4, "
        "strftime('%Y-%m-%dT%H:%M:%fZ', 'now'), (SELECT coalesce(max(seq), 0) + 1 FROM goals)) "
        "ON CONFLICT(agent_id) DO UPDATE SET x = excluded.x, y = excluded.y, "
        "request = excluded.request, accepted_at = excluded.accepted_at, seq = excluded.seq");
    sqlite3_bind_text(s.get(), 1, g.agent_id.c_str(), static_cast<int>(g.agent_id.size()),
                      SQLITE_TRANSIENT);
    sqlite3_bind_double(s.get(), 2, g.goal.x());
    sqlite3_bind_double(s.get(), 3, g.goal.y());
    sqlite3_bind_text(s.get(), 4, g.request.c_str(), static_cast<int>(g.request.size()),
                      SQLITE_TRANSIENT);
    if (sqlite3_step(s.get()) != SQLITE_DONE) throw std::runtime_error(sqlite3_errmsg(db_));
  } catch (const std::exception& e) {
    if (error) *error = path_ + ": " + e.what();
    return false;
  }
  ++records_;
  return true;
}

namespace {
/// Stops as text: "x y dwell" per stop, ';' between, every number round-trip exact.
std::string stops_text(const std::vector<TaskStop>& stops) {
  std::ostringstream os;
  os << std::setprecision(17);
  for (std::size_t k = 0; k < stops.size(); ++k)
    os << (k ? ";" : "") << stops[k].position.x() << ' ' << stops[k].position.y() << ' ' << stops[k].dwell_s;
  return os.str();
}

bool parse_stops(const std::string& text, std::vector<TaskStop>& out) {
  std::istringstream is(text);
  std::string one;
  while (std::getline(is, one, ';')) {
    std::istringstream ss(one);
    double x, y, dwell;
    if (!(ss >> x >> y >> dwell)) return false;
    out.push_back({Vec2(x, y), dwell});
  }
  return !out.empty();
}

std::optional<TaskState> state_named(const std::string& s) {
  for (const TaskState t : {TaskState::Queued, TaskState::Active, TaskState::Done, TaskState::Cancelled})
    if (s == to_string(t)) return t;
  return std::nullopt;
}

void bind_text(sqlite3_stmt* s, int at, const std::string& v) {
  sqlite3_bind_text(s, at, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
}
}  // namespace

bool SqliteGoalJournal::record_task(const JournaledTask& t, std::string* error) {
  try {
    Statement s = prepare(
        db_,
        "INSERT INTO tasks(task_id, stops, repeat, priority, agent, state, stop, laps, doer, reason, updated_at, seq) "
        "VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, strftime('%Y-%m-%dT%H:%M:%fZ', 'now'), "
        "(SELECT coalesce(max(seq), 0) + 1 FROM tasks)) "
        "ON CONFLICT(task_id) DO UPDATE SET state = excluded.state, stop = excluded.stop, laps = excluded.laps, "
        "doer = excluded.doer, reason = excluded.reason, updated_at = excluded.updated_at");
    bind_text(s.get(), 1, t.task.id);
    bind_text(s.get(), 2, stops_text(t.task.stops));
    sqlite3_bind_int(s.get(), 3, t.task.repeat ? 1 : 0);
    sqlite3_bind_int(s.get(), 4, t.task.priority);
    bind_text(s.get(), 5, t.task.agent);
    bind_text(s.get(), 6, to_string(t.state));
    sqlite3_bind_int64(s.get(), 7, static_cast<sqlite3_int64>(t.stop));
    sqlite3_bind_int64(s.get(), 8, static_cast<sqlite3_int64>(t.laps));
    bind_text(s.get(), 9, t.agent);
    bind_text(s.get(), 10, t.reason);
    if (sqlite3_step(s.get()) != SQLITE_DONE) throw std::runtime_error(sqlite3_errmsg(db_));
  } catch (const std::exception& e) {
    if (error) *error = path_ + ": " + e.what();
    return false;
  }
  ++records_;
  return true;
}

std::vector<JournaledTask> SqliteGoalJournal::tasks(std::vector<std::string>* skipped) const {
  std::vector<JournaledTask> out;
  Statement s = prepare(db_,
                        "SELECT task_id, stops, repeat, priority, agent, state, stop, laps, doer, reason FROM tasks "
                        "ORDER BY seq");
  int rc;
  while ((rc = sqlite3_step(s.get())) == SQLITE_ROW) {
    JournaledTask t;
    t.task.id = text(s.get(), 0);
    const std::optional<TaskState> state = state_named(text(s.get(), 5));
    std::string why;
    if (t.task.id.empty())
      why = "a task row with an empty id";
    else if (!parse_stops(text(s.get(), 1), t.task.stops))
      why = "task '" + t.task.id + "': its stops are not \"x y dwell\" numbers";
    else if (!state)
      why = "task '" + t.task.id + "': unknown state '" + text(s.get(), 5) + "'";
    if (!why.empty()) {
      if (skipped) skipped->push_back(why);
      continue;
    }
    t.task.repeat = sqlite3_column_int(s.get(), 2) != 0;
    t.task.priority = sqlite3_column_int(s.get(), 3);
    t.task.agent = text(s.get(), 4);
    t.state = *state;
    t.stop = static_cast<std::size_t>(std::max<sqlite3_int64>(0, sqlite3_column_int64(s.get(), 6)));
    t.laps = static_cast<std::uint64_t>(std::max<sqlite3_int64>(0, sqlite3_column_int64(s.get(), 7)));
    t.agent = text(s.get(), 8);
    t.reason = text(s.get(), 9);
    out.push_back(std::move(t));
  }
  if (rc != SQLITE_DONE)
    throw std::runtime_error("task journal " + path_ + ": cannot be read: " + sqlite3_errmsg(db_));
  return out;
}

std::vector<JournaledGoal> SqliteGoalJournal::goals(std::vector<std::string>* skipped) const {
  std::vector<JournaledGoal> out;
  Statement s = prepare(db_, "SELECT agent_id, x, y, request FROM goals ORDER BY seq");
  int rc;
  while ((rc = sqlite3_step(s.get())) == SQLITE_ROW) {
    const std::string id = text(s.get(), 0);
    std::string why;
    if (id.empty())
      why = "a row with an empty agent id";
    else if (!is_number(s.get(), 1) || !is_number(s.get(), 2))
      why = "agent '" + id + "': x or y is not a number";
    if (!why.empty()) {
      if (skipped) skipped->push_back(why);
      continue;
    }
    JournaledGoal g;
    g.agent_id = id;
    g.goal = Vec2(sqlite3_column_double(s.get(), 1), sqlite3_column_double(s.get(), 2));
    g.request = text(s.get(), 3);
    if (g.request.empty()) g.request = "goal";
    out.push_back(std::move(g));
  }
  if (rc != SQLITE_DONE)
    throw std::runtime_error("goal journal " + path_ + ": cannot be read: " + sqlite3_errmsg(db_));
  return out;
}

}  // namespace fleet
