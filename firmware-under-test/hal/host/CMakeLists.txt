# host HAL backend (fw_hal_host) and build/bin/hil-firmware
