# firmware-under-test: C11 firmware core (fw_core), HAL backends, and the host executable.
#
# The HAL backend is chosen at link time: link fw_core and then exactly one backend (fw_hal_host,
# fw_hal_null, or a test's own hal_* definitions). fw_core does not link a backend itself.

# Flags the firmware must build with, here and for a microcontroller target.
set(FW_C_WARNINGS -Wall -Wextra -Werror -pedantic)

# hal.h alone, for backends: they implement the HAL without seeing the firmware core.
add_library(fw_hal_api INTERFACE)
target_include_directories(fw_hal_api INTERFACE include)

set(FW_CORE_SOURCES
  src/fw_byte_queue.c
  src/fw_commands.c
  src/fw_crc16.c
  src/fw_crc32.c
  src/fw_main.c
  src/fw_nvm.c
  src/fw_pack12.c
  src/fw_packet.c
  src/fw_plausibility.c
  src/fw_thermal_table.c
  src/fw_watchdog.c)
# fw_core_variant(NAME DEFINITIONS...): the core built with other build-time defaults (fw_config.h).
function(fw_core_variant name)
  add_library(${name} STATIC ${FW_CORE_SOURCES})
  target_include_directories(${name} PUBLIC include)
  set_target_properties(${name} PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)  # -std=c11
  target_compile_options(${name} PRIVATE ${FW_C_WARNINGS})
  target_compile_definitions(${name} PRIVATE ${ARGN})
endfunction()
fw_core_variant(fw_core)
# A second build for firmware A/B tests (docs/firmware.md, "A second build"): one difference, the
# default scan period 4 ms (250 Hz) instead of 5 ms.
fw_core_variant(fw_core_scan4ms FW_SCAN_PERIOD_US=4000u)

add_subdirectory(hal/null)
add_subdirectory(hal/host)
