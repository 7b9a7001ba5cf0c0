#include "fw_packet.h"

#include "fw_crc16.h"
#include "fw_error.h"
#include "fw_le.h"

static void put_header(uint8_t *packet, uint8_t type, uint8_t payload_bytes, uint16_t sequence,
                       uint32_t device_time_us)
{
    packet[0] = FW_PACKET_SYNC_BYTE_0;
    packet[1] = FW_PACKET_SYNC_BYTE_1;
    packet[2] = (uint8_t)((FW_PACKET_FORMAT_VERSION << 4) | type);
    packet[3] = payload_bytes;
    fw_put_u16_le(&packet[4], sequence);
    fw_put_u32_le(&packet[6], device_time_us);
}

/* The CRC covers version/type through the end of the payload: everything but sync and CRC. */
static int put_crc(uint8_t *packet, size_t payload_bytes)
{
    size_t covered = FW_PACKET_HEADER_BYTES - 2u + payload_bytes;
    fw_put_u16_le(&packet[FW_PACKET_HEADER_BYTES + payload_bytes], fw_crc16(&packet[2], covered));
    return (int)FW_PACKET_BYTES(payload_bytes);
}

int fw_packet_build_samples(uint8_t *packet, size_t packet_capacity, uint16_t sequence,
                            uint16_t scan_period_us, const fw_scan_t *scans, size_t scan_count)
{
    if (packet == NULL || scans == NULL || scan_count == 0u || scan_count > FW_SAMPLE_MAX_SCANS) {
        return FW_ERR_ARG;
    }
    size_t payload_bytes = FW_SAMPLE_PAYLOAD_BYTES(scan_count);
    if (packet_capacity < FW_PACKET_BYTES(payload_bytes)) {
        return FW_ERR_BUFFER_TOO_SMALL;
    }
    uint32_t first_scan_time_us = (uint32_t)(scans[0].t_ns / 1000u); /* wraps every 71.6 min */
    put_header(packet, FW_PACKET_TYPE_SAMPLES, (uint8_t)payload_bytes, sequence, first_scan_time_us);

    uint8_t *payload = &packet[FW_PACKET_HEADER_BYTES];
    payload[0] = (uint8_t)scan_count;
    fw_put_u16_le(&payload[1], scan_period_us);
    uint8_t *packed = &payload[3];
    size_t code_index = 0;
    for (size_t scan = 0; scan < scan_count; ++scan) {
        for (size_t channel = 0; channel < HAL_ADC_CHANNELS; ++channel) {
            fw_pack12_put(packed, code_index++, scans[scan].codes[channel]);
        }
    }
    return put_crc(packet, payload_bytes);
}

int fw_packet_build_status(uint8_t *packet, size_t packet_capacity, uint16_t sequence,
                           uint32_t device_time_us, const fw_status_report_t *status)
{
    if (packet == NULL || status == NULL) {
        return FW_ERR_ARG;
    }
    if (packet_capacity < FW_PACKET_BYTES(FW_STATUS_PAYLOAD_BYTES)) {
        return FW_ERR_BUFFER_TOO_SMALL;
    }
    put_header(packet, FW_PACKET_TYPE_STATUS, (uint8_t)FW_STATUS_PAYLOAD_BYTES, sequence, device_time_us);

    uint8_t *payload = &packet[FW_PACKET_HEADER_BYTES];
    fw_put_u32_le(&payload[0], status->packets_sent);
    fw_put_u32_le(&payload[4], status->tx_overflows);
    fw_put_u32_le(&payload[8], status->adc_overruns);
    fw_put_u16_le(&payload[12], status->fault_flags);
    fw_put_u16_le(&payload[14], status->last_temperature_code);
    payload[16] = status->version_major;
    payload[17] = status->version_minor;
    fw_put_u32_le(&payload[18], status->uptime_ms);
    fw_put_u16_le(&payload[22], status->battery_mv);
    fw_put_u32_le(&payload[24], status->commands_received);
    fw_put_u32_le(&payload[28], status->commands_rejected);
    fw_put_u16_le(&payload[32], status->resets);
    payload[34] = status->reset_cause;
    payload[35] = status->state;
    fw_put_u16_le(&payload[36], status->scan_period_us);
    for (size_t i = 0; i < HAL_DAC_CHANNELS; ++i) {
        payload[38u + i] = status->dac_codes[i];
    }
    fw_put_u16_le(&payload[41], status->sample_packets);
    fw_put_u32_le(&payload[43], status->sample_crc32);
    return put_crc(packet, FW_STATUS_PAYLOAD_BYTES);
}
