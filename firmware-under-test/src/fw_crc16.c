#include "fw_crc16.h"

/* Bit by bit: a 57-byte packet every 20 ms costs nothing worth a 512-byte table in flash. */
uint16_t fw_crc16_update(uint16_t crc, const uint8_t *data, size_t len)
{
    for (size_t i = 0; i < len; ++i) {
        crc = (uint16_t)(crc ^ ((uint16_t)data[i] << 8));
        for (int bit = 0; bit < 8; ++bit) {
            unsigned shifted = (unsigned)crc << 1;
            crc = (uint16_t)((crc & 0x8000u) ? (shifted ^ 0x1021u) : shifted);
        }
    }
    return crc;
}

uint16_t fw_crc16(const uint8_t *data, size_t len)
{
    return fw_crc16_update((uint16_t)FW_CRC16_INIT, data, len);
}
