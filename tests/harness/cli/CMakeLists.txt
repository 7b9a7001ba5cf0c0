# The command-line programs beyond what the other folders' end-to-end tests run: hil-bench's rows.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME bench.smoke
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/bench_smoke.py ${CMAKE_BINARY_DIR}/bin/hil-bench
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(bench.smoke PROPERTIES TIMEOUT 600)
