/*
 * Radio packet format v1 (docs/radio-protocol.md): building sample and status packets into a caller
 * buffer. Pure functions: no HAL calls, no state.
 *
 *   off  size  field
 *   0    2     sync 0xEB 0x90
 *   2    1     format version (high nibble) | type (low nibble)
 *   3    1     payload length N
 *   4    2     sequence number (LE)
 *   6    4     device time, us (LE)
 *   10   N     payload
 *   10+N 2     CRC-16/CCITT-FALSE over bytes 2 .. 9+N (LE)
 */
#ifndef FW_PACKET_H
#define FW_PACKET_H

#include <stddef.h>
#include <stdint.h>

#include "fw_pack12.h"
#include "hal.h"

#ifdef __cplusplus
extern "C" {
#endif

#define FW_PACKET_SYNC_BYTE_0 0xEBu
#define FW_PACKET_SYNC_BYTE_1 0x90u
#define FW_PACKET_FORMAT_VERSION 1u
#define FW_PACKET_TYPE_SAMPLES 1u
#define FW_PACKET_TYPE_STATUS 2u

#define FW_PACKET_HEADER_BYTES 10u
#define FW_PACKET_CRC_BYTES 2u
#define FW_PACKET_MAX_PAYLOAD_BYTES 255u /* the length field is one byte */
/* Whole packet size for a payload of payload_bytes. */
#define FW_PACKET_BYTES(payload_bytes) (FW_PACKET_HEADER_BYTES + (payload_bytes) + FW_PACKET_CRC_BYTES)
#define FW_PACKET_MAX_BYTES FW_PACKET_BYTES(FW_PACKET_MAX_PAYLOAD_BYTES)

/* Sample payload: scan count (1 byte), scan period in us (2 bytes), then the packed codes. */
#define FW_SAMPLE_PAYLOAD_BYTES(scan_count) (3u + FW_PACK12_BYTES((scan_count) * HAL_ADC_CHANNELS))
#define FW_SAMPLE_MAX_SCANS 24u /* FW_SAMPLE_PAYLOAD_BYTES(24) = 255, the largest that fits */

#define FW_STATUS_PAYLOAD_BYTES 47u /* docs/radio-protocol.md, "Status payload" */

/* Mux order of the codes in a scan. */
enum {
    FW_CHANNEL_ACC_X = 0,
    FW_CHANNEL_ACC_Y = 1,
    FW_CHANNEL_ACC_Z = 2,
    FW_CHANNEL_GYRO_X = 3,
    FW_CHANNEL_GYRO_Y = 4,
    FW_CHANNEL_GYRO_Z = 5,
    FW_CHANNEL_TEMPERATURE = 6
};

/* One end-of-scan interrupt: the 7 codes in mux order and the device time when it ran. */
typedef struct {
    uint16_t codes[HAL_ADC_CHANNELS];
    uint64_t t_ns; /* hal_time_ns() at the interrupt */
} fw_scan_t;

/* Status state bits. */
#define FW_STATUS_STATE_TRANSMITTING 0x01u /* sample packets are being sent (start / stop commands) */
#define FW_STATUS_STATE_BOOT 0x02u         /* the boot marker: the first packet of this boot (a status packet) */

/* Fields of the status payload, in payload order. */
typedef struct {
    uint32_t packets_sent;          /* packets enqueued before this one */
    uint32_t tx_overflows;          /* packets dropped whole because the transmit queue was full */
    uint32_t adc_overruns;          /* scans lost (ring full) plus scans flagged HAL_ADC_FLAG_OVERRUN */
    uint16_t fault_flags;           /* fw_fault_flags.h */
    uint16_t last_temperature_code; /* temperature channel code of the last accepted scan */
    uint8_t version_major;
    uint8_t version_minor;
    uint32_t uptime_ms;             /* since this boot (wraps after 49.7 days) */
    uint16_t battery_mv;            /* 0: not measured */
    uint32_t commands_received;     /* CRC-good command packets */
    uint32_t commands_rejected;     /* every rejected command packet (header, CRC, type, length, argument) */
    uint16_t resets;                /* warm resets since power-up (watchdog and software) */
    uint8_t reset_cause;            /* hal_reset_cause_t of this boot */
    uint8_t state;                  /* FW_STATUS_STATE_* */
    uint16_t scan_period_us;
    uint8_t dac_codes[HAL_DAC_CHANNELS]; /* gyro x, y, z reference trims in effect */
    uint16_t sample_packets;        /* sample packets enqueued since the previous status packet */
    uint32_t sample_crc32;          /* CRC-32 of their payloads, in order (the end-to-end check) */
} fw_status_report_t;

/*
 * Builds a sample packet of scan_count scans (1..FW_SAMPLE_MAX_SCANS) into packet. The device time
 * field is scans[0].t_ns / 1000. Returns the packet length in bytes, FW_ERR_ARG for a bad scan count
 * or null pointer, FW_ERR_BUFFER_TOO_SMALL if packet_capacity cannot hold it.
 */
int fw_packet_build_samples(uint8_t *packet, size_t packet_capacity, uint16_t sequence,
                            uint16_t scan_period_us, const fw_scan_t *scans, size_t scan_count);

/* Builds a status packet; returns its length (59 bytes) or FW_ERR_ARG / FW_ERR_BUFFER_TOO_SMALL. */
int fw_packet_build_status(uint8_t *packet, size_t packet_capacity, uint16_t sequence,
                           uint32_t device_time_us, const fw_status_report_t *status);

#ifdef __cplusplus
}
#endif

#endif /* FW_PACKET_H */
