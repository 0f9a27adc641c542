cmake_minimum_required(VERSION 3.22)
project(spgp_fleet VERSION 0.1.0 LANGUAGES CXX)

# Fleet coordination service: SBC safety filter + SPGP deadlock resolution.
# Layout: service/core (algorithms, no DDS) <- service/dds (adapter) <- programs.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Every program in build/bin, so the launcher finds the daemon and agents beside it.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(FLEET_BUILD_TESTS "Build the GoogleTest suite" ON)

# Every dependency comes from Debian 12; a missing one names its package.
# deploy/install-deps.sh installs all of them.
macro(fleet_require found_var package)
  if(NOT ${found_var})
    message(FATAL_ERROR
      "Missing dependency: install the Debian package '${package}' "
      "(or run deploy/install-deps.sh).")
  endif()
endmacro()

find_package(Eigen3 3.3 CONFIG QUIET)
fleet_require(Eigen3_FOUND libeigen3-dev)
find_package(yaml-cpp CONFIG QUIET)
fleet_require(yaml-cpp_FOUND libyaml-cpp-dev)
find_package(ompl CONFIG QUIET PATHS /usr/share/ompl/cmake)
fleet_require(OMPL_FOUND libompl-dev)
find_package(PkgConfig QUIET)
fleet_require(PKG_CONFIG_FOUND pkg-config)
pkg_check_modules(IPOPT QUIET IMPORTED_TARGET ipopt)
fleet_require(IPOPT_FOUND coinor-libipopt-dev)
find_package(fastcdr CONFIG QUIET)
fleet_require(fastcdr_FOUND libfastcdr-dev)
find_package(fastrtps CONFIG QUIET)
fleet_require(fastrtps_FOUND libfastrtps-dev)
find_program(FASTDDSGEN_EXECUTABLE fastddsgen)
fleet_require(FASTDDSGEN_EXECUTABLE fastddsgen)
find_package(spdlog CONFIG QUIET)
fleet_require(spdlog_FOUND libspdlog-dev)
find_package(CLI11 CONFIG QUIET)
fleet_require(CLI11_FOUND libcli11-dev)
find_package(nlohmann_json 3 CONFIG QUIET)
fleet_require(nlohmann_json_FOUND nlohmann-json3-dev)
# DDS Security credentials are checked with libcrypto before Fast DDS loads them.
find_package(OpenSSL QUIET COMPONENTS Crypto SSL)
fleet_require(OpenSSL_FOUND libssl-dev)
# The daemon's journal of accepted goals (service/journal).
find_package(SQLite3 QUIET)
fleet_require(SQLite3_FOUND libsqlite3-dev)
find_package(benchmark CONFIG QUIET)
fleet_require(benchmark_FOUND libbenchmark-dev)
if(FLEET_BUILD_TESTS)
  find_package(GTest CONFIG QUIET)
  fleet_require(GTest_FOUND libgtest-dev)
endif()

# OMPL 1.5's config exports variables, not targets. Its OMPL_LIBRARIES also lists
# Boost .so links that only Boost's -dev packages provide; libompl.so already
# records those as its own dependencies, so link libompl alone.
list(GET OMPL_LIBRARIES 0 FLEET_OMPL_LIBRARY)
add_library(fleet_ompl INTERFACE)
target_include_directories(fleet_ompl SYSTEM INTERFACE ${OMPL_INCLUDE_DIRS})
target_link_libraries(fleet_ompl INTERFACE ${FLEET_OMPL_LIBRARY})

add_compile_options(-Wall -Wextra -Wpedantic)

# Sanitizers (deploy/sanitize.sh, deploy/fuzz.sh; docs/fuzzing.md). FLEET_SANITIZE builds
# everything under ASan+UBSan with gcc or clang; FLEET_FUZZ (clang only) adds libFuzzer's
# coverage instrumentation to all code and builds the harnesses of tests/fuzz. UB is
# fatal, so a sanitizer report fails its test instead of scrolling by.
option(FLEET_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(FLEET_FUZZ "Build the libFuzzer harnesses of tests/fuzz (clang)" OFF)
if(FLEET_SANITIZE OR FLEET_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(FLEET_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "FLEET_FUZZ needs clang (libFuzzer): CXX=clang++-15 (deploy/fuzz.sh)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

set(FLEET_SCENARIO_DIR ${CMAKE_CURRENT_SOURCE_DIR}/service/scenarios)

add_subdirectory(idl)
add_subdirectory(service)
add_subdirectory(agents)
if(FLEET_FUZZ AND NOT FLEET_BUILD_TESTS)  # with the tests, tests/ adds it
  add_subdirectory(tests/fuzz)
endif()

if(FLEET_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
