#include "fw_commands.h"

#include "fw_assert.h"
#include "fw_crc16.h"
#include "fw_error.h"
#include "fw_le.h"
#include "fw_packet.h"

_Static_assert(FW_CMD_MAX_PAYLOAD_BYTES <= 255u, "the length field is one byte");
_Static_assert(FW_PACKET_BYTES(FW_ACK_MAX_PAYLOAD_BYTES) <= FW_PACKET_MAX_BYTES, "an ack fits a packet");
_Static_assert(FW_CMD_NVM_AREA_BYTES <= 65535u, "NVM offsets are uint16");

void fw_cmd_parser_reset(fw_cmd_parser_t *parser)
{
    FW_ASSERT(parser != NULL);
    fw_cmd_parser_t fresh = {0};
    *parser = fresh;
}

bool fw_cmd_parser_push(fw_cmd_parser_t *parser, uint8_t byte)
{
    FW_ASSERT(parser != NULL);
    if (parser->count >= sizeof parser->bytes) {
        return false;
    }
    parser->bytes[parser->count++] = byte;
    ++parser->counters.bytes_in;
    return true;
}

/* Drops the len oldest buffered bytes. */
static void drop(fw_cmd_parser_t *parser, size_t len)
{
    FW_ASSERT(len <= parser->count);
    for (size_t i = len; i < parser->count; ++i) {
        parser->bytes[i - len] = parser->bytes[i];
    }
    parser->count -= len;
}

static void skip(fw_cmd_parser_t *parser, size_t len)
{
    parser->counters.bytes_skipped += (uint32_t)len;
    drop(parser, len);
}

/* The status of a CRC-good packet's type, length and arguments; fills the command's fields. */
static uint8_t decode(const uint8_t *payload, size_t len, fw_command_t *command)
{
    switch (command->type) {
    case FW_CMD_START:
    case FW_CMD_STOP:
        return len == 0u ? FW_ACK_OK : FW_ACK_BAD_LENGTH;
    case FW_CMD_SET_SCAN_PERIOD:
        if (len != 2u) {
            return FW_ACK_BAD_LENGTH;
        }
        command->scan_period_us = fw_get_u16_le(payload);
        return command->scan_period_us >= FW_CMD_MIN_SCAN_PERIOD_US &&
                       command->scan_period_us <= FW_CMD_MAX_SCAN_PERIOD_US
                   ? FW_ACK_OK
                   : FW_ACK_BAD_ARGUMENT;
    case FW_CMD_READ_NVM:
        if (len != 3u) {
            return FW_ACK_BAD_LENGTH;
        }
        command->nvm_offset = fw_get_u16_le(payload);
        command->nvm_length = payload[2];
        return command->nvm_length >= 1u && command->nvm_length <= FW_CMD_NVM_BLOCK_MAX &&
                       (uint32_t)command->nvm_offset + command->nvm_length <= FW_CMD_NVM_AREA_BYTES
                   ? FW_ACK_OK
                   : FW_ACK_BAD_ARGUMENT;
    case FW_CMD_WRITE_NVM:
        if (len < 3u || len > 2u + FW_CMD_NVM_BLOCK_MAX) {
            return FW_ACK_BAD_LENGTH;
        }
        command->nvm_offset = fw_get_u16_le(payload);
        command->nvm_length = (uint8_t)(len - 2u);
        for (size_t i = 0; i < command->nvm_length; ++i) {
            command->nvm_data[i] = payload[2u + i];
        }
        return (uint32_t)command->nvm_offset + command->nvm_length <= FW_CMD_NVM_AREA_BYTES
                   ? FW_ACK_OK
                   : FW_ACK_BAD_ARGUMENT;
    case FW_CMD_RESET:
        if (len != 1u) {
            return FW_ACK_BAD_LENGTH;
        }
        command->reset_key = payload[0];
        return command->reset_key == FW_CMD_RESET_KEY ? FW_ACK_OK : FW_ACK_BAD_ARGUMENT;
    case FW_CMD_WATCHDOG_TEST:
        if (len != 1u) {
            return FW_ACK_BAD_LENGTH;
        }
        command->reset_key = payload[0];
        return command->reset_key == FW_CMD_WATCHDOG_TEST_KEY ? FW_ACK_OK : FW_ACK_BAD_ARGUMENT;
    default:
        return FW_ACK_UNKNOWN_COMMAND;
    }
}

