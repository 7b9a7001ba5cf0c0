/*
 * Downlink commands from the PC and their acknowledgements (docs/radio-protocol.md, "Downlink";
 * docs/firmware.md, "Commands"). Pure: a streaming parser with fixed-size state, a command builder (for
 * tests and tools), and the builder of the uplink acknowledgement packet (type 3). No HAL calls.
 *
 * Downlink packet, every multi-byte field little-endian:
 *   off  size  field
 *   0    2     sync 0x14 0x6F (the bitwise complement of the uplink's 0xEB 0x90)
 *   2    1     format version (high nibble, 1) | command type (low nibble, 0x8 .. 0xD)
 *   3    1     payload length N (0 .. FW_CMD_MAX_PAYLOAD_BYTES)
 *   4    2     command sequence number, uint16, chosen by the PC and echoed in the acknowledgement
 *   6    N     payload
 *   6+N  2     CRC-16/CCITT-FALSE over bytes 2 .. 5+N
 *
 * Acknowledgement (uplink type 3, the uplink header of fw_packet.h with device time), payload:
 *   0    2     command sequence number
 *   2    1     command type (the low nibble of the command's version/type byte)
 *   3    1     status (FW_ACK_*)
 *   4    2     read NVM with status OK only: NVM offset
 *   6    n     read NVM with status OK only: the n bytes read
 *   N = 4, or 6 + n for a read.
 */
#ifndef FW_COMMANDS_H
#define FW_COMMANDS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "fw_nvm.h"

