/* CRC-32 (IEEE 802.3, as in zlib/PNG): poly 0x04C11DB7 reflected (0xEDB88320), init 0xFFFFFFFF,
 * input and output reflected, xorout 0xFFFFFFFF. Check value CRC("123456789") = 0xCBF43926. */
#ifndef FW_CRC32_H
#define FW_CRC32_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define FW_CRC32_INIT 0xFFFFFFFFu

/* Continues a CRC over len more bytes. Start from FW_CRC32_INIT and finish with fw_crc32_final. */
uint32_t fw_crc32_update(uint32_t state, const uint8_t *data, size_t len);

/* The final xor: fw_crc32_final(fw_crc32_update(FW_CRC32_INIT, d, n)) == fw_crc32(d, n). */
uint32_t fw_crc32_final(uint32_t state);

/* The CRC-32 of one buffer. */
uint32_t fw_crc32(const uint8_t *data, size_t len);

#ifdef __cplusplus
}
#endif

#endif /* FW_CRC32_H */
