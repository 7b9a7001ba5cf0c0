/*
 * 12-bit code packing of the sample payload: codes a, b -> 3 bytes
 *   a & 0xFF, (a >> 8) | ((b & 0xF) << 4), b >> 4
 * and an odd last code takes 2 bytes (low 8 bits, then high 4 bits in the low nibble).
 * Only the low 12 bits of a code are stored.
 */
#ifndef FW_PACK12_H
#define FW_PACK12_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Bytes that code_count packed codes take: ceil(12 * code_count / 8). */
#define FW_PACK12_BYTES(code_count) (((code_count) * 3u + 1u) / 2u)

/* Stores code number index. Codes must be put in increasing index order: an even index writes its
 * second byte whole (clearing the nibble the next code fills), an odd one ORs into it. */
void fw_pack12_put(uint8_t *packed, size_t index, uint16_t code);

/* Reads code number index back. */
uint16_t fw_pack12_get(const uint8_t *packed, size_t index);

/* Packs code_count codes; returns FW_PACK12_BYTES(code_count), the bytes written. */
size_t fw_pack12(const uint16_t *codes, size_t code_count, uint8_t *packed);

/* Unpacks code_count codes; returns FW_PACK12_BYTES(code_count), the bytes read. */
size_t fw_unpack12(const uint8_t *packed, size_t code_count, uint16_t *codes);

#ifdef __cplusplus
}
#endif

#endif /* FW_PACK12_H */