static void count_status(fw_cmd_counters_t *counters, uint8_t status)
{
    switch (status) {
    case FW_ACK_OK:
        ++counters->accepted;
        break;
    case FW_ACK_UNKNOWN_COMMAND:
        ++counters->unknown_rejected;
        break;
    case FW_ACK_BAD_LENGTH:
        ++counters->length_rejected;
        break;
    default:
        FW_ASSERT(status == FW_ACK_BAD_ARGUMENT);
        ++counters->argument_rejected;
        break;
    }
}

bool fw_cmd_parser_poll(fw_cmd_parser_t *parser, fw_command_t *command)
{
    FW_ASSERT(parser != NULL && command != NULL);
    for (;;) {
        /* Hunt: keep a sync pair, or a lone first sync byte at the very end. */
        size_t start = 0;
        while (start < parser->count &&
               !(parser->bytes[start] == FW_CMD_SYNC_BYTE_0 &&
                 (start + 1u == parser->count || parser->bytes[start + 1u] == FW_CMD_SYNC_BYTE_1))) {
            ++start;
        }
        skip(parser, start);
        if (parser->count < FW_CMD_HEADER_BYTES) {
            return false;
        }
        uint8_t version = (uint8_t)(parser->bytes[2] >> 4);
        size_t payload_bytes = parser->bytes[3];
        if (version != FW_CMD_FORMAT_VERSION || payload_bytes > FW_CMD_MAX_PAYLOAD_BYTES) {
            ++parser->counters.header_rejected;
            skip(parser, 1u);
            continue;
        }
        size_t total = FW_CMD_BYTES(payload_bytes);
        if (parser->count < total) {
            return false;
        }
        uint16_t crc = fw_crc16(&parser->bytes[2], FW_CMD_HEADER_BYTES - 2u + payload_bytes);
        if (crc != fw_get_u16_le(&parser->bytes[FW_CMD_HEADER_BYTES + payload_bytes])) {
            ++parser->counters.crc_rejected;
            skip(parser, 1u);
            continue;
        }
        fw_command_t decoded = {0};
        decoded.type = (uint8_t)(parser->bytes[2] & 0x0Fu);
        decoded.sequence = fw_get_u16_le(&parser->bytes[4]);
        decoded.status = decode(&parser->bytes[FW_CMD_HEADER_BYTES], payload_bytes, &decoded);
        count_status(&parser->counters, decoded.status);
        *command = decoded;
        drop(parser, total);
        return true;
    }
}

const fw_cmd_counters_t *fw_cmd_parser_counters(const fw_cmd_parser_t *parser)
{
    FW_ASSERT(parser != NULL);
    return &parser->counters;
}

uint32_t fw_cmd_commands_received(const fw_cmd_counters_t *counters)
{
    FW_ASSERT(counters != NULL);
    return counters->accepted + counters->unknown_rejected + counters->length_rejected +
           counters->argument_rejected;
}

uint32_t fw_cmd_commands_rejected(const fw_cmd_counters_t *counters)
{
    FW_ASSERT(counters != NULL);
    return counters->header_rejected + counters->crc_rejected + counters->unknown_rejected +
           counters->length_rejected + counters->argument_rejected;
}

