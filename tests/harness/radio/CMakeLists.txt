# Tests of the radio decoder.
hil_add_test(radio_decoder_test SOURCES radio_decoder_test.cpp LIBS hil_radio fw_core fw_hal_null)
hil_add_test(pcapng_reader_test SOURCES pcapng_reader_test.cpp LIBS hil_radio)
# `hil radio decode` and the Wireshark dissector against each other (needs tshark: scripts/bootstrap.sh).
find_program(HIL_DEBIAN_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
add_test(NAME radio.tools COMMAND ${HIL_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_radio_tools.py -v)
set_tests_properties(radio.tools PROPERTIES TIMEOUT 600
  ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/harness/python:${CMAKE_BINARY_DIR}/python;HIL=${CMAKE_BINARY_DIR}/bin/hil;HIL_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
# The radio channel's statistics and truth (docs/radio-channel.md).
hil_add_test(radio_channel_test SOURCES radio_channel_test.cpp LIBS hil_radio)
# The channel in whole runs, the capture, replay (`hil run`, `hil radio replay`).
hil_add_test(radio_run_test SOURCES radio_run_test.cpp LIBS hil_run nlohmann_json::nlohmann_json OpenSSL::Crypto TIMEOUT 300)
add_dependencies(radio_run_test hil)
# Wireshark's reader on a run's radio.pcapng (skipped, exit 77, where tshark is not installed).
add_test(NAME radio.tshark_reads_capture
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tshark_capture_test.sh ${CMAKE_BINARY_DIR}/bin/hil ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/tshark-capture)
set_tests_properties(radio.tshark_reads_capture PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
hil_add_test(radio_fault_test SOURCES radio_fault_test.cpp LIBS hil_radio)
