# Fuzz harnesses (docs/fuzzing.md). Each harness is one source defining
# LLVMFuzzerTestOneInput, built two ways:
#   FLEET_FUZZ=ON (clang, deploy/fuzz.sh): fuzz_<name>, linked with libFuzzer;
#   the normal suite: fuzz_<name>_replay, linked with replay_main.cpp, and a ctest case
#   replaying the seed corpus corpus/<name>/ and every crash ever found,
#   regressions/<name>/, so a fixed crash stays fixed in every build.
set(FLEET_FUZZ_HARNESSES scenario wire controller)
set(FLEET_FUZZ_DIR ${CMAKE_CURRENT_SOURCE_DIR})

function(fleet_fuzz_libraries target name)
  if(name STREQUAL "wire")
    target_link_libraries(${target} PRIVATE fleet_dds)  # the generated types, convert.cpp, agent_id_of
  else()
    target_link_libraries(${target} PRIVATE fleet_core)
  endif()
endfunction()

foreach(name ${FLEET_FUZZ_HARNESSES})
  if(FLEET_FUZZ)
    add_executable(fuzz_${name} fuzz_${name}.cpp)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    fleet_fuzz_libraries(fuzz_${name} ${name})
  endif()
  if(FLEET_BUILD_TESTS)
    add_executable(fuzz_${name}_replay fuzz_${name}.cpp replay_main.cpp)
    fleet_fuzz_libraries(fuzz_${name}_replay ${name})
    set(inputs ${FLEET_FUZZ_DIR}/corpus/${name})
    if(EXISTS ${FLEET_FUZZ_DIR}/regressions/${name})
      list(APPEND inputs ${FLEET_FUZZ_DIR}/regressions/${name})
    endif()
    add_test(NAME FuzzReplay.${name} COMMAND fuzz_${name}_replay ${inputs})
    set_tests_properties(FuzzReplay.${name} PROPERTIES LABELS fuzz_replay TIMEOUT 300)
  endif()
endforeach()

# Writes the generated seeds (CDR samples, controller programs) into a corpus directory.
add_executable(fuzz_make_seeds make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE fleet_dds)
