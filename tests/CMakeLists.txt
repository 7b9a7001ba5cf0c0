# Tests mirror the modules: tests/<module>/..._test.cpp, one hil_add_test line per test.
include(GoogleTest)

# hil_add_test(NAME SOURCES a.cpp ... LIBS lib ...): a GoogleTest executable registered with CTest.
function(hil_add_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE
    HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}" HIL_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 120)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${T_TIMEOUT})
endfunction()

add_subdirectory(motion-rig-sim)
add_subdirectory(virtual-device)
add_subdirectory(firmware-under-test)
add_subdirectory(harness)
add_subdirectory(scripts)
add_subdirectory(fuzz)
