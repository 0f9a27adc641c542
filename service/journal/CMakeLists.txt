# The daemon's journal of accepted goals (docs/operations.md "Accepted goals survive
# the daemon"): SQLite behind the core's GoalJournal; no DDS here.
add_library(fleet_journal STATIC src/sqlite_goal_journal.cpp)
target_include_directories(fleet_journal PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fleet_journal PUBLIC fleet_core PRIVATE SQLite::SQLite3)
