include(GoogleTest)

add_executable(core_tests
  core/segment_test.cpp
  core/polygon_test.cpp
  core/wall_map_test.cpp
  core/neighbour_grid_test.cpp
  core/scenario_loader_test.cpp
  core/scenario_validation_test.cpp
  core/scenario_limits_test.cpp
  core/scenario_generator_test.cpp
  core/nominal_planner_test.cpp
  core/ipopt_qp_solver_test.cpp
  core/dual_newton_qp_solver_test.cpp
  core/realtime_test.cpp
  core/committed_future_test.cpp
  core/fleet_controller_test.cpp
  core/report_test.cpp
  core/barrier_constraints_test.cpp
  core/safety_filter_test.cpp
  core/simulator_test.cpp
  core/lifelong_test.cpp
  core/orca_test.cpp
  core/nh_ttc_test.cpp
  core/mini_games_test.cpp
  core/study_test.cpp
  core/line_plot_test.cpp
  core/measured_safety_test.cpp
  core/safety_watch_test.cpp
  core/crowd_scenarios_test.cpp
  core/coordinator_join_test.cpp
  core/coordinator_budget_test.cpp
  core/pseudo_goal_test.cpp
  core/coordinator_goal_journal_test.cpp
  core/coordinator_tasks_test.cpp
  core/failover_role_test.cpp
  core/lockstep_standby_test.cpp
  core/world_bounds_test.cpp
)
target_link_libraries(core_tests PRIVATE fleet_core GTest::gtest_main)
target_compile_definitions(core_tests PRIVATE FLEET_SCENARIO_DIR="${FLEET_SCENARIO_DIR}")
gtest_discover_tests(core_tests DISCOVERY_TIMEOUT 60)

# Replaces the global operator new to count allocations: its own executable.
add_executable(core_allocation_tests alloc/filter_allocation_test.cpp)
target_link_libraries(core_allocation_tests PRIVATE fleet_core GTest::gtest_main)
gtest_discover_tests(core_allocation_tests DISCOVERY_TIMEOUT 60)

# The fault simulator's seeded runs (label chaos, about 4 minutes with -j2, 7 alone).
# Each keeps a core busy for minutes: alone (RUN_SERIAL), so that the DDS tests, which
# wait on wall-clock discovery and handshakes, do not share the machine with them (beside
# them, the secured AnAgentsCertificateCannotSpeak... failed 2 runs in 31).
add_executable(chaos_tests chaos/chaos_test.cpp)
target_link_libraries(chaos_tests PRIVATE fleet_core GTest::gtest_main)
target_compile_definitions(chaos_tests PRIVATE FLEET_SCENARIO_DIR="${FLEET_SCENARIO_DIR}")
gtest_discover_tests(chaos_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS chaos TIMEOUT 900 RUN_SERIAL TRUE)

add_subdirectory(tools)
add_subdirectory(idl)
add_subdirectory(dds)
add_subdirectory(http)
add_subdirectory(journal)
add_subdirectory(browser)
add_subdirectory(fuzz)

# Fault tests on a real network (deploy/netfault.sh): daemon and agents in two network
# namespaces joined by a veth pair, 10% and 30% loss, a 3 s partition, a flood. Needs
# root, iproute2 and nftables; skipped otherwise (exit 77, printing why).
add_test(NAME NetFault.LossPartitionAndFloodAcrossNamespaces
         COMMAND ${PROJECT_SOURCE_DIR}/deploy/netfault.sh --bin $<TARGET_FILE_DIR:fleet_daemon>
                 --out ${CMAKE_BINARY_DIR}/netfault --domain 170)
set_tests_properties(NetFault.LossPartitionAndFloodAcrossNamespaces PROPERTIES
                     LABELS netfault SKIP_RETURN_CODE 77 TIMEOUT 1500 RUN_SERIAL TRUE)
# A primary and a standby on the two sides of a 3 s partition that heals (issue 22): the
# standby, beside the agents, takes command; the primary, heard again, stands by.
add_test(NAME NetFault.AStandbyAcrossAPartitionThatHeals
         COMMAND ${PROJECT_SOURCE_DIR}/deploy/netfault.sh --case standby --bin $<TARGET_FILE_DIR:fleet_daemon>
                 --out ${CMAKE_BINARY_DIR}/netfault-standby --domain 174)
set_tests_properties(NetFault.AStandbyAcrossAPartitionThatHeals PROPERTIES
                     LABELS "netfault;failover" SKIP_RETURN_CODE 77 TIMEOUT 300 RUN_SERIAL TRUE)

# 20 daemon starts beside two Cyclone DDS agents that use multicast, in a network
# namespace holding only lo (deploy/multicast-starts.sh): Fast DDS 2.9 aborted in most of
# them (OutputTrafficManager assertion) before the unicast-first UDP transport
# (service/dds/src/unicast_first_transport.hpp). Needs root and the Cyclone agent.
if(TARGET fleet_cyclone_agent)
  add_test(NAME Interop.TwentyDaemonStartsBesideMulticastCycloneAgentsDoNotAbort
           COMMAND ${PROJECT_SOURCE_DIR}/deploy/multicast-starts.sh --bin $<TARGET_FILE_DIR:fleet_daemon>
                   --starts 20 --domain 132 --out ${CMAKE_BINARY_DIR}/multicast-starts)
  set_tests_properties(Interop.TwentyDaemonStartsBesideMulticastCycloneAgentsDoNotAbort PROPERTIES
                       LABELS multicast SKIP_RETURN_CODE 77 TIMEOUT 600 RUN_SERIAL TRUE)
endif()
