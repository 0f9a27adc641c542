add_executable(tool_tests job_pool_test.cpp)
target_link_libraries(tool_tests PRIVATE fleet_tool_support GTest::gtest_main)
gtest_discover_tests(tool_tests DISCOVERY_TIMEOUT 60)

# The paper's experiments end to end, at smoke size (about 10 s).
add_test(NAME experiments_smoke
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/experiments_smoke.sh $<TARGET_FILE:fleet_experiments>
                 ${FLEET_SCENARIO_DIR})
set_tests_properties(experiments_smoke PROPERTIES TIMEOUT 300)

# The tools' exit codes on hostile scenario files (a few seconds; no DDS traffic:
# fleet_launch refuses the file before starting any process).
add_test(NAME scenario_exit_codes
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scenario_exit_codes.sh $<TARGET_FILE:fleet_scenario>
                 $<TARGET_FILE:fleet_sim> ${FLEET_SCENARIO_DIR} $<TARGET_FILE:fleet_launch>)
set_tests_properties(scenario_exit_codes PROPERTIES TIMEOUT 120)

# A crowd's failed solves must not brake into an overlap (about 35 s: a 96-agent run).
add_test(NAME crowd_fallback_regression
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/crowd_fallback_regression.sh $<TARGET_FILE:fleet_scenario>
                 $<TARGET_FILE:fleet_sim>)
set_tests_properties(crowd_fallback_regression PROPERTIES TIMEOUT 300)
