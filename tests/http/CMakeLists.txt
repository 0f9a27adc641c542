# The web view's HTTP adapter in process (loopback, a free port): no DDS.
pkg_check_modules(HTTPLIB_CLIENT QUIET IMPORTED_TARGET cpp-httplib)
add_executable(http_tests view_server_test.cpp metrics_test.cpp web_access_test.cpp)
target_link_libraries(http_tests PRIVATE fleet_http PkgConfig::HTTPLIB_CLIENT OpenSSL::SSL OpenSSL::Crypto nlohmann_json::nlohmann_json GTest::gtest_main)
gtest_discover_tests(http_tests DISCOVERY_TIMEOUT 60)
