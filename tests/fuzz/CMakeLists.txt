# Fuzz targets (docs/testing.md, "Fuzzing"): tests/fuzz/<name>_fuzz.cpp defines LLVMFuzzerTestOneInput,
# tests/fuzz/corpus/<name>/ holds its seeds and committed crash reproducers.
#   HIL_FUZZ=ON (clang): <name>_fuzz is a libFuzzer executable; CTest test fuzz.<name> (label fuzz)
#     fuzzes a fresh copy of the corpus for HIL_FUZZ_SECONDS (run_fuzzer.cmake).
#   otherwise: <name>_fuzz links replay_main.cpp; CTest test fuzz_replay.<name> (label fuzz_replay) runs
#     every corpus file through the target once.
add_custom_target(hil_fuzz_targets)

function(hil_add_fuzz name)
  cmake_parse_arguments(F "" "" "LIBS" ${ARGN})
  set(exe ${name}_fuzz)
  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  if(HIL_FUZZ)
    add_executable(${exe} ${name}_fuzz.cpp)
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
    add_test(NAME fuzz.${name}
             COMMAND ${CMAKE_COMMAND} -DFUZZER=$<TARGET_FILE:${exe}> -DCORPUS=${corpus}
                     -DWORK=${CMAKE_BINARY_DIR}/fuzz/${name} -DSECONDS=${HIL_FUZZ_SECONDS}
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.cmake)
    math(EXPR timeout "${HIL_FUZZ_SECONDS} + 300")
    set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT ${timeout})
  else()
    add_executable(${exe} ${name}_fuzz.cpp replay_main.cpp)
    add_test(NAME fuzz_replay.${name} COMMAND ${exe} ${corpus})
    set_tests_properties(fuzz_replay.${name} PROPERTIES LABELS fuzz_replay TIMEOUT 300)
  endif()
  target_link_libraries(${exe} PRIVATE ${F_LIBS})
  target_compile_definitions(${exe} PRIVATE HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(${exe} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  add_dependencies(hil_fuzz_targets ${exe})
endfunction()

hil_add_fuzz(radio_decoder LIBS hil_radio)
hil_add_fuzz(pcapng_reader LIBS hil_radio)
hil_add_fuzz(fw_commands LIBS fw_core hil_radio)
hil_add_fuzz(fw_nvm LIBS fw_core)
hil_add_fuzz(scenario LIBS hil_run)
hil_add_fuzz(profile LIBS hil_run)
hil_add_fuzz(campaign LIBS hil_campaign)
hil_add_fuzz(calibration LIBS hil_analysis)
