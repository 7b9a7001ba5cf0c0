# firmware-under-test: C11 firmware core (fw_core), HAL backends, and the host executable.
#
# The HAL backend is chosen at link time: link fw_core and then exactly one backend (fw_hal_host,
# fw_hal_null, or a test's own hal_* definitions). fw_core does not link a backend itself.

# Flags the firmware must build with, here and for a microcontroller target.
set(FW_C_WARNINGS -Wall -Wextra -Werror -pedantic)

# hal.h alone, for backends: they implement the HAL without seeing the firmware core.
add_library(fw_hal_api INTERFACE)
target_include_directories(fw_hal_api INTERFACE include)

add_library(fw_core STATIC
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
target_include_directories(fw_core PUBLIC include)
set_target_properties(fw_core PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)  # -std=c11
target_compile_options(fw_core PRIVATE ${FW_C_WARNINGS})

add_subdirectory(hal/null)
add_subdirectory(hal/host)
