/*
 * The firmware's only view of the hardware. The backend is chosen at link time:
 *   hal/host/  - the virtual device over the harness (a C++ library; the firmware never sees it)
 *   hal/null/  - every call returns HAL_ERR_UNSUPPORTED (for unit tests and unmodelled targets)
 * Firmware logic never tests which backend it runs on.
 */
#ifndef HAL_H
#define HAL_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
    HAL_OK = 0,
    HAL_STOP = 1,              /* hal_wait_for_event: the board is powered down, return from main */
    HAL_ERR_UNSUPPORTED = -1,  /* the backend does not model this peripheral */
    HAL_ERR_BUSY = -2,
    HAL_ERR_ARG = -3,          /* argument out of range */
    HAL_ERR_IO = -4            /* the backend lost its link to the device */
} hal_status_t;

#define HAL_ADC_CHANNELS 7u    /* mux inputs: acc x,y,z, gyro x,y,z, temperature */
#define HAL_ADC_BITS 12u
#define HAL_DAC_CHANNELS 3u    /* gyro reference trims */

/* Flags passed to the scan interrupt. */
#define HAL_ADC_FLAG_OVERRUN 0x1u  /* a timer trigger came while the previous scan was converting */

/* End-of-sequence interrupt of a timer-triggered scan: one 12-bit code per mux input. */
typedef void (*hal_adc_scan_isr_t)(const uint16_t codes[HAL_ADC_CHANNELS], uint32_t flags);

/* Brings the backend up. Called once, first thing in fw_main. HAL_STOP: the board was powered down before
   it booted (return from main). */
hal_status_t hal_init(void);

/* Device time in ns since power-up (virtual time on the host). */
uint64_t hal_time_ns(void);

/* Starts the timer that triggers a scan of all channels every period_us; isr runs at each end of scan. */
hal_status_t hal_adc_start_scan(uint32_t period_us, hal_adc_scan_isr_t isr);
hal_status_t hal_adc_stop(void);

/* 8-bit DAC output; channel < HAL_DAC_CHANNELS. */
hal_status_t hal_dac_write(uint8_t channel, uint8_t code);

/* UART to the radio modem, 8N1. Non-blocking: copies at most hal_uart_tx_free() bytes into the
 * transmit FIFO and returns how many it took. */
size_t hal_uart_write(const uint8_t *data, size_t len);
size_t hal_uart_tx_free(void);
/* Nonzero once every byte written has left the line (transmit FIFO and shift register empty). */
int hal_uart_tx_idle(void);
uint32_t hal_uart_baud(void);

/* Sleeps until at least one interrupt has run (WFI): an end of scan or a received UART byte. HAL_OK to go on, HAL_STOP at power-down,
 * HAL_ERR_IO if the backend lost the device. */
hal_status_t hal_wait_for_event(void);

/* ---- Watchdog: once started it cannot be stopped (an independent watchdog); a reset follows when no
 * kick came for timeout_us. ---- */
hal_status_t hal_watchdog_start(uint32_t timeout_us);
void hal_watchdog_kick(void);

/* ---- Resets. ---- */
typedef enum {
    HAL_RESET_POWER_ON = 0,  /* power-up: RAM, retained RAM included, is undefined */
    HAL_RESET_WATCHDOG = 1,  /* the watchdog expired */
    HAL_RESET_SOFTWARE = 2,  /* hal_reset() */
    HAL_RESET_BROWN_OUT = 3  /* the supply fell below the brown-out threshold: RAM, retained RAM included, is lost */
} hal_reset_cause_t;

/* Why the MCU last came out of reset. */
hal_reset_cause_t hal_reset_cause(void);
/* Resets the MCU; returns only if the backend cannot (HAL_ERR_UNSUPPORTED). */
hal_status_t hal_reset(void);
/* A few bytes of RAM that keep their contents across a watchdog or software reset (not across power-up
 * or a brown-out: the firmware validates them itself). NULL and *bytes = 0 if the backend has none. */
void *hal_retained_ram(size_t *bytes);

/* ---- Non-volatile memory holding the calibration image (docs/firmware.md, "NVM image"). Erased bytes
 * read 0xFF. offset + len must lie within hal_nvm_size(). ---- */
size_t hal_nvm_size(void);
hal_status_t hal_nvm_read(uint32_t offset, uint8_t *buffer, size_t len);
hal_status_t hal_nvm_write(uint32_t offset, const uint8_t *data, size_t len);

/* ---- UART receive path (the downlink from the PC): non-blocking, copies at most capacity bytes of the
 * receive FIFO and returns how many. A byte arriving at a full FIFO is lost (counted by the backend). ---- */
size_t hal_uart_read(uint8_t *buffer, size_t capacity);

/* ---- Battery voltage in mV; HAL_ERR_UNSUPPORTED where the board has no measurement. ---- */
hal_status_t hal_battery_mv(uint16_t *millivolts);

/* Called by FW_ASSERT; never returns. The host backend reports it as a test failure. */
void hal_assert_failed(const char *file, int line, const char *expression);

#ifdef __cplusplus
}
#endif

#endif /* HAL_H */
