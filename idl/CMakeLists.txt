# Wire types: FleetMsgs.idl -> C++ via fastddsgen, compiled into fleet_msgs.
#
# Generation runs at build time into the binary tree only; nothing is ever
# written into the source tree. FASTDDSGEN_EXECUTABLE comes from the top level.

set(FLEET_MSGS_IDL ${CMAKE_CURRENT_SOURCE_DIR}/FleetMsgs.idl)
set(FLEET_MSGS_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)

# The file names fastddsgen 2.3 emits for FleetMsgs.idl.
# -typeobject adds FleetMsgsTypeObject.*: Fast DDS's SQL content filter (agents
# read only their own commands) needs the TypeObject of the filtered type.
set(FLEET_MSGS_GEN_HEADERS
  ${FLEET_MSGS_GEN_DIR}/FleetMsgs.h
  ${FLEET_MSGS_GEN_DIR}/FleetMsgsPubSubTypes.h
  ${FLEET_MSGS_GEN_DIR}/FleetMsgsTypeObject.h)
set(FLEET_MSGS_GEN_SOURCES
  ${FLEET_MSGS_GEN_DIR}/FleetMsgs.cxx
  ${FLEET_MSGS_GEN_DIR}/FleetMsgsPubSubTypes.cxx
  ${FLEET_MSGS_GEN_DIR}/FleetMsgsTypeObject.cxx)

# fastddsgen refuses to run when the -d directory does not exist, so create it
# first.
add_custom_command(
  OUTPUT ${FLEET_MSGS_GEN_HEADERS} ${FLEET_MSGS_GEN_SOURCES}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${FLEET_MSGS_GEN_DIR}
  COMMAND ${FASTDDSGEN_EXECUTABLE} -typeobject -replace -d ${FLEET_MSGS_GEN_DIR}
          ${FLEET_MSGS_IDL}
  COMMAND ${CMAKE_COMMAND} -DFILE=${FLEET_MSGS_GEN_DIR}/FleetMsgsTypeObject.cxx
          -P ${CMAKE_CURRENT_SOURCE_DIR}/register_types_once.cmake
  COMMAND ${CMAKE_COMMAND} -DFILE=${FLEET_MSGS_GEN_DIR}/FleetMsgsPubSubTypes.cxx
          -P ${CMAKE_CURRENT_SOURCE_DIR}/long_keys.cmake
  DEPENDS ${FLEET_MSGS_IDL} ${CMAKE_CURRENT_SOURCE_DIR}/register_types_once.cmake
          ${CMAKE_CURRENT_SOURCE_DIR}/long_keys.cmake
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
  COMMENT "Generating Fast DDS types from FleetMsgs.idl"
  VERBATIM)

add_library(fleet_msgs STATIC
  ${FLEET_MSGS_GEN_SOURCES}
  ${FLEET_MSGS_GEN_HEADERS})

set_target_properties(fleet_msgs PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Generated code is not ours to fix: silence the project-wide warnings on it.
set_source_files_properties(${FLEET_MSGS_GEN_SOURCES}
  PROPERTIES COMPILE_OPTIONS -w)

# SYSTEM so consumers' warnings are not triggered by the generated headers.
target_include_directories(fleet_msgs SYSTEM PUBLIC ${FLEET_MSGS_GEN_DIR})

target_link_libraries(fleet_msgs PUBLIC fastcdr fastrtps)

# The ROS 2 mirror's types (ros2/FleetRos2Wire.idl: what rosidl makes of
# ros2/fleet_msgs/msg/*.msg), for fleet_daemon --ros2-names. Keyless, no TypeObject.
set(FLEET_ROS2_IDL ${CMAKE_CURRENT_SOURCE_DIR}/ros2/FleetRos2Wire.idl)
set(FLEET_ROS2_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated_ros2)
set(FLEET_ROS2_GEN_FILES
  ${FLEET_ROS2_GEN_DIR}/FleetRos2Wire.h
  ${FLEET_ROS2_GEN_DIR}/FleetRos2WirePubSubTypes.h
  ${FLEET_ROS2_GEN_DIR}/FleetRos2Wire.cxx
  ${FLEET_ROS2_GEN_DIR}/FleetRos2WirePubSubTypes.cxx)
add_custom_command(
  OUTPUT ${FLEET_ROS2_GEN_FILES}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${FLEET_ROS2_GEN_DIR}
  COMMAND ${FASTDDSGEN_EXECUTABLE} -replace -d ${FLEET_ROS2_GEN_DIR} ${FLEET_ROS2_IDL}
  DEPENDS ${FLEET_ROS2_IDL}
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
  COMMENT "Generating Fast DDS types from ros2/FleetRos2Wire.idl"
  VERBATIM)
add_library(fleet_ros2_msgs STATIC ${FLEET_ROS2_GEN_FILES})
set_target_properties(fleet_ros2_msgs PROPERTIES POSITION_INDEPENDENT_CODE ON)
set_source_files_properties(${FLEET_ROS2_GEN_DIR}/FleetRos2Wire.cxx ${FLEET_ROS2_GEN_DIR}/FleetRos2WirePubSubTypes.cxx
  PROPERTIES COMPILE_OPTIONS -w)
target_include_directories(fleet_ros2_msgs SYSTEM PUBLIC ${FLEET_ROS2_GEN_DIR})
target_link_libraries(fleet_ros2_msgs PUBLIC fastcdr fastrtps)
