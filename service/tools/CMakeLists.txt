# In-process command-line tools over fleet_core.
add_executable(fleet_scenario fleet_scenario.cpp)
target_link_libraries(fleet_scenario PRIVATE fleet_core CLI11::CLI11 nlohmann_json::nlohmann_json)

add_executable(fleet_sim fleet_sim.cpp)
target_link_libraries(fleet_sim PRIVATE fleet_tool_support CLI11::CLI11)

add_library(fleet_tool_support STATIC metrics_json.cpp job_pool.cpp)
target_link_libraries(fleet_tool_support PUBLIC fleet_core nlohmann_json::nlohmann_json)
target_include_directories(fleet_tool_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

add_executable(fleet_experiments fleet_experiments.cpp)
target_link_libraries(fleet_experiments PRIVATE fleet_tool_support CLI11::CLI11)

add_executable(fleet_chaos fleet_chaos.cpp)
target_link_libraries(fleet_chaos PRIVATE fleet_tool_support CLI11::CLI11)
