# fw_hal_host: the HAL backed by the virtual device over the harness's lockstep link.
# The firmware core never sees it: the backend is chosen at link time.
add_library(fw_hal_host STATIC hal_host.cpp fault_injector.cpp firmware_ram.cpp)
target_include_directories(fw_hal_host PUBLIC include ${PROJECT_SOURCE_DIR}/firmware-under-test/include)
target_link_libraries(fw_hal_host PUBLIC hil_transport)

# build/bin/hil-firmware: the firmware as its own executable.
add_executable(hil-firmware main.cpp)
# The backend first: its one object defines every hal_* and calls fw_main from the core.
target_link_libraries(hil-firmware PRIVATE fw_hal_host fw_core)

# build/bin/hil-firmware-scan4ms: the same with the core's one documented difference (a 4 ms default
# scan period), the baseline of the A/B tests (tests/harness/regression/ab_test.cpp).
add_executable(hil-firmware-scan4ms main.cpp)
target_link_libraries(hil-firmware-scan4ms PRIVATE fw_hal_host fw_core_scan4ms)
