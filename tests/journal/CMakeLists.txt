# The goal journal's SQLite adapter (service/journal), on files in a scratch directory.
add_executable(journal_tests sqlite_goal_journal_test.cpp)
target_link_libraries(journal_tests PRIVATE fleet_journal SQLite::SQLite3 GTest::gtest_main)
gtest_discover_tests(journal_tests DISCOVERY_TIMEOUT 60)
