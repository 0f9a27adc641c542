# fleet_core: the algorithms. No DDS here; usable in-process and testable alone.
add_library(fleet_core STATIC
  src/geometry/segment.cpp
  src/geometry/polygon.cpp
  src/geometry/spatial_grid.cpp
  src/geometry/wall_map.cpp
  src/geometry/neighbour_grid.cpp
  src/geometry/disc_projection.cpp
  src/dynamics/double_integrator.cpp
  src/planning/nominal_planner.cpp
  src/scenario/scenario.cpp
  src/scenario/scenario_error.cpp
  src/scenario/scenario_loader.cpp
  src/scenario/scenario_validation.cpp
  src/scenario/scenario_writer.cpp
  src/scenario/scenario_generator.cpp
  src/scenario/crowd_scenarios.cpp
  src/scenario/mini_games.cpp
  src/qp/ipopt_qp_solver.cpp
  src/qp/dual_newton_qp_solver.cpp
  src/qp/kkt_certificate.cpp
  src/qp/coupling_components.cpp
  src/runtime/allocator_setup.cpp
  src/coordination/coordinator.cpp
  src/coordination/failover_role.cpp
  src/coordination/safety_watch.cpp
  src/chaos/fault_profile.cpp
  src/chaos/chaos_run.cpp
  src/realtime/tick_schedule.cpp
  src/realtime/sample_phase_lock.cpp
  src/realtime/command_validity.cpp
  src/realtime/simulated_agent.cpp
  src/realtime/agent_loop.cpp
  src/realtime/committed_future.cpp
  src/realtime/possible_futures.cpp
  src/realtime/plan_verifier.cpp
  src/realtime/latency_log.cpp
  src/realtime/possible_travel.cpp
  src/realtime/participant_lease.cpp
  src/qp/safety_filter.cpp
  src/barrier/barrier_constraints.cpp
  src/control/nominal_controller.cpp
  src/control/fleet_controller.cpp
  src/control/orca.cpp
  src/control/nh_ttc.cpp
  src/spgp/pseudo_goal.cpp
  src/sim/simulator.cpp
  src/sim/experiment.cpp
  src/sim/avoidance_factory.cpp
  src/lifelong/dispatcher.cpp
  src/lifelong/task_runner.cpp
  src/lifelong/task_validation.cpp
  src/lifelong/lifelong_run.cpp
  src/metrics/measured_safety.cpp
  src/metrics/run_metrics.cpp
  src/report/trajectory_csv.cpp
  src/report/svg_picture.cpp
  src/report/line_plot.cpp
  src/report/markdown_sections.cpp
  src/report/world_json.cpp
  src/study/summary.cpp
  src/study/scale_search.cpp
)
target_include_directories(fleet_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(Threads REQUIRED)  # StopWatcher's thread
target_link_libraries(fleet_core
  PUBLIC Eigen3::Eigen Threads::Threads
  PRIVATE yaml-cpp fleet_ompl PkgConfig::IPOPT nlohmann_json::nlohmann_json)
set_target_properties(fleet_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
