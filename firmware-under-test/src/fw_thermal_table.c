#include "fw_thermal_table.h"

#include "fw_assert.h"
#include "fw_error.h"
#include "hal.h"

#define ADC_CODES 4096.0f /* 2^HAL_ADC_BITS */
#define ADC_MAX_CODE 4095

_Static_assert(HAL_ADC_BITS == 12u, "ADC_CODES assumes a 12-bit ADC");
_Static_assert(HAL_DAC_CHANNELS == FW_THERMAL_GYROS, "one DAC trim per gyro");

/* <math.h> is not a freestanding header: finiteness by hand (NaN != NaN, inf - inf is NaN). */
static bool is_finite(float x)
{
    return (x == x) && (x - x == 0.0f);
}

/* Round half away from zero; x must be within +-2^30. */
static long round_to_long(float x)
{
    return (long)(x >= 0.0f ? x + 0.5f : x - 0.5f);
}

void fw_thermal_default_params(fw_thermal_params_t *params)
{
    params->adc_reference_v = 5.0f;
    params->gain = 10.0f;
    params->output_mid_v = 2.5f;
    params->dac_trim_step_v = 0.3f / 256.0f;
    params->dac_mid_code = 128u;
    params->thermal_reference_v = 2.98f;
    params->thermal_null_v = 2.98f;
    params->thermal_null_at_c = 25.0f;
    params->thermal_v_per_c = 0.010f;
}

void fw_thermal_nominal_table(fw_thermal_table_t *table)
{
    fw_thermal_table_t nominal = {0};
    nominal.count = 2u;
    nominal.points[0].temperature_c = 0.0f;
    nominal.points[1].temperature_c = 50.0f;
    *table = nominal;
}

int fw_thermal_table_validate(const fw_thermal_table_t *table)
{
    if (table == NULL) {
        return FW_ERR_ARG;
    }
    if (table->count == 0u || table->count > FW_THERMAL_TABLE_MAX_POINTS) {
        return FW_ERR_TABLE;
    }
    for (size_t i = 0; i < table->count; ++i) {
        const fw_thermal_point_t *point = &table->points[i];
        /* The negated comparisons also refuse NaN; the bounds refuse infinities. */
        if (!(point->temperature_c >= FW_THERMAL_TABLE_MIN_C && point->temperature_c <= FW_THERMAL_TABLE_MAX_C)) {
            return FW_ERR_TABLE;
        }
        for (size_t g = 0; g < FW_THERMAL_GYROS; ++g) {
            const float offset_v = point->gyro_offset_v[g];
            if (!(offset_v >= -FW_THERMAL_OFFSET_LIMIT_V && offset_v <= FW_THERMAL_OFFSET_LIMIT_V)) {
                return FW_ERR_TABLE;
            }
        }
        if (i > 0u && !(point->temperature_c > table->points[i - 1u].temperature_c)) {
            return FW_ERR_TABLE;
        }
    }
    return FW_OK;
}

static void copy_offsets(const fw_thermal_point_t *point, float *offsets_v)
{
    for (size_t g = 0; g < FW_THERMAL_GYROS; ++g) {
        offsets_v[g] = point->gyro_offset_v[g];
    }
}

int fw_thermal_table_lookup(const fw_thermal_table_t *table, float temperature_c,
                            fw_thermal_lookup_t *result)
{
    if (result == NULL || !is_finite(temperature_c)) {
        return FW_ERR_ARG;
    }
    int status = fw_thermal_table_validate(table);
    if (status != FW_OK) {
        return status;
    }
    const fw_thermal_point_t *first = &table->points[0];
    const fw_thermal_point_t *last = &table->points[table->count - 1u];
    result->below_range = temperature_c < first->temperature_c;
    result->above_range = temperature_c > last->temperature_c;
    if (result->below_range) {
        copy_offsets(first, result->gyro_offset_v);
        return FW_OK;
    }
    if (result->above_range || table->count == 1u) {
        copy_offsets(last, result->gyro_offset_v);
        return FW_OK;
    }
    /* first <= t <= last and count >= 2: find the segment [lo, lo + 1] holding t. */
    size_t lo = 0;
    while (lo + 2u < table->count && temperature_c > table->points[lo + 1u].temperature_c) {
        ++lo;
    }
    const fw_thermal_point_t *a = &table->points[lo];
    const fw_thermal_point_t *b = &table->points[lo + 1u];
    FW_ASSERT(a->temperature_c <= temperature_c && temperature_c <= b->temperature_c);
    float fraction = (temperature_c - a->temperature_c) / (b->temperature_c - a->temperature_c);
    for (size_t g = 0; g < FW_THERMAL_GYROS; ++g) {
        result->gyro_offset_v[g] =
            a->gyro_offset_v[g] + fraction * (b->gyro_offset_v[g] - a->gyro_offset_v[g]);
    }
    return FW_OK;
}

