/*
 * The NVM image: calibration matrices and the thermal table, with a magic, a format version, a
 * payload length and a CRC-32 (docs/firmware.md, "NVM image", has the layout byte by byte).
 * Serialising and parsing into caller buffers; pure functions, no HAL calls, no heap.
 *
 *   off  size  field
 *   0    4     magic "IMUC" (0x49 0x4D 0x55 0x43)
 *   4    2     format version, uint16 LE (1)
 *   6    2     payload length, uint16 LE (356 in version 1)
 *   8    48    accelerometer calibration: 3x3 matrix row-major, then 3 offsets (float32 LE)
 *   56   48    gyroscope calibration, same layout
 *   104  1     thermal table row count (1..16)
 *   105  3     reserved, 0
 *   108  256   16 rows x (temperature degC, gyro x, y, z offset V), float32 LE; rows past the count are 0
 *   364  4     CRC-32 (IEEE) over bytes 0..363, uint32 LE
 *
 * Floats are IEEE-754 binary32: the target is a Cortex-M4F (single-precision FPU), 24 bits of mantissa
 * are 2^-24 relative, far below one ADC code (2^-12 of full scale), and the host reads the same bits.
 */
#ifndef FW_NVM_H
#define FW_NVM_H

#include <stddef.h>
#include <stdint.h>

#include "fw_thermal_table.h"

#ifdef __cplusplus
extern "C" {
#endif

#define FW_NVM_MAGIC_0 0x49u /* 'I' */
#define FW_NVM_MAGIC_1 0x4Du /* 'M' */
#define FW_NVM_MAGIC_2 0x55u /* 'U' */
#define FW_NVM_MAGIC_3 0x43u /* 'C' */
#define FW_NVM_FORMAT_VERSION 1u

#define FW_NVM_HEADER_BYTES 8u
#define FW_NVM_CALIBRATION_BYTES 48u /* 12 floats */
#define FW_NVM_TABLE_ROW_BYTES 16u   /* 4 floats */
#define FW_NVM_TABLE_BYTES (4u + FW_THERMAL_TABLE_MAX_POINTS * FW_NVM_TABLE_ROW_BYTES)
#define FW_NVM_PAYLOAD_BYTES (2u * FW_NVM_CALIBRATION_BYTES + FW_NVM_TABLE_BYTES) /* 356 */
#define FW_NVM_CRC_BYTES 4u
#define FW_NVM_IMAGE_BYTES (FW_NVM_HEADER_BYTES + FW_NVM_PAYLOAD_BYTES + FW_NVM_CRC_BYTES) /* 368 */

/* Offsets of the fields in the image. */
#define FW_NVM_OFFSET_ACCELEROMETER 8u
#define FW_NVM_OFFSET_GYROSCOPE 56u
#define FW_NVM_OFFSET_TABLE_COUNT 104u
#define FW_NVM_OFFSET_TABLE_ROWS 108u
#define FW_NVM_OFFSET_CRC 364u

/*
 * One sensor triad's calibration: physical = matrix * codes + offset, where codes are the three
 * channels' ADC codes as floats (gyros after the thermal remainder is taken off, fw_thermal_table.h).
 * Physical units: m/s^2 for the accelerometers, deg/s for the gyros. This is the [C | c] of the
 * least-squares calibration with an augmented measurement matrix (PAPER_NOTES, eq. 4 and 5).
 */
typedef struct {
    float matrix[3][3]; /* [row = output axis][column = channel x, y, z] */
    float offset[3];
} fw_calibration_t;

typedef struct {
    fw_calibration_t accelerometer;
    fw_calibration_t gyroscope;
    fw_thermal_table_t thermal;
} fw_nvm_contents_t;

/*
 * The nominal values, used when the image is missing or corrupt: diagonal matrices of the nominal
 * sensitivity per code (accelerometers 5 V / 4096 / G 10 / 100 mV/g * 9.80665 = 0.011971 m/s^2, gyros
 * 5 V / 4096 / 10 / 0.67 mV/(deg/s) = 0.18219 deg/s), offsets that put code 2047.5 (the output mid
 * voltage, 2.5 V) at zero, and fw_thermal_nominal_table (no thermal correction).
 */
void fw_nvm_nominal(fw_nvm_contents_t *contents);

/* FW_OK if every float is finite and the thermal table is valid; FW_ERR_NVM_CONTENT otherwise. */
int fw_nvm_validate(const fw_nvm_contents_t *contents);

/* Writes the FW_NVM_IMAGE_BYTES image. Returns that length, FW_ERR_ARG (null pointer),
 * FW_ERR_BUFFER_TOO_SMALL, or FW_ERR_NVM_CONTENT (contents that parse would refuse are not written). */
int fw_nvm_serialise(const fw_nvm_contents_t *contents, uint8_t *image, size_t capacity);

/*
 * Checks and decodes an image, in this order: FW_ERR_NVM_TRUNCATED (shorter than a header),
 * FW_ERR_NVM_BLANK (header all 0xFF: erased flash, or all 0x00), FW_ERR_NVM_MAGIC, FW_ERR_NVM_VERSION,
 * FW_ERR_NVM_LENGTH, FW_ERR_NVM_TRUNCATED (shorter than the image the header announces),
 * FW_ERR_NVM_CRC, FW_ERR_NVM_CONTENT; FW_OK and *contents filled otherwise (untouched on error).
 * Bytes after the image are ignored (an NVM page is larger than the image).
 */
int fw_nvm_parse(const uint8_t *image, size_t len, fw_nvm_contents_t *contents);

/* Boot: fw_nvm_parse, and on any error the nominal values. Returns the parse status, so that the caller
 * can report it (FW_FAULT_NVM_INVALID); *contents is always usable. */
int fw_nvm_load(const uint8_t *image, size_t len, fw_nvm_contents_t *contents);

#ifdef __cplusplus
}
#endif

#endif /* FW_NVM_H */
