# fleet_dds: the thin Fast DDS adapter (topics, QoS, typed endpoints, conversions).
add_library(fleet_dds STATIC src/topics.cpp src/fleet_participant.cpp src/convert.cpp src/profiles.cpp src/id_filter.cpp
  src/security.cpp src/ros2_mirror.cpp src/teardown_guard.cpp src/task_json.cpp src/security_log.cpp)
target_include_directories(fleet_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fleet_dds PUBLIC fleet_core fleet_msgs fastrtps fastcdr spdlog::spdlog
                      PRIVATE OpenSSL::Crypto fleet_ros2_msgs nlohmann_json::nlohmann_json)
# The host-only profile of this source tree (tests, demo and benchmarks default to it).
target_compile_definitions(fleet_dds PRIVATE
  FLEET_LOCAL_HOST_PROFILE="${PROJECT_SOURCE_DIR}/deploy/fastdds/local_host.xml")
