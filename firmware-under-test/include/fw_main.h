/* Entry point of the firmware core and its counters. */
#ifndef FW_MAIN_H
#define FW_MAIN_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/*
 * Runs the firmware until the HAL reports power-down: hal_init, DAC trims to mid code, timer-triggered
 * ADC scans, packetising and transmission. Resets all firmware state at its start, so it can run
 * several times in one process. Returns 0 after HAL_STOP; otherwise the negative hal_status_t of the
 * HAL call that failed, or FW_ERR_HAL_STATUS (fw_error.h) for a status the firmware does not know.
 */
int fw_main(void);

/* Counters of the current (or last) run of fw_main. */
typedef struct {
    uint32_t scans_accepted;   /* scans taken out of the scan ring by the main loop */
    uint32_t adc_overruns;     /* scans lost to a full ring + scans flagged HAL_ADC_FLAG_OVERRUN */
    uint32_t packets_built;    /* sample and status packets built (each took a sequence number) */
    uint32_t packets_sent;     /* packets enqueued whole for the UART */
    uint32_t tx_overflows;     /* packets dropped whole because the transmit queue was full */
    uint32_t tx_bytes_written; /* bytes the UART accepted */
} fw_counters_t;

/* Copies the counters; meant for the main loop's context or after fw_main has returned. */
void fw_read_counters(fw_counters_t *counters);

#ifdef __cplusplus
}
#endif

#endif /* FW_MAIN_H */
