# The Python package (harness/python) through Debian's python3, which has python3-numpy, python3-zmq,
# python3-protobuf and python3-matplotlib (scripts/bootstrap.sh); another python3 earlier on PATH would not.
find_program(HIL_DEBIAN_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
foreach(suite test_radio test_load test_node test_handshake)
  add_test(NAME python.${suite}
           COMMAND ${HIL_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/${suite}.py -v)
  set_tests_properties(python.${suite} PROPERTIES TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/harness/python:${CMAKE_BINARY_DIR}/python;HIL=${CMAKE_BINARY_DIR}/bin/hil;HIL_SOURCE_DIR=${PROJECT_SOURCE_DIR};MPLBACKEND=Agg")
endforeach()
