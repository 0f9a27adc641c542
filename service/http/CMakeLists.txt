# The live web view's HTTP adapter (docs/operations.md): cpp-httplib around a
# snapshot of the fleet and an inbox of goals; no DDS here, the daemon feeds it.
pkg_check_modules(HTTPLIB QUIET IMPORTED_TARGET cpp-httplib)
fleet_require(HTTPLIB_FOUND libcpp-httplib-dev)
add_library(fleet_http STATIC
  src/live_view.cpp
  src/run_library.cpp
  src/view_server.cpp
  src/metrics.cpp
)
target_include_directories(fleet_http PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fleet_http PUBLIC fleet_core PRIVATE PkgConfig::HTTPLIB nlohmann_json::nlohmann_json)
