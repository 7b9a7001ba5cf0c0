# Tests of the project's scripts (scripts/ ↔ tests/scripts/).
find_program(HIL_DEBIAN_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
add_test(NAME scripts.reproduction_tables
         COMMAND ${HIL_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_reproduction_tables.py -v)
set_tests_properties(scripts.reproduction_tables PROPERTIES TIMEOUT 120)
