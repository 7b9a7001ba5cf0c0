#include "fw_plausibility.h"

#include "fw_assert.h"
#include "fw_error.h"
#include "fw_fault_flags.h"
#include "fw_packet.h"

_Static_assert(HAL_ADC_CHANNELS <= 7u, "fault_flags has channel bits 8..14 only");

static void set_channel(fw_plaus_channel_config_t *c, uint16_t range_low, uint16_t range_high,
                        uint16_t stuck_scans, float noise_limit)
{
    c->stuck_scans = stuck_scans;
    c->rail_low_code = 45u;    /* 0.055 V: the amplifier's low rail is 0.05 V (code 41) */
    c->rail_high_code = 4050u; /* 4.944 V: the high rail is 4.95 V (code 4055) */
    c->rail_scans = 10u;       /* 50 ms at 200 Hz */
    c->range_low_code = range_low;
    c->range_high_code = range_high;
    c->range_scans = 10u;
    c->noise_window_scans = 200u; /* 1 s at 200 Hz */
    c->noise_limit_codes2 = noise_limit;
}

void fw_plaus_default_config(fw_plaus_config_t *config)
{
    FW_ASSERT(config != NULL);
    /* Accelerometers: +-2 g sensor range + 10 % = +-1802 codes around mid (1.2207e-3 g per code).
     * Gyros: +-300 deg/s + 10 % = +-1811 codes (0.18219 deg/s per code). Noise limit 25 codes^2
     * (sigma 5 codes: 0.06 m/s^2, 0.9 deg/s, 6 to 9 times the paper's e_r). */
    for (unsigned ch = FW_CHANNEL_ACC_X; ch <= FW_CHANNEL_ACC_Z; ++ch) {
        set_channel(&config->channel[ch], 246u, 3850u, 200u, 25.0f);
    }
    for (unsigned ch = FW_CHANNEL_GYRO_X; ch <= FW_CHANNEL_GYRO_Z; ++ch) {
        set_channel(&config->channel[ch], 237u, 3859u, 200u, 25.0f);
    }
    /* LM335: 5 .. 45 degC (81.92 codes per degC around code 2048 = 25 degC). Not checked for stuck: the
     * thermal channel has no noise and a steady temperature keeps its code for seconds. Noise limit
     * 4 codes^2 (sigma 0.024 degC). */
    set_channel(&config->channel[FW_CHANNEL_TEMPERATURE], 410u, 3686u, 0u, 4.0f);
}

int fw_plaus_validate_config(const fw_plaus_config_t *config)
{
    if (config == NULL) {
        return FW_ERR_ARG;
    }
    for (unsigned ch = 0; ch < HAL_ADC_CHANNELS; ++ch) {
        const fw_plaus_channel_config_t *c = &config->channel[ch];
        if ((c->rail_scans != 0u && c->rail_low_code >= c->rail_high_code) ||
            (c->range_scans != 0u && c->range_low_code >= c->range_high_code) ||
            (c->noise_window_scans != 0u && c->noise_window_scans < 3u) || !(c->noise_limit_codes2 >= 0.0f)) {
            return FW_ERR_ARG;
        }
    }
    return FW_OK;
}

void fw_plaus_reset(fw_plaus_state_t *state, const fw_plaus_config_t *config)
{
    FW_ASSERT(state != NULL && fw_plaus_validate_config(config) == FW_OK);
    fw_plaus_state_t fresh = {0};
    fresh.config = *config;
    *state = fresh;
}

/* A run counter that saturates instead of wrapping; true once it has reached limit (limit 0: never). */
static bool run(uint16_t *counter, bool condition, uint16_t limit)
{
    if (!condition) {
        *counter = 0u;
        return false;
    }
    if (*counter < UINT16_MAX) {
        ++*counter;
    }
    return limit != 0u && *counter >= limit;
}

static uint8_t update_channel(fw_plaus_channel_state_t *s, const fw_plaus_channel_config_t *c, uint16_t code)
{
    uint8_t faults = 0u;
    /* Stuck: stuck_run is the number of consecutive scans with this same code (1 after a change). */
    if (s->history >= 1u && code == s->previous[0]) {
        if (s->stuck_run < UINT16_MAX) {
            ++s->stuck_run;
        }
    } else {
        s->stuck_run = 1u;
    }
    if (c->stuck_scans != 0u && s->stuck_run >= c->stuck_scans) {
        faults |= FW_PLAUS_STUCK;
    }
    if (run(&s->rail_run, code <= c->rail_low_code || code >= c->rail_high_code, c->rail_scans)) {
        faults |= FW_PLAUS_RAIL;
    }
    if (run(&s->range_run, code < c->range_low_code || code > c->range_high_code, c->range_scans)) {
        faults |= FW_PLAUS_OUT_OF_RANGE;
    }
    if (c->noise_window_scans != 0u) {
        if (s->history >= 2u) {
            int32_t d2 = (int32_t)code - 2 * (int32_t)s->previous[0] + (int32_t)s->previous[1];
            s->noise_sum += (uint64_t)((int64_t)d2 * d2);
            ++s->noise_count;
        }
        if (s->noise_count >= c->noise_window_scans) {
            float variance = (float)s->noise_sum / (6.0f * (float)s->noise_count);
            s->noisy = variance > c->noise_limit_codes2;
            s->noise_sum = 0u;
            s->noise_count = 0u;
        }
        if (s->noisy) {
            faults |= FW_PLAUS_NOISY;
        }
    }
    s->previous[1] = s->previous[0];
    s->previous[0] = code;
    if (s->history < 2u) {
        ++s->history;
    }
    s->faults = faults;
    return faults;
}

uint16_t fw_plaus_update(fw_plaus_state_t *state, const uint16_t codes[HAL_ADC_CHANNELS])
{
    FW_ASSERT(state != NULL && codes != NULL);
    uint16_t flags = 0u;
    for (unsigned ch = 0; ch < HAL_ADC_CHANNELS; ++ch) {
        uint8_t faults = update_channel(&state->channel[ch], &state->config.channel[ch], codes[ch]);
        if (faults == 0u) {
            continue;
        }
        flags |= (uint16_t)(FW_FAULT_PLAUSIBILITY | FW_FAULT_CHANNEL(ch));
        if (faults & FW_PLAUS_STUCK) {
            flags |= FW_FAULT_STUCK;
        }
        if (faults & FW_PLAUS_RAIL) {
            flags |= FW_FAULT_RAIL;
        }
        if (faults & FW_PLAUS_OUT_OF_RANGE) {
            flags |= FW_FAULT_OUT_OF_RANGE;
        }
        if (faults & FW_PLAUS_NOISY) {
            flags |= FW_FAULT_NOISY;
        }
    }
    state->latched |= flags;
    return flags;
}

uint8_t fw_plaus_channel_faults(const fw_plaus_state_t *state, unsigned channel)
{
    FW_ASSERT(state != NULL && channel < HAL_ADC_CHANNELS);
    return state->channel[channel].faults;
}

uint16_t fw_plaus_take_latched(fw_plaus_state_t *state)
{
    FW_ASSERT(state != NULL);
    uint16_t latched = state->latched;
    state->latched = 0u;
    return latched;
}
