# The fleet-manager daemon: a small program over fleet_dds, fleet_http, fleet_journal and fleet_core.
add_executable(fleet_daemon fleet_daemon.cpp coordinator_node.cpp task_desk.cpp web_view.cpp)
target_link_libraries(fleet_daemon PRIVATE fleet_dds fleet_http fleet_journal spdlog::spdlog CLI11::CLI11)
# The page's files: installed under share/fleet/web; a build that is not installed
# serves them from the source tree.
target_compile_definitions(fleet_daemon PRIVATE FLEET_WEB_SOURCE_DIR="${PROJECT_SOURCE_DIR}/service/web")
install(TARGETS fleet_daemon RUNTIME DESTINATION bin)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/service/web/ DESTINATION share/fleet/web)
