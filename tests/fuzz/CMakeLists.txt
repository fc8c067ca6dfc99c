# Fuzz targets (tests/fuzz/README.md). Each is built twice over:
#  - always, linked with replay_main.cc: ctest runs it on its corpus and its
#    regressions (label "unit"), so what fuzzing found stays fixed;
#  - with SHOAL_FUZZ=ON (clang; tools/fuzz makes that build, in build-fuzz/
#    or $SHOAL_FUZZ_BUILD_DIR: build/fuzz/ under ctest)
#    as a libFuzzer binary, shoal-fuzz-NAME.
set(SHOAL_FUZZ_TARGETS network memory scenario wire recording service farm world)
set(dep_network shoal::nn)
set(dep_memory shoal::memory)
set(dep_scenario shoal::config)
set(dep_wire shoal::service_common)
set(dep_recording shoal::record)
set(dep_service shoal::robot_service)
set(dep_farm shoal::farm)
set(dep_world shoal::world_service)
foreach(name ${SHOAL_FUZZ_TARGETS})
  if(SHOAL_FUZZ)
    add_executable(shoal-fuzz-${name} ${name}_fuzz.cc quiet_protobuf.cc)
    target_link_libraries(shoal-fuzz-${name} PRIVATE ${dep_${name}})
    target_link_options(shoal-fuzz-${name} PRIVATE -fsanitize=fuzzer)
  elseif(BUILD_TESTING)
    add_executable(fuzz_replay_${name} ${name}_fuzz.cc replay_main.cc quiet_protobuf.cc)
    target_compile_options(fuzz_replay_${name} PRIVATE ${SHOAL_WARNINGS})
    target_link_libraries(fuzz_replay_${name} PRIVATE ${dep_${name}})
    # A target's regressions folder exists once fuzzing has found something.
    set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
      list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    endif()
    add_test(NAME fuzz_corpus_${name} COMMAND fuzz_replay_${name} ${inputs})
    set_tests_properties(fuzz_corpus_${name} PROPERTIES LABELS "unit" TIMEOUT 120)
  endif()
endforeach()