float fw_thermal_temperature_c(uint16_t code, const fw_thermal_params_t *params)
{
    FW_ASSERT(params != NULL && params->gain > 0.0f && params->thermal_v_per_c > 0.0f);
    float adc_v = ((float)code + 0.5f) * params->adc_reference_v / ADC_CODES;
    float sensor_v = (adc_v - params->output_mid_v) / params->gain + params->thermal_reference_v;
    return params->thermal_null_at_c + (sensor_v - params->thermal_null_v) / params->thermal_v_per_c;
}

static float adc_lsb_v(const fw_thermal_params_t *params)
{
    return params->adc_reference_v / ADC_CODES;
}

int fw_dac_null_offset_v(float offset_v, const fw_thermal_params_t *params, fw_dac_null_t *result)
{
    if (params == NULL || result == NULL || !is_finite(offset_v) || !(params->dac_trim_step_v > 0.0f) ||
        !(params->gain > 0.0f) || !(params->adc_reference_v > 0.0f)) {
        return FW_ERR_ARG;
    }
    /* The ideal (fractional) code; beyond half a step outside 0..255 the DAC cannot null the offset. */
    float ideal = (float)params->dac_mid_code + offset_v / params->dac_trim_step_v;
    result->saturated = ideal < -0.5f || ideal > 255.5f;
    long code;
    if (ideal <= 0.0f) { /* clamp before rounding: a huge offset cannot overflow the conversion */
        code = 0;
    } else if (ideal >= 255.0f) {
        code = 255;
    } else {
        code = round_to_long(ideal);
    }
    result->dac_code = (uint8_t)code;
    float trim_v = (float)(code - (long)params->dac_mid_code) * params->dac_trim_step_v;
    result->remainder_v = offset_v - trim_v;
    result->remainder_codes = result->remainder_v * params->gain / adc_lsb_v(params);
    return FW_OK;
}

int fw_dac_null_offset_codes(float offset_codes, const fw_thermal_params_t *params,
                             fw_dac_null_t *result)
{
    if (params == NULL || !(params->gain > 0.0f)) {
        return FW_ERR_ARG;
    }
    return fw_dac_null_offset_v(offset_codes * adc_lsb_v(params) / params->gain, params, result);
}

int fw_thermal_zeroing(const fw_thermal_table_t *table, const fw_thermal_params_t *params,
                       uint16_t thermal_code, fw_thermal_zeroing_t *result)
{
    if (params == NULL || result == NULL || !(params->gain > 0.0f) || !(params->thermal_v_per_c > 0.0f)) {
        return FW_ERR_ARG;
    }
    result->temperature_c = fw_thermal_temperature_c(thermal_code, params);
    int status = fw_thermal_table_lookup(table, result->temperature_c, &result->lookup);
    if (status != FW_OK) {
        return status;
    }
    result->out_of_range = result->lookup.below_range || result->lookup.above_range;
    result->saturated = false;
    for (size_t g = 0; g < FW_THERMAL_GYROS; ++g) {
        status = fw_dac_null_offset_v(result->lookup.gyro_offset_v[g], params, &result->gyro[g]);
        if (status != FW_OK) {
            return status;
        }
        result->saturated = result->saturated || result->gyro[g].saturated;
    }
    return FW_OK;
}

uint16_t fw_thermal_correct_code(uint16_t code, float remainder_codes)
{
    float corrected = (float)code - remainder_codes;
    if (!(corrected > 0.0f)) { /* also catches NaN */
        return 0u;
    }
    if (corrected >= (float)ADC_MAX_CODE) {
        return (uint16_t)ADC_MAX_CODE;
    }
    return (uint16_t)round_to_long(corrected);
}
