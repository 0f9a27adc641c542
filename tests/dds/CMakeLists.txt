# The agent_id content filters, in process (no DDS traffic).
add_executable(dds_unit_tests id_filter_test.cpp security_log_test.cpp)
target_link_libraries(dds_unit_tests PRIVATE fleet_dds GTest::gtest_main)
gtest_discover_tests(dds_unit_tests DISCOVERY_TIMEOUT 60)

# The launcher's child processes and their logs (no DDS).
add_executable(process_group_tests process_group_test.cpp)
target_link_libraries(process_group_tests PRIVATE fleet_launch_lib GTest::gtest_main)
gtest_discover_tests(process_group_tests DISCOVERY_TIMEOUT 60)

# DDS integration tests: real daemon and agent processes, one domain id per test.
add_executable(dds_integration_tests dds_integration_test.cpp)
target_link_libraries(dds_integration_tests PRIVATE fleet_launch_lib GTest::gtest_main)
target_compile_definitions(dds_integration_tests PRIVATE FLEET_SCENARIO_DIR="${FLEET_SCENARIO_DIR}"
  FLEET_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(dds_integration_tests fleet_daemon fleet_agent)
gtest_discover_tests(dds_integration_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS dds)

add_executable(dds_realtime_tests dds_realtime_test.cpp)
target_link_libraries(dds_realtime_tests PRIVATE fleet_launch_lib GTest::gtest_main)
target_compile_definitions(dds_realtime_tests PRIVATE FLEET_SCENARIO_DIR="${FLEET_SCENARIO_DIR}")
add_dependencies(dds_realtime_tests fleet_daemon fleet_agent)
gtest_discover_tests(dds_realtime_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS dds RUN_SERIAL TRUE)

# A primary and a standby daemon (docs/operations.md, "A standby daemon"): the primary
# killed or stopped mid-run (domains 175-180). Real time: alone.
add_executable(dds_failover_tests dds_failover_test.cpp)
target_link_libraries(dds_failover_tests PRIVATE fleet_launch_lib GTest::gtest_main)
target_compile_definitions(dds_failover_tests PRIVATE FLEET_SCENARIO_DIR="${FLEET_SCENARIO_DIR}"
  FLEET_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
  FLEET_MAKE_PKI="${PROJECT_SOURCE_DIR}/deploy/security/make-fleet-pki.sh")
add_dependencies(dds_failover_tests fleet_daemon fleet_agent fleet_ctl)
gtest_discover_tests(dds_failover_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS dds-failover RUN_SERIAL TRUE)

# More agents than Fast DDS's default limits served (14 processes, 120 in swarms):
# real time, so alone as well.
add_executable(dds_scale_tests dds_scale_test.cpp)
target_link_libraries(dds_scale_tests PRIVATE fleet_launch_lib nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(dds_scale_tests PRIVATE FLEET_SCENARIO_DIR="${FLEET_SCENARIO_DIR}")
add_dependencies(dds_scale_tests fleet_daemon fleet_agent fleet_agent_swarm fleet_launch)
gtest_discover_tests(dds_scale_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS dds RUN_SERIAL TRUE)

# DDS Security (docs/security.md): credentials made by deploy/security/make-fleet-pki.sh,
# secured daemon and agents, outsiders and a compromised agent certificate.
add_executable(dds_security_tests dds_security_test.cpp)
target_link_libraries(dds_security_tests PRIVATE fleet_launch_lib GTest::gtest_main)
target_compile_definitions(dds_security_tests PRIVATE FLEET_SCENARIO_DIR="${FLEET_SCENARIO_DIR}"
  FLEET_MAKE_PKI="${PROJECT_SOURCE_DIR}/deploy/security/make-fleet-pki.sh"
  FLEET_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(dds_security_tests fleet_daemon fleet_agent fleet_agent_swarm)
# Not beside the fleet_ctl tests (their many short-lived participants): a secured
# handshake stalled for good there once.
gtest_discover_tests(dds_security_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS security
  RESOURCE_LOCK fleet_ctl_domains)

# What a passive listener learns, secured and not (deploy/security/wire-check.sh, docs/
# security.md "What the wire still shows"): two lockstep doorway runs captured on lo,
# domain 137. Needs root and tcpdump; skipped otherwise (exit 77, printing why).
add_test(NAME Security.TheWireShowsWhatTheDocsSayAndHidesTheRest
         COMMAND ${PROJECT_SOURCE_DIR}/deploy/security/wire-check.sh --bin $<TARGET_FILE_DIR:fleet_daemon>
                 --domain 137 --out ${CMAKE_BINARY_DIR}/wire-check)
set_tests_properties(Security.TheWireShowsWhatTheDocsSayAndHidesTheRest PROPERTIES
                     LABELS security SKIP_RETURN_CODE 77 TIMEOUT 300 RESOURCE_LOCK fleet_ctl_domains)

# A Cyclone DDS agent (agents/cyclone, docs/interop.md) beside fleet_agents, lockstep and
# real time (domains 124, 125); only where fleet_cyclone_agent is built. Run alone: one
# of them keeps wall-clock time.
if(TARGET fleet_cyclone_agent)
  add_executable(dds_cyclone_tests dds_cyclone_test.cpp)
  target_link_libraries(dds_cyclone_tests PRIVATE fleet_launch_lib GTest::gtest_main)
  target_compile_definitions(dds_cyclone_tests PRIVATE FLEET_SCENARIO_DIR="${FLEET_SCENARIO_DIR}"
    FLEET_CYCLONE_CONFIG="${PROJECT_SOURCE_DIR}/deploy/cyclonedds/local_host.xml")
  add_dependencies(dds_cyclone_tests fleet_daemon fleet_agent fleet_cyclone_agent)
  gtest_discover_tests(dds_cyclone_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS dds RUN_SERIAL TRUE)
endif()

# fleet_daemon --ros2-names at the wire level (docs/interop.md, "ROS 2"): a plain Fast DDS
# reader with ROS 2's topic and type names (domain 126).
add_executable(dds_ros2_tests dds_ros2_names_test.cpp)
target_link_libraries(dds_ros2_tests PRIVATE fleet_launch_lib fleet_ros2_msgs GTest::gtest_main)
target_compile_definitions(dds_ros2_tests PRIVATE FLEET_SCENARIO_DIR="${FLEET_SCENARIO_DIR}")
add_dependencies(dds_ros2_tests fleet_daemon fleet_agent)
gtest_discover_tests(dds_ros2_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS dds)

# fleet_ctl, the operator's command line, run as a subprocess against a lockstep daemon
# and agents (domains 127-129). One resource lock: its tests take turns on three domains.
add_executable(dds_ctl_tests dds_ctl_test.cpp)
target_link_libraries(dds_ctl_tests PRIVATE fleet_launch_lib GTest::gtest_main)
target_compile_definitions(dds_ctl_tests PRIVATE FLEET_SCENARIO_DIR="${FLEET_SCENARIO_DIR}"
  FLEET_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(dds_ctl_tests fleet_daemon fleet_agent fleet_ctl)
gtest_discover_tests(dds_ctl_tests DISCOVERY_TIMEOUT 60
  PROPERTIES TIMEOUT 120 LABELS dds RESOURCE_LOCK fleet_ctl_domains)

# The daemon's web view with a real fleet (domain 115, 127.0.0.1:18115): options,
# a taken port, a hundred page clients and bad goals beside a lockstep run.
pkg_check_modules(HTTPLIB_TEST_CLIENT QUIET IMPORTED_TARGET cpp-httplib)
add_executable(dds_web_view_tests dds_web_view_test.cpp)
target_link_libraries(dds_web_view_tests PRIVATE fleet_launch_lib PkgConfig::HTTPLIB_TEST_CLIENT
  nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(dds_web_view_tests PRIVATE FLEET_SCENARIO_DIR="${FLEET_SCENARIO_DIR}"
  FLEET_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(dds_web_view_tests fleet_daemon fleet_agent)
# Both tests use domain 115 and port 18115: they take turns.
gtest_discover_tests(dds_web_view_tests DISCOVERY_TIMEOUT 60
  PROPERTIES TIMEOUT 300 LABELS dds RESOURCE_LOCK fleet_web_view_domain)
