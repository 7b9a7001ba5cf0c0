# Tests of the firmware core.
hil_add_test(fw_packet_test SOURCES fw_packet_test.cpp LIBS fw_core)
hil_add_test(fw_main_test SOURCES fw_main_test.cpp fake_hal.cpp LIBS fw_core)
hil_add_test(fw_null_hal_test SOURCES fw_null_hal_test.cpp LIBS fw_core fw_hal_null)
hil_add_test(fw_thermal_table_test SOURCES fw_thermal_table_test.cpp fake_hal.cpp LIBS fw_core)
hil_add_test(fw_nvm_test SOURCES fw_nvm_test.cpp fake_hal.cpp LIBS fw_core)
hil_add_test(fw_commands_test SOURCES fw_commands_test.cpp fake_hal.cpp LIBS fw_core)
hil_add_test(fw_plausibility_test SOURCES fw_plausibility_test.cpp fake_hal.cpp LIBS fw_core)
hil_add_test(fw_watchdog_test SOURCES fw_watchdog_test.cpp fake_hal.cpp LIBS fw_core)
hil_add_test(fw_integration_test SOURCES fw_integration_test.cpp fake_hal.cpp LIBS fw_core hil_radio)
# The host HAL's injected faults, at node level: the real firmware on the real host HAL over an inproc link.
hil_add_test(fw_host_faults_test SOURCES fw_host_faults_test.cpp LIBS fw_hal_host fw_core hil_radio)

# The Cortex-M4 cross build (docs/firmware.md): fails the suite if the firmware stops compiling for the
# target. Without Debian's gcc-arm-none-eabi the script itself fails (naming the package), so a machine
# that lacks the cross compiler fails the suite too instead of skipping the check; configure with
# -DHIL_SKIP_TARGET_BUILD=ON to leave it out knowingly.
option(HIL_SKIP_TARGET_BUILD "Leave the Cortex-M4 build out of the test suite" OFF)
if(NOT HIL_SKIP_TARGET_BUILD)
  add_test(NAME FirmwareTarget.Cortex_M4_builds
           COMMAND ${PROJECT_SOURCE_DIR}/scripts/build-firmware-target.sh ${CMAKE_BINARY_DIR}/firmware-target)
  set_tests_properties(FirmwareTarget.Cortex_M4_builds PROPERTIES TIMEOUT 300)
endif()