int fw_cmd_build(uint8_t *packet, size_t capacity, const fw_command_t *command, int payload_bytes_override)
{
    if (packet == NULL || command == NULL || command->type > 0x0Fu ||
        payload_bytes_override > (int)FW_CMD_MAX_PAYLOAD_BYTES) {
        return FW_ERR_ARG;
    }
    uint8_t payload[FW_CMD_MAX_PAYLOAD_BYTES] = {0};
    size_t natural = 0;
    switch (command->type) {
    case FW_CMD_SET_SCAN_PERIOD:
        fw_put_u16_le(payload, command->scan_period_us);
        natural = 2u;
        break;
    case FW_CMD_READ_NVM:
        fw_put_u16_le(payload, command->nvm_offset);
        payload[2] = command->nvm_length;
        natural = 3u;
        break;
    case FW_CMD_WRITE_NVM: {
        size_t n = command->nvm_length <= FW_CMD_NVM_BLOCK_MAX ? command->nvm_length : FW_CMD_NVM_BLOCK_MAX;
        fw_put_u16_le(payload, command->nvm_offset);
        for (size_t i = 0; i < n; ++i) {
            payload[2u + i] = command->nvm_data[i];
        }
        natural = 2u + n;
        break;
    }
    case FW_CMD_RESET:
    case FW_CMD_WATCHDOG_TEST:
        payload[0] = command->reset_key;
        natural = 1u;
        break;
    default:
        break;
    }
    size_t payload_bytes = payload_bytes_override >= 0 ? (size_t)payload_bytes_override : natural;
    if (capacity < FW_CMD_BYTES(payload_bytes)) {
        return FW_ERR_BUFFER_TOO_SMALL;
    }
    packet[0] = FW_CMD_SYNC_BYTE_0;
    packet[1] = FW_CMD_SYNC_BYTE_1;
    packet[2] = (uint8_t)((FW_CMD_FORMAT_VERSION << 4) | command->type);
    packet[3] = (uint8_t)payload_bytes;
    fw_put_u16_le(&packet[4], command->sequence);
    for (size_t i = 0; i < payload_bytes; ++i) {
        packet[FW_CMD_HEADER_BYTES + i] = payload[i];
    }
    fw_put_u16_le(&packet[FW_CMD_HEADER_BYTES + payload_bytes],
               fw_crc16(&packet[2], FW_CMD_HEADER_BYTES - 2u + payload_bytes));
    return (int)FW_CMD_BYTES(payload_bytes);
}

int fw_ack_build(uint8_t *packet, size_t capacity, uint16_t sequence, uint32_t device_time_us,
                 const fw_ack_t *ack)
{
    if (packet == NULL || ack == NULL || ack->command_type > 0x0Fu || ack->data_length > FW_CMD_NVM_BLOCK_MAX ||
        (ack->data_length > 0u && ack->data == NULL)) {
        return FW_ERR_ARG;
    }
    size_t payload_bytes =
        ack->data_length == 0u ? FW_ACK_BASE_PAYLOAD_BYTES : FW_ACK_BASE_PAYLOAD_BYTES + 2u + ack->data_length;
    if (capacity < FW_PACKET_BYTES(payload_bytes)) {
        return FW_ERR_BUFFER_TOO_SMALL;
    }
    /* The uplink header, as fw_packet.c writes it (docs/radio-protocol.md). */
    packet[0] = FW_PACKET_SYNC_BYTE_0;
    packet[1] = FW_PACKET_SYNC_BYTE_1;
    packet[2] = (uint8_t)((FW_PACKET_FORMAT_VERSION << 4) | FW_PACKET_TYPE_ACK);
    packet[3] = (uint8_t)payload_bytes;
    fw_put_u16_le(&packet[4], sequence);
    fw_put_u32_le(&packet[6], device_time_us);
    uint8_t *payload = &packet[FW_PACKET_HEADER_BYTES];
    fw_put_u16_le(&payload[0], ack->command_sequence);
    payload[2] = ack->command_type;
    payload[3] = ack->status;
    if (ack->data_length > 0u) {
        fw_put_u16_le(&payload[4], ack->nvm_offset);
        for (size_t i = 0; i < ack->data_length; ++i) {
            payload[6u + i] = ack->data[i];
        }
    }
    fw_put_u16_le(&packet[FW_PACKET_HEADER_BYTES + payload_bytes],
               fw_crc16(&packet[2], FW_PACKET_HEADER_BYTES - 2u + payload_bytes));
    return (int)FW_PACKET_BYTES(payload_bytes);
}
