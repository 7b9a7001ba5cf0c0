# firmware-under-test: C11 firmware core (fw_core), HAL backends, and the host executable.
# (fw_core source list filled in by the firmware work)
add_subdirectory(hal/host)
