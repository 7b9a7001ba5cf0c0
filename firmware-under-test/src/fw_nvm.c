#include "fw_nvm.h"

#include <float.h>

#include "fw_assert.h"
#include "fw_crc32.h"
#include "fw_error.h"

_Static_assert(sizeof(float) == 4u && FLT_MANT_DIG == 24 && FLT_MAX_EXP == 128,
               "the image stores IEEE-754 binary32 floats");
_Static_assert(FW_NVM_PAYLOAD_BYTES == 356u, "docs/firmware.md documents 356 payload bytes");
_Static_assert(FW_NVM_OFFSET_CRC == FW_NVM_HEADER_BYTES + FW_NVM_PAYLOAD_BYTES, "CRC after the payload");
_Static_assert(FW_NVM_OFFSET_TABLE_ROWS + FW_THERMAL_TABLE_MAX_POINTS * FW_NVM_TABLE_ROW_BYTES ==
                   FW_NVM_OFFSET_CRC,
               "table rows end where the CRC starts");

static bool is_finite(float x)
{
    return (x == x) && (x - x == 0.0f);
}

static void put_u16(uint8_t *out, uint16_t value)
{
    out[0] = (uint8_t)(value & 0xFFu);
    out[1] = (uint8_t)(value >> 8);
}

static void put_u32(uint8_t *out, uint32_t value)
{
    out[0] = (uint8_t)(value & 0xFFu);
    out[1] = (uint8_t)((value >> 8) & 0xFFu);
    out[2] = (uint8_t)((value >> 16) & 0xFFu);
    out[3] = (uint8_t)(value >> 24);
}

static uint16_t get_u16(const uint8_t *in)
{
    return (uint16_t)(in[0] | (in[1] << 8));
}

static uint32_t get_u32(const uint8_t *in)
{
    return (uint32_t)in[0] | ((uint32_t)in[1] << 8) | ((uint32_t)in[2] << 16) | ((uint32_t)in[3] << 24);
}

/* A float's bits through a union: defined in C11 (6.5.2.3, footnote 95), and no <string.h>, which is
 * not a freestanding header. */
typedef union {
    float value;
    uint32_t bits;
} f32_bits_t;

static void put_f32(uint8_t *out, float value)
{
    f32_bits_t pun;
    pun.value = value;
    put_u32(out, pun.bits);
}

static float get_f32(const uint8_t *in)
{
    f32_bits_t pun;
    pun.bits = get_u32(in);
    return pun.value;
}

static void put_calibration(uint8_t *out, const fw_calibration_t *calibration)
{
    for (size_t row = 0; row < 3u; ++row) {
        for (size_t column = 0; column < 3u; ++column) {
            put_f32(&out[4u * (3u * row + column)], calibration->matrix[row][column]);
        }
    }
    for (size_t axis = 0; axis < 3u; ++axis) {
        put_f32(&out[36u + 4u * axis], calibration->offset[axis]);
    }
}

static void get_calibration(const uint8_t *in, fw_calibration_t *calibration)
{
    for (size_t row = 0; row < 3u; ++row) {
        for (size_t column = 0; column < 3u; ++column) {
            calibration->matrix[row][column] = get_f32(&in[4u * (3u * row + column)]);
        }
    }
    for (size_t axis = 0; axis < 3u; ++axis) {
        calibration->offset[axis] = get_f32(&in[36u + 4u * axis]);
    }
}

static bool calibration_finite(const fw_calibration_t *calibration)
{
    for (size_t row = 0; row < 3u; ++row) {
        for (size_t column = 0; column < 3u; ++column) {
            if (!is_finite(calibration->matrix[row][column])) {
                return false;
            }
        }
        if (!is_finite(calibration->offset[row])) {
            return false;
        }
    }
    return true;
}

static void nominal_calibration(fw_calibration_t *calibration, float per_code)
{
    fw_calibration_t nominal = {0};
    for (size_t axis = 0; axis < 3u; ++axis) {
        nominal.matrix[axis][axis] = per_code;
        nominal.offset[axis] = -2047.5f * per_code;
    }
    *calibration = nominal;
}

void fw_nvm_nominal(fw_nvm_contents_t *contents)
{
    FW_ASSERT(contents != NULL);
    const float sensor_v_per_code = 5.0f / 4096.0f / 10.0f;
    nominal_calibration(&contents->accelerometer, sensor_v_per_code / 0.100f * 9.80665f);
    nominal_calibration(&contents->gyroscope, sensor_v_per_code / 0.00067f);
    fw_thermal_nominal_table(&contents->thermal);
}

int fw_nvm_validate(const fw_nvm_contents_t *contents)
{
    if (contents == NULL) {
        return FW_ERR_ARG;
    }
    if (!calibration_finite(&contents->accelerometer) || !calibration_finite(&contents->gyroscope) ||
        fw_thermal_table_validate(&contents->thermal) != FW_OK) {
        return FW_ERR_NVM_CONTENT;
    }
    return FW_OK;
}

