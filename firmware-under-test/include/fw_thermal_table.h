/*
 * Thermal zeroing of the gyros (docs/firmware.md, "Thermal zeroing"): a tuning table of the three gyro
 * offsets indexed by temperature, the LM335 code -> temperature conversion, and the split of an offset
 * into a coarse 8-bit DAC trim (applied to the amplifier reference, before the gain stage) and a digital
 * remainder in ADC codes. Pure functions: no HAL calls, no state, no heap.
 *
 * Units, everywhere in this module:
 *   temperature        degrees Celsius (float)
 *   gyro offset        volts at the gyro's output, before the gain stage, relative to the nominal null
 *                      (the amplifier reference): V_sensor(zero rate) - V_reference. Positive = above.
 *   DAC trim           code 0..255; trim voltage = (code - dac_mid_code) * dac_trim_step_v, added to the
 *                      amplifier reference, so a trim equal to the offset nulls it
 *   remainder          volts at the sensor (remainder_v), and the same as ADC codes at the ADC input
 *                      (remainder_codes = remainder_v * gain / ADC LSB): the amount the offset still adds
 *                      to the channel's code; the firmware subtracts it digitally
 */
#ifndef FW_THERMAL_TABLE_H
#define FW_THERMAL_TABLE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define FW_THERMAL_GYROS 3u
#define FW_THERMAL_TABLE_MAX_POINTS 16u /* an oven run every 5 degC over -10..65 degC fits */
/* Bounds of a row's values. The LM335's rated range is -40..100 degC (storage -55..150): a row outside
 * -55..150 degC was not measured. A gyro output cannot leave its 5 V supply, so an offset from its null
 * beyond +-5 V is not one either. The bounds also keep the interpolation's differences finite. */
#define FW_THERMAL_TABLE_MIN_C (-55.0f)
#define FW_THERMAL_TABLE_MAX_C 150.0f
#define FW_THERMAL_OFFSET_LIMIT_V 5.0f

/* One row of the table: the three gyro offsets measured at one temperature. */
typedef struct {
    float temperature_c;
    float gyro_offset_v[FW_THERMAL_GYROS]; /* x, y, z */
} fw_thermal_point_t;

/* Rows in strictly increasing temperature; count 1..FW_THERMAL_TABLE_MAX_POINTS. Rows past count are
 * ignored (and stored as zeros in the NVM image). */
typedef struct {
    uint8_t count;
    fw_thermal_point_t points[FW_THERMAL_TABLE_MAX_POINTS];
} fw_thermal_table_t;

/* Conversion constants of the chains (device profile "paper" by default, docs/device-profile.md). */
typedef struct {
    float adc_reference_v;      /* 5.0: ADC full scale; code c is the voltage (c + 0.5) * ref / 4096 */
    float gain;                 /* 10: amplifier gain of every chain */
    float output_mid_v;         /* 2.5: amplifier output when the input equals its reference */
    float dac_trim_step_v;      /* 0.3 / 256: trim voltage of one DAC code */
    uint8_t dac_mid_code;       /* 128: the code of no trim */
    float thermal_reference_v;  /* 2.98: amplifier reference of the LM335 chain */
    float thermal_null_v;       /* 2.98: LM335 output at thermal_null_at_c */
    float thermal_null_at_c;    /* 25 */
    float thermal_v_per_c;      /* 0.010: LM335 sensitivity, 10 mV/K */
} fw_thermal_params_t;

/* Result of a table look-up. */
typedef struct {
    float gyro_offset_v[FW_THERMAL_GYROS];
    bool below_range; /* temperature < first row: the first row's offsets were used (clamped) */
    bool above_range; /* temperature > last row: the last row's offsets were used (clamped) */
} fw_thermal_lookup_t;

/* One gyro's DAC nulling. */
typedef struct {
    uint8_t dac_code;      /* the trim to write */
    bool saturated;        /* the offset is beyond the DAC's span: code clamped to 0 or 255 */
    float remainder_v;     /* offset - trim voltage, at the sensor; |.| <= step/2 unless saturated */
    float remainder_codes; /* remainder_v as ADC codes: subtract it from the channel's code */
} fw_dac_null_t;

/* The whole zeroing for one temperature reading. */
typedef struct {
    float temperature_c;
    fw_thermal_lookup_t lookup;
    fw_dac_null_t gyro[FW_THERMAL_GYROS];
    bool out_of_range; /* lookup.below_range || lookup.above_range */
    bool saturated;    /* any gyro[i].saturated */
} fw_thermal_zeroing_t;

/* The paper profile's constants. */
void fw_thermal_default_params(fw_thermal_params_t *params);

/* The nominal table: two rows, 0 and 50 degC, all offsets 0 (no correction until a table is loaded). */
void fw_thermal_nominal_table(fw_thermal_table_t *table);

/* FW_OK, or FW_ERR_TABLE if count is 0 or too large, temperatures are not strictly increasing, or an
 * entry is not finite or outside its bounds (above); FW_ERR_ARG for a null pointer. */
int fw_thermal_table_validate(const fw_thermal_table_t *table);

/* Linear interpolation between the two rows around temperature_c; outside the table, the end row's
 * offsets and a range flag. A one-row table gives that row everywhere (flagged off its temperature).
 * FW_OK, FW_ERR_ARG (null pointer, temperature not finite) or FW_ERR_TABLE (see validate). */
int fw_thermal_table_lookup(const fw_thermal_table_t *table, float temperature_c,
                            fw_thermal_lookup_t *result);

/* ADC code of the thermal channel -> degrees Celsius, inverting the nominal chain. */
float fw_thermal_temperature_c(uint16_t code, const fw_thermal_params_t *params);

/* Splits an offset (V at the sensor) into the nearest DAC trim and the remainder.
 * FW_OK, or FW_ERR_ARG (null pointer, offset not finite, non-positive step or gain). */
int fw_dac_null_offset_v(float offset_v, const fw_thermal_params_t *params, fw_dac_null_t *result);

/* The same from an offset measured in ADC codes with the trim at mid code (code at zero rate minus the
 * code of the output mid voltage): offset_v = offset_codes * LSB / gain. */
int fw_dac_null_offset_codes(float offset_codes, const fw_thermal_params_t *params,
                             fw_dac_null_t *result);

/* Look-up and DAC nulling for one reading of the thermal channel. FW_OK or an error of the above. */
int fw_thermal_zeroing(const fw_thermal_table_t *table, const fw_thermal_params_t *params,
                       uint16_t thermal_code, fw_thermal_zeroing_t *result);

/* A gyro code with the digital remainder taken off, rounded to nearest and clamped to 0..4095. */
uint16_t fw_thermal_correct_code(uint16_t code, float remainder_codes);

#ifdef __cplusplus
}
#endif

#endif /* FW_THERMAL_TABLE_H */
