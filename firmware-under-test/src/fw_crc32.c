#include "fw_crc32.h"

/* Bit by bit, like fw_crc16.c: the NVM image is checked once at boot and after a write, so the 1 KB
 * table a faster version needs is not worth its flash. */
uint32_t fw_crc32_update(uint32_t state, const uint8_t *data, size_t len)
{
    for (size_t i = 0; i < len; ++i) {
        state ^= data[i];
        for (int bit = 0; bit < 8; ++bit) {
            uint32_t mask = (uint32_t)0u - (state & 1u);
            state = (state >> 1) ^ (0xEDB88320u & mask);
        }
    }
    return state;
}

uint32_t fw_crc32_final(uint32_t state)
{
    return state ^ 0xFFFFFFFFu;
}

uint32_t fw_crc32(const uint8_t *data, size_t len)
{
    return fw_crc32_final(fw_crc32_update(FW_CRC32_INIT, data, len));
}