int fw_nvm_serialise(const fw_nvm_contents_t *contents, uint8_t *image, size_t capacity)
{
    if (contents == NULL || image == NULL) {
        return FW_ERR_ARG;
    }
    if (capacity < FW_NVM_IMAGE_BYTES) {
        return FW_ERR_BUFFER_TOO_SMALL;
    }
    if (fw_nvm_validate(contents) != FW_OK) {
        return FW_ERR_NVM_CONTENT;
    }
    for (size_t i = 0; i < FW_NVM_IMAGE_BYTES; ++i) {
        image[i] = 0u;
    }
    image[0] = FW_NVM_MAGIC_0;
    image[1] = FW_NVM_MAGIC_1;
    image[2] = FW_NVM_MAGIC_2;
    image[3] = FW_NVM_MAGIC_3;
    put_u16(&image[4], (uint16_t)FW_NVM_FORMAT_VERSION);
    put_u16(&image[6], (uint16_t)FW_NVM_PAYLOAD_BYTES);
    put_calibration(&image[FW_NVM_OFFSET_ACCELEROMETER], &contents->accelerometer);
    put_calibration(&image[FW_NVM_OFFSET_GYROSCOPE], &contents->gyroscope);
    const fw_thermal_table_t *table = &contents->thermal;
    image[FW_NVM_OFFSET_TABLE_COUNT] = table->count;
    for (size_t i = 0; i < table->count; ++i) {
        uint8_t *row = &image[FW_NVM_OFFSET_TABLE_ROWS + FW_NVM_TABLE_ROW_BYTES * i];
        put_f32(&row[0], table->points[i].temperature_c);
        for (size_t g = 0; g < FW_THERMAL_GYROS; ++g) {
            put_f32(&row[4u + 4u * g], table->points[i].gyro_offset_v[g]);
        }
    }
    put_u32(&image[FW_NVM_OFFSET_CRC], fw_crc32(image, FW_NVM_OFFSET_CRC));
    return (int)FW_NVM_IMAGE_BYTES;
}

static bool all_bytes_equal(const uint8_t *bytes, size_t len, uint8_t value)
{
    for (size_t i = 0; i < len; ++i) {
        if (bytes[i] != value) {
            return false;
        }
    }
    return true;
}

int fw_nvm_parse(const uint8_t *image, size_t len, fw_nvm_contents_t *contents)
{
    if (image == NULL || contents == NULL) {
        return FW_ERR_ARG;
    }
    if (len < FW_NVM_HEADER_BYTES) {
        return FW_ERR_NVM_TRUNCATED;
    }
    if (all_bytes_equal(image, FW_NVM_HEADER_BYTES, 0xFFu) || all_bytes_equal(image, FW_NVM_HEADER_BYTES, 0x00u)) {
        return FW_ERR_NVM_BLANK;
    }
    if (image[0] != FW_NVM_MAGIC_0 || image[1] != FW_NVM_MAGIC_1 || image[2] != FW_NVM_MAGIC_2 ||
        image[3] != FW_NVM_MAGIC_3) {
        return FW_ERR_NVM_MAGIC;
    }
    if (get_u16(&image[4]) != FW_NVM_FORMAT_VERSION) {
        return FW_ERR_NVM_VERSION;
    }
    if (get_u16(&image[6]) != FW_NVM_PAYLOAD_BYTES) {
        return FW_ERR_NVM_LENGTH;
    }
    if (len < FW_NVM_IMAGE_BYTES) {
        return FW_ERR_NVM_TRUNCATED;
    }
    if (get_u32(&image[FW_NVM_OFFSET_CRC]) != fw_crc32(image, FW_NVM_OFFSET_CRC)) {
        return FW_ERR_NVM_CRC;
    }
    /* The CRC proves the bytes are the ones written; a writer that bypassed fw_nvm_serialise could
     * still have stored values the firmware cannot use. */
    fw_nvm_contents_t decoded = {0};
    get_calibration(&image[FW_NVM_OFFSET_ACCELEROMETER], &decoded.accelerometer);
    get_calibration(&image[FW_NVM_OFFSET_GYROSCOPE], &decoded.gyroscope);
    uint8_t count = image[FW_NVM_OFFSET_TABLE_COUNT];
    if (count == 0u || count > FW_THERMAL_TABLE_MAX_POINTS ||
        !all_bytes_equal(&image[FW_NVM_OFFSET_TABLE_COUNT + 1u], 3u, 0x00u)) {
        return FW_ERR_NVM_CONTENT;
    }
    decoded.thermal.count = count;
    for (size_t i = 0; i < count; ++i) {
        const uint8_t *row = &image[FW_NVM_OFFSET_TABLE_ROWS + FW_NVM_TABLE_ROW_BYTES * i];
        decoded.thermal.points[i].temperature_c = get_f32(&row[0]);
        for (size_t g = 0; g < FW_THERMAL_GYROS; ++g) {
            decoded.thermal.points[i].gyro_offset_v[g] = get_f32(&row[4u + 4u * g]);
        }
    }
    if (fw_nvm_validate(&decoded) != FW_OK) {
        return FW_ERR_NVM_CONTENT;
    }
    *contents = decoded;
    return FW_OK;
}

int fw_nvm_load(const uint8_t *image, size_t len, fw_nvm_contents_t *contents)
{
    FW_ASSERT(contents != NULL);
    int status = fw_nvm_parse(image, len, contents);
    if (status != FW_OK) {
        fw_nvm_nominal(contents);
    }
    return status;
}
