# fleet_ctl: the operator's command line (agents, goal, task, watch, world) over fleet_dds.
add_executable(fleet_ctl fleet_ctl.cpp ctl_commands.cpp ctl_tasks.cpp ctl_watch.cpp ctl_format.cpp ctl_input.cpp fleet_view.cpp)
target_link_libraries(fleet_ctl PRIVATE fleet_dds spdlog::spdlog CLI11::CLI11 nlohmann_json::nlohmann_json)
install(TARGETS fleet_ctl RUNTIME DESTINATION bin)
