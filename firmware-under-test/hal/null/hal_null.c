/*
 * Null HAL backend: models no peripheral. Every call reports HAL_ERR_UNSUPPORTED (or 0 for values),
 * so firmware linked against it fails loudly at hal_init instead of running on silent stubs.
 */
#include "hal.h"

hal_status_t hal_init(void)
{
    return HAL_ERR_UNSUPPORTED;
}

uint64_t hal_time_ns(void)
{
    return 0;
}

hal_status_t hal_adc_start_scan(uint32_t period_us, hal_adc_scan_isr_t isr)
{
    (void)period_us;
    (void)isr;
    return HAL_ERR_UNSUPPORTED;
}

hal_status_t hal_adc_stop(void)
{
    return HAL_ERR_UNSUPPORTED;
}

hal_status_t hal_dac_write(uint8_t channel, uint8_t code)
{
    (void)channel;
    (void)code;
    return HAL_ERR_UNSUPPORTED;
}

size_t hal_uart_write(const uint8_t *data, size_t len)
{
    (void)data;
    (void)len;
    return 0;
}

size_t hal_uart_tx_free(void)
{
    return 0;
}

int hal_uart_tx_idle(void)
{
    return 1; /* nothing was ever sent */
}

uint32_t hal_uart_baud(void)
{
    return 0;
}

/* Nothing will ever wake the core: tell the caller the board is down. */
hal_status_t hal_wait_for_event(void)
{
    return HAL_STOP;
}

hal_status_t hal_watchdog_start(uint32_t timeout_us)
{
    (void)timeout_us;
    return HAL_ERR_UNSUPPORTED;
}

void hal_watchdog_kick(void)
{
}

hal_reset_cause_t hal_reset_cause(void)
{
    return HAL_RESET_POWER_ON;
}

hal_status_t hal_reset(void)
{
    return HAL_ERR_UNSUPPORTED;
}

void *hal_retained_ram(size_t *bytes)
{
    if (bytes != NULL) {
        *bytes = 0;
    }
    return NULL;
}

size_t hal_nvm_size(void)
{
    return 0;
}

hal_status_t hal_nvm_read(uint32_t offset, uint8_t *buffer, size_t len)
{
    (void)offset;
    (void)buffer;
    (void)len;
    return HAL_ERR_UNSUPPORTED;
}

hal_status_t hal_nvm_write(uint32_t offset, const uint8_t *data, size_t len)
{
    (void)offset;
    (void)data;
    (void)len;
    return HAL_ERR_UNSUPPORTED;
}

size_t hal_uart_read(uint8_t *buffer, size_t capacity)
{
    (void)buffer;
    (void)capacity;
    return 0;
}

hal_status_t hal_battery_mv(uint16_t *millivolts)
{
    (void)millivolts;
    return HAL_ERR_UNSUPPORTED;
}

/* Must not return. A trap is what a target without a debugger attached would do (a hard fault). */
void hal_assert_failed(const char *file, int line, const char *expression)
{
    (void)file;
    (void)line;
    (void)expression;
#if defined(__GNUC__)
    __builtin_trap();
#else
    for (;;) {
    }
#endif
}
