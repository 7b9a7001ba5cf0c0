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

# The Cortex-M4 cross build (docs/firmware.md): fails the suite if the firmware stops compiling for the
# target. Registered only where Debian's gcc-arm-none-eabi is installed.
find_program(ARM_GCC arm-none-eabi-gcc)
if(ARM_GCC)
  add_test(NAME FirmwareTarget.Cortex_M4_builds
           COMMAND ${PROJECT_SOURCE_DIR}/scripts/build-firmware-target.sh ${CMAKE_BINARY_DIR}/firmware-target)
  set_tests_properties(FirmwareTarget.Cortex_M4_builds PROPERTIES TIMEOUT 300)
endif()
