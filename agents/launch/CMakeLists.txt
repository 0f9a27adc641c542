# Launching a fleet of processes: shared by fleet_launch and the DDS tests.
add_library(fleet_launch_lib STATIC process_group.cpp fleet_run.cpp task_feeder.cpp)
target_include_directories(fleet_launch_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fleet_launch_lib PUBLIC fleet_dds)

add_executable(fleet_launch fleet_launch.cpp)
target_link_libraries(fleet_launch PRIVATE fleet_launch_lib fleet_tool_support fleet_http CLI11::CLI11)

# A lifelong warehouse over DDS: fleet_launch's processes plus a task feeder.
add_executable(fleet_lifelong fleet_lifelong.cpp)
target_link_libraries(fleet_lifelong PRIVATE fleet_launch_lib fleet_tool_support CLI11::CLI11)
