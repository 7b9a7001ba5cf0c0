# Tests of the regression layer, through `build/bin/hil` as a user runs it.
hil_add_test(expectations_test SOURCES expectations_test.cpp LIBS nlohmann_json::nlohmann_json OpenSSL::Crypto TIMEOUT 300)
add_dependencies(expectations_test hil)
hil_add_test(suite_test SOURCES suite_test.cpp LIBS nlohmann_json::nlohmann_json OpenSSL::Crypto TIMEOUT 300)
add_dependencies(suite_test hil)

# The shipped regression suite, as scripts/test.sh and CI run it; its JUnit read back by a JUnit reader.
add_test(NAME regression.suite
         COMMAND ${CMAKE_BINARY_DIR}/bin/hil test ${PROJECT_SOURCE_DIR}/scenarios/regression -j 2
                 --out ${CMAKE_CURRENT_BINARY_DIR}/regression-suite --force)
set_tests_properties(regression.suite PROPERTIES TIMEOUT 600)
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME regression.suite_junit
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/junit_check.py
                 ${CMAKE_CURRENT_BINARY_DIR}/regression-suite/junit.xml)
set_tests_properties(regression.suite_junit PROPERTIES DEPENDS regression.suite)
hil_add_test(diff_test SOURCES diff_test.cpp LIBS hil_regression nlohmann_json::nlohmann_json OpenSSL::Crypto TIMEOUT 300)
add_dependencies(diff_test hil)
hil_add_test(ab_test SOURCES ab_test.cpp LIBS nlohmann_json::nlohmann_json OpenSSL::Crypto TIMEOUT 300)
add_dependencies(ab_test hil)
