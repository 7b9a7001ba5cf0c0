/*
 * The watchdog kick policy (docs/firmware.md, "Watchdog"). The main loop kicks only when it has made
 * progress, so a loop that still runs but no longer does its work (stuck waiting, scans piling up in the
 * ring) stops kicking and the watchdog resets the device. Pure functions; the HAL call that kicks the
 * hardware is the caller's.
 *
 * Progress:
 *   sampling      at least one scan taken out of the scan ring since the last kick, and the ring drained
 *                 (no scan pending) at the time of the decision
 *   not sampling  (stopped by a command) at least one main loop pass since the last kick
 */
#ifndef FW_WATCHDOG_H
#define FW_WATCHDOG_H

#include <stdbool.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Default timeout: 100 ms = 20 scans at 200 Hz, shorter than the 160 ms the scan ring can hold. */
#ifndef FW_WATCHDOG_TIMEOUT_US
#define FW_WATCHDOG_TIMEOUT_US 100000u
#endif

/* A timeout must cover this many scan periods: a kick needs a scan, and a status packet's work can
 * delay the drain by one more. */
#define FW_WATCHDOG_MIN_TIMEOUT_SCANS 4u

typedef struct {
    bool sampling;            /* the ADC scan timer is running */
    uint32_t scans_accepted;  /* scans the main loop has taken out of the ring (wraps) */
    uint32_t scans_pending;   /* scans in the ring now */
    uint32_t loop_iterations; /* main loop passes (wraps) */
} fw_watchdog_progress_t;

/* true if the loop should kick now, given the progress recorded at the last kick. Pure. */
bool fw_watchdog_should_kick(const fw_watchdog_progress_t *at_last_kick, const fw_watchdog_progress_t *now);

/* FW_OK if timeout_us covers FW_WATCHDOG_MIN_TIMEOUT_SCANS scan periods, FW_ERR_ARG otherwise. */
int fw_watchdog_check_timeout(uint32_t timeout_us, uint32_t scan_period_us);

/* The policy with its one piece of state: the progress at the last kick. */
typedef struct {
    fw_watchdog_progress_t at_last_kick;
    uint32_t kicks;
} fw_watchdog_policy_t;

/* Starts from the progress at boot (or at the hardware watchdog's start, which counts as a kick). */
void fw_watchdog_policy_reset(fw_watchdog_policy_t *policy, const fw_watchdog_progress_t *initial);

/* fw_watchdog_should_kick against the last kick; on true, records now as the last kick. */
bool fw_watchdog_policy_step(fw_watchdog_policy_t *policy, const fw_watchdog_progress_t *now);

#ifdef __cplusplus
}
#endif

#endif /* FW_WATCHDOG_H */
