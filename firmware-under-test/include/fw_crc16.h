/* CRC-16/CCITT-FALSE of the radio packets: poly 0x1021, init 0xFFFF, no reflection, xorout 0. */
#ifndef FW_CRC16_H
#define FW_CRC16_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define FW_CRC16_INIT 0xFFFFu

/* Continues a CRC over len more bytes; start with FW_CRC16_INIT. */
uint16_t fw_crc16_update(uint16_t crc, const uint8_t *data, size_t len);

/* The CRC of one buffer: fw_crc16_update(FW_CRC16_INIT, data, len). "123456789" gives 0x29B1. */
uint16_t fw_crc16(const uint8_t *data, size_t len);

#ifdef __cplusplus
}
#endif

#endif /* FW_CRC16_H */
