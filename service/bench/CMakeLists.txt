# Benchmarks: commands that print figures (docs/performance.md), not timed tests.
add_executable(fleet_bench_filter fleet_bench_filter.cpp)
target_link_libraries(fleet_bench_filter PRIVATE fleet_core CLI11::CLI11 nlohmann_json::nlohmann_json)

add_executable(fleet_bench_dds fleet_bench_dds.cpp)
target_link_libraries(fleet_bench_dds PRIVATE fleet_launch_lib CLI11::CLI11)

add_executable(fleet_bench_qp fleet_bench_qp.cpp)
target_link_libraries(fleet_bench_qp PRIVATE fleet_core benchmark::benchmark)
target_include_directories(fleet_bench_qp PRIVATE ${PROJECT_SOURCE_DIR}/tests/core)

add_executable(fleet_bench_view fleet_bench_view.cpp)
target_link_libraries(fleet_bench_view PRIVATE fleet_http benchmark::benchmark)

add_executable(fleet_bench_journal fleet_bench_journal.cpp)
target_link_libraries(fleet_bench_journal PRIVATE fleet_journal benchmark::benchmark)
