# Tests of the harness.
add_subdirectory(radio)
