# Null HAL backend: every call returns HAL_ERR_UNSUPPORTED (unit tests, unmodelled targets).
add_library(fw_hal_null STATIC hal_null.c)
target_link_libraries(fw_hal_null PUBLIC fw_hal_api)
target_compile_options(fw_hal_null PRIVATE ${FW_C_WARNINGS})
