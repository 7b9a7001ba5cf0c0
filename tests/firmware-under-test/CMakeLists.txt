# Tests of the firmware core.
hil_add_test(fw_packet_test SOURCES fw_packet_test.cpp LIBS fw_core)
hil_add_test(fw_main_test SOURCES fw_main_test.cpp fake_hal.cpp LIBS fw_core)
hil_add_test(fw_null_hal_test SOURCES fw_null_hal_test.cpp LIBS fw_core fw_hal_null)