#ifdef __cplusplus
extern "C" {
#endif

#define FW_CMD_SYNC_BYTE_0 0x14u
#define FW_CMD_SYNC_BYTE_1 0x6Fu
#define FW_CMD_FORMAT_VERSION 1u

/* Command types: 0x8 and up, so that no downlink type is an uplink type (1 samples, 2 status, 3 ack). */
#define FW_CMD_START 0x8u            /* N = 0: sample packets on */
#define FW_CMD_STOP 0x9u             /* N = 0: sample packets off; scans and status packets continue */
#define FW_CMD_SET_SCAN_PERIOD 0xAu  /* N = 2: scan period, uint16 us (sample rate = 1e6 / period) */
#define FW_CMD_READ_NVM 0xBu         /* N = 3: offset uint16, length uint8 1..FW_CMD_NVM_BLOCK_MAX */
#define FW_CMD_WRITE_NVM 0xCu        /* N = 2 + n: offset uint16, n data bytes, n = 1..FW_CMD_NVM_BLOCK_MAX */
#define FW_CMD_RESET 0xDu            /* N = 1: FW_CMD_RESET_KEY, so that one corrupted byte cannot reset */

#define FW_CMD_RESET_KEY 0xA5u
/* N = 1: FW_CMD_WATCHDOG_TEST_KEY. The watchdog self-test of a production check: the firmware
 * acknowledges, then stops kicking and spins (a main-loop hang) until the watchdog resets it. */
#define FW_CMD_WATCHDOG_TEST 0xEu
#define FW_CMD_WATCHDOG_TEST_KEY 0x5Au
#define FW_CMD_MIN_SCAN_PERIOD_US 1000u  /* 1 kHz: ten 98 us conversion sequences fit */
#define FW_CMD_MAX_SCAN_PERIOD_US 25000u /* 40 Hz: the 100 ms watchdog timeout must cover 4 scan periods */
#define FW_CMD_NVM_BLOCK_MAX 64u
#define FW_CMD_NVM_AREA_BYTES FW_NVM_IMAGE_BYTES /* offsets address the NVM image, 0 .. 367 */

#define FW_CMD_HEADER_BYTES 6u
#define FW_CMD_CRC_BYTES 2u
#define FW_CMD_MAX_PAYLOAD_BYTES (2u + FW_CMD_NVM_BLOCK_MAX) /* 66: the largest write */
#define FW_CMD_BYTES(payload_bytes) (FW_CMD_HEADER_BYTES + (payload_bytes) + FW_CMD_CRC_BYTES)
#define FW_CMD_MAX_BYTES FW_CMD_BYTES(FW_CMD_MAX_PAYLOAD_BYTES) /* 74 */

/* Acknowledgement. */
#define FW_PACKET_TYPE_ACK 3u
#define FW_ACK_BASE_PAYLOAD_BYTES 4u
#define FW_ACK_MAX_PAYLOAD_BYTES (6u + FW_CMD_NVM_BLOCK_MAX) /* 70 */

/* Acknowledgement status codes. The parser produces 0 .. 3; the firmware executing a command 4 .. 6. */
#define FW_ACK_OK 0u
#define FW_ACK_UNKNOWN_COMMAND 1u /* CRC good, type not in the command set */
#define FW_ACK_BAD_LENGTH 2u      /* CRC good, payload length wrong for the type */
#define FW_ACK_BAD_ARGUMENT 3u    /* CRC good, an argument out of range (period, NVM range, reset key) */
#define FW_ACK_REFUSED 4u         /* valid, but not in this state */
#define FW_ACK_NVM_ERROR 5u       /* the NVM access failed */
#define FW_ACK_HAL_ERROR 6u       /* another HAL call failed */

/* A command the parser decoded. status != FW_ACK_OK: a well-framed command that was rejected; the
 * firmware sends the acknowledgement with that status and does nothing else. */
typedef struct {
    uint8_t type;
    uint16_t sequence;
    uint8_t status;
    uint16_t scan_period_us;                  /* FW_CMD_SET_SCAN_PERIOD */
    uint16_t nvm_offset;                      /* FW_CMD_READ_NVM, FW_CMD_WRITE_NVM */
    uint8_t nvm_length;                       /* FW_CMD_READ_NVM, FW_CMD_WRITE_NVM */
    uint8_t nvm_data[FW_CMD_NVM_BLOCK_MAX];   /* FW_CMD_WRITE_NVM */
    uint8_t reset_key;                        /* FW_CMD_RESET, FW_CMD_WATCHDOG_TEST */
} fw_command_t;

typedef struct {
    uint32_t bytes_in;          /* bytes pushed */
    uint32_t bytes_skipped;     /* bytes not part of a CRC-good packet */
    uint32_t header_rejected;   /* a sync with a wrong version or a length above the maximum */
    uint32_t crc_rejected;      /* a sync and header whose CRC failed */
    uint32_t accepted;          /* commands with status FW_ACK_OK */
    uint32_t unknown_rejected;  /* CRC good, FW_ACK_UNKNOWN_COMMAND */
    uint32_t length_rejected;   /* CRC good, FW_ACK_BAD_LENGTH */
    uint32_t argument_rejected; /* CRC good, FW_ACK_BAD_ARGUMENT */
} fw_cmd_counters_t;

typedef struct {
    uint8_t bytes[FW_CMD_MAX_BYTES];
    size_t count;
    fw_cmd_counters_t counters;
} fw_cmd_parser_t;

void fw_cmd_parser_reset(fw_cmd_parser_t *parser);

/*
 * Appends one received byte. Returns false, taking nothing, if the buffer is full: call fw_cmd_parser_poll
 * until it returns false, after which a push always succeeds. Typical use, per received byte:
 *   fw_cmd_parser_push(&p, byte);  while (fw_cmd_parser_poll(&p, &cmd)) { execute or reject, ack }
 */
bool fw_cmd_parser_push(fw_cmd_parser_t *parser, uint8_t byte);

/*
 * Consumes buffered bytes until one CRC-good packet is decoded (true, *command filled) or more bytes are
 * needed (false). Garbage before a sync is skipped; after a header or CRC rejection the hunt restarts at
 * the byte after the rejected sync byte, so a real command that starts inside a false candidate is found.
 */
bool fw_cmd_parser_poll(fw_cmd_parser_t *parser, fw_command_t *command);

const fw_cmd_counters_t *fw_cmd_parser_counters(const fw_cmd_parser_t *parser);

/* For status packets: commands received = CRC-good packets (accepted + the three CRC-good rejections);
 * commands rejected = every rejection (header, CRC, unknown, length, argument). */
uint32_t fw_cmd_commands_received(const fw_cmd_counters_t *counters);
uint32_t fw_cmd_commands_rejected(const fw_cmd_counters_t *counters);

/*
 * Encodes a command (type, sequence and the fields its type uses; status is ignored) without checking
 * its arguments, so that tests can build invalid ones. payload_bytes_override >= 0 forces the length
 * byte and the number of payload bytes taken from the fields (0 .. FW_CMD_MAX_PAYLOAD_BYTES); pass -1
 * for the type's own length. Unknown types get an empty payload. Returns the packet length,
 * FW_ERR_ARG or FW_ERR_BUFFER_TOO_SMALL.
 */
int fw_cmd_build(uint8_t *packet, size_t capacity, const fw_command_t *command, int payload_bytes_override);

typedef struct {
    uint16_t command_sequence;
    uint8_t command_type;
    uint8_t status;
    uint16_t nvm_offset;  /* with data_length > 0 */
    uint8_t data_length;  /* 0, or 1 .. FW_CMD_NVM_BLOCK_MAX bytes read */
    const uint8_t *data;
} fw_ack_t;

/* Builds an acknowledgement packet (uplink type 3) with the uplink's own sequence number and device time.
 * Returns its length (16, or 18 + n), FW_ERR_ARG or FW_ERR_BUFFER_TOO_SMALL. */
int fw_ack_build(uint8_t *packet, size_t capacity, uint16_t sequence, uint32_t device_time_us,
                 const fw_ack_t *ack);

#ifdef __cplusplus
}
#endif

#endif /* FW_COMMANDS_H */
