/*
 * Plausibility checks of the 7 channels, one scan at a time (docs/firmware.md, "Plausibility checks"):
 *   stuck         the same code in stuck_scans consecutive scans
 *   rail          code <= rail_low_code or >= rail_high_code for rail_scans consecutive scans
 *   out of range  code < range_low_code or > range_high_code (the sensor's physical limits as codes)
 *                 for range_scans consecutive scans
 *   noisy         over each block of noise_window_scans scans, the noise variance estimate
 *                 sum(d2^2) / (6 * n), d2[k] = c[k] - 2 c[k-1] + c[k-2], exceeds noise_limit_codes2.
 *                 For white noise of variance s^2, E[d2^2] = 6 s^2; a motion signal band-limited by the
 *                 14 Hz filter barely contributes (a 1 Hz, 500-code sine gives |d2| < 0.5 code).
 * A check whose count (scans or window) is 0 is disabled. State is fixed-size, no heap.
 * Fault bits as in fw_fault_flags.h.
 */
#ifndef FW_PLAUSIBILITY_H
#define FW_PLAUSIBILITY_H

#include <stdbool.h>
#include <stdint.h>

#include "hal.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Which checks a channel fails (per-channel view). */
#define FW_PLAUS_STUCK 0x1u
#define FW_PLAUS_RAIL 0x2u
#define FW_PLAUS_OUT_OF_RANGE 0x4u
#define FW_PLAUS_NOISY 0x8u

typedef struct {
    uint16_t stuck_scans;
    uint16_t rail_low_code;
    uint16_t rail_high_code;
    uint16_t rail_scans;
    uint16_t range_low_code;
    uint16_t range_high_code;
    uint16_t range_scans;
    uint16_t noise_window_scans; /* 0 or >= 3 */
    float noise_limit_codes2;    /* variance limit, ADC codes squared */
} fw_plaus_channel_config_t;

typedef struct {
    fw_plaus_channel_config_t channel[HAL_ADC_CHANNELS];
} fw_plaus_config_t;

typedef struct {
    uint16_t previous[2]; /* c[k-1], c[k-2] */
    uint8_t history;      /* codes seen, saturating at 2 */
    uint16_t stuck_run;   /* consecutive scans with the current code */
    uint16_t rail_run;
    uint16_t range_run;
    uint16_t noise_count; /* d2 values in the current block */
    uint64_t noise_sum;   /* sum of d2^2 in the current block */
    bool noisy;           /* result of the last complete block */
    uint8_t faults;       /* FW_PLAUS_* currently failing */
} fw_plaus_channel_state_t;

typedef struct {
    fw_plaus_config_t config;
    fw_plaus_channel_state_t channel[HAL_ADC_CHANNELS];
    uint16_t latched; /* fault_flags bits seen since the last fw_plaus_take_latched */
} fw_plaus_state_t;

/* Thresholds for the paper profile (documented in docs/firmware.md). */
void fw_plaus_default_config(fw_plaus_config_t *config);

/* FW_OK, or FW_ERR_ARG for an inconsistent config (low >= high, noise window 1 or 2, negative limit). */
int fw_plaus_validate_config(const fw_plaus_config_t *config);

/* Starts the checks with a copy of config (which must validate: FW_ASSERT). */
void fw_plaus_reset(fw_plaus_state_t *state, const fw_plaus_config_t *config);

/* Feeds one scan; returns the fault_flags bits failing now (FW_FAULT_PLAUSIBILITY and bits 4..14). */
uint16_t fw_plaus_update(fw_plaus_state_t *state, const uint16_t codes[HAL_ADC_CHANNELS]);

/* FW_PLAUS_* bits failing now on one channel. */
uint8_t fw_plaus_channel_faults(const fw_plaus_state_t *state, unsigned channel);

/* The bits that were set at any scan since the previous call (for the next status packet), then clears
 * them: a fault lasting less than a status period is still reported once. */
uint16_t fw_plaus_take_latched(fw_plaus_state_t *state);

#ifdef __cplusplus
}
#endif

#endif /* FW_PLAUSIBILITY_H */
