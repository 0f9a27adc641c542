# The agent simulator program (one process per agent) and the launcher.
add_executable(fleet_agent fleet_agent.cpp agent_node.cpp)
target_link_libraries(fleet_agent PRIVATE fleet_dds spdlog::spdlog CLI11::CLI11)

add_executable(fleet_agent_swarm fleet_agent_swarm.cpp)
target_link_libraries(fleet_agent_swarm PRIVATE fleet_dds spdlog::spdlog CLI11::CLI11)

add_subdirectory(launch)

# A third-party agent on Cyclone DDS (docs/interop.md), when Cyclone is installed
# (deploy/install-deps.sh installs cyclonedds-dev and cyclonedds-tools).
find_package(CycloneDDS CONFIG QUIET)
if(CycloneDDS_FOUND AND COMMAND idlc_generate)
  add_subdirectory(cyclone)
  set(FLEET_CYCLONE_AGENT ON CACHE INTERNAL "fleet_cyclone_agent is built")
else()
  message(STATUS "CycloneDDS not found (Debian: cyclonedds-dev cyclonedds-tools): fleet_cyclone_agent and its tests are skipped")
  set(FLEET_CYCLONE_AGENT OFF CACHE INTERNAL "fleet_cyclone_agent is built")
endif()
