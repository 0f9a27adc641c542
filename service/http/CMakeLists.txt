# The live web view's HTTP adapter (docs/operations.md): cpp-httplib around a
# snapshot of the fleet and an inbox of goals; no DDS here, the daemon feeds it.
# HTTPS through Debian's cpp-httplib, built with OpenSSL (CPPHTTPLIB_OPENSSL_SUPPORT).
pkg_check_modules(HTTPLIB QUIET IMPORTED_TARGET cpp-httplib)
fleet_require(HTTPLIB_FOUND libcpp-httplib-dev)
add_library(fleet_http STATIC
  src/live_view.cpp
  src/run_library.cpp
  src/view_server.cpp
  src/metrics.cpp
  src/operator_tokens.cpp
  src/refusal_log.cpp
  src/tls_files.cpp
)
target_include_directories(fleet_http PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fleet_http PUBLIC fleet_core PRIVATE PkgConfig::HTTPLIB OpenSSL::SSL OpenSSL::Crypto nlohmann_json::nlohmann_json)
