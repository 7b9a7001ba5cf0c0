/*
 * Little-endian fields of the radio packets (uplink and downlink): one definition for every writer and
 * reader in the firmware.
 */
#ifndef FW_LE_H
#define FW_LE_H

#include <stdint.h>

static inline void fw_put_u16_le(uint8_t *out, uint16_t value)
{
    out[0] = (uint8_t)(value & 0xFFu);
    out[1] = (uint8_t)(value >> 8);
}

static inline void fw_put_u32_le(uint8_t *out, uint32_t value)
{
    out[0] = (uint8_t)(value & 0xFFu);
    out[1] = (uint8_t)((value >> 8) & 0xFFu);
    out[2] = (uint8_t)((value >> 16) & 0xFFu);
    out[3] = (uint8_t)(value >> 24);
}

static inline uint16_t fw_get_u16_le(const uint8_t *in)
{
    return (uint16_t)(in[0] | (in[1] << 8));
}

#endif /* FW_LE_H */
