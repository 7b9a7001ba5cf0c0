/*
 * The firmware's main loop. The scan ISR only copies codes and a time stamp into a ring; the main loop,
 * woken by hal_wait_for_event, checks and zeroes the scans, turns them into packets, executes the PC's
 * commands and moves packet bytes to the UART. It kicks the watchdog only when it made progress.
 * All state is file-scope and reset by fw_main, so fw_main can run again in the same process (a reset);
 * what must survive a warm reset (sequence number, reset count) lives in the HAL's retained RAM.
 */
#include "fw_main.h"

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "fw_assert.h"
#include "fw_byte_queue.h"
#include "fw_commands.h"
#include "fw_config.h"
#include "fw_crc32.h"
#include "fw_error.h"
#include "fw_fault_flags.h"
#include "fw_nvm.h"
#include "fw_packet.h"
#include "fw_plausibility.h"
#include "fw_thermal_table.h"
#include "fw_watchdog.h"
#include "hal.h"

_Static_assert((FW_SCAN_RING & (FW_SCAN_RING - 1u)) == 0u && FW_SCAN_RING >= 2u,
               "FW_SCAN_RING must be a power of two (free-running ring counters wrap at 2^32)");
_Static_assert(FW_SCANS_PER_PACKET >= 1u && FW_SCANS_PER_PACKET <= FW_SAMPLE_MAX_SCANS,
               "FW_SCANS_PER_PACKET must fit the one-byte payload length");
_Static_assert(FW_SCAN_PERIOD_US >= FW_CMD_MIN_SCAN_PERIOD_US && FW_SCAN_PERIOD_US <= FW_CMD_MAX_SCAN_PERIOD_US,
               "the default scan period must be one the set-rate command could choose");
_Static_assert(FW_STATUS_PERIOD_SCANS >= 1u, "FW_STATUS_PERIOD_SCANS must be at least 1");
_Static_assert(FW_DAC_MID_CODE <= 0xFFu, "the trim DACs are 8 bits");
_Static_assert(FW_PACKET_BYTES(FW_SAMPLE_PAYLOAD_BYTES(FW_SCANS_PER_PACKET)) <= FW_TX_QUEUE_BYTES &&
                   FW_PACKET_BYTES(FW_STATUS_PAYLOAD_BYTES) <= FW_TX_QUEUE_BYTES &&
                   FW_PACKET_BYTES(FW_ACK_MAX_PAYLOAD_BYTES) <= FW_TX_QUEUE_BYTES,
               "the transmit queue must hold at least one packet of each type");
_Static_assert(HAL_DAC_CHANNELS == FW_THERMAL_GYROS, "one trim DAC per gyro");

/* Gyro channels in mux order, and the DAC that trims each (docs/device-profile.md). */
#define FW_FIRST_GYRO_CHANNEL FW_CHANNEL_GYRO_X

/* ---- Scan ring: the ISR is the only writer of head, the main loop the only writer of tail. ----
 * Counters run free, so head - tail is the fill level across wrap. volatile because the ISR interrupts
 * the main loop: each slot is written before head moves, and read before tail moves. */
static volatile fw_scan_t scan_ring[FW_SCAN_RING];
static volatile uint32_t scan_ring_head;
static volatile uint32_t scan_ring_tail;
static volatile uint32_t adc_overruns; /* written by the ISR only; a 32-bit read is atomic */

/* ---- What survives a warm reset, in the HAL's retained RAM, checked by a magic and a complement. ---- */
#define FW_RETAINED_MAGIC 0x52544E44u /* "RTND" */
typedef struct {
    uint32_t magic;
    uint16_t next_sequence;
    uint16_t resets;
    /* The last command executed, so that a retransmission of it (same sequence and type: its answer was
     * lost) is answered again and not executed twice, even across the reset it asked for. */
    uint16_t last_command_sequence;
    uint8_t last_command_type;   /* 0: none since power-up */
    uint8_t last_command_status;
    uint32_t check; /* ~(magic ^ next_sequence ^ (resets << 16) ^ the last command's fields) */
} fw_retained_t;

/* ---- Main-loop state. ---- */
static fw_scan_t pending_scans[FW_SCANS_PER_PACKET]; /* scans of the sample packet being filled */
static size_t pending_scan_count;
static uint64_t previous_scan_t_ns;
static uint32_t scans_since_status;
static uint16_t last_temperature_code;
static bool have_temperature;
static uint16_t next_sequence; /* shared by all packet types, wraps 65535 -> 0; kept across warm resets */
static uint16_t resets;
static uint16_t last_command_sequence;
static uint8_t last_command_type;
static uint8_t last_command_status;
static hal_reset_cause_t reset_cause;
static uint64_t boot_time_ns;
static uint32_t scans_accepted;
static uint32_t packets_built;
static uint32_t packets_sent;
static uint32_t tx_overflows;
static uint32_t tx_bytes_written;
static uint32_t loop_iterations;
static fw_byte_queue_t tx_queue;
static uint8_t packet_buffer[FW_PACKET_MAX_BYTES];

static bool transmitting;       /* sample packets on (start / stop); the ADC scans either way */
static uint16_t scan_period_us; /* the ADC timer's period */
static uint32_t status_period_scans;
static uint16_t sample_packets_since_status;
static uint32_t sample_crc_state; /* CRC-32 over the sample payloads enqueued since the last status */

/* NVM: the image as read (and as written by commands) and what the firmware runs on. */
static uint8_t nvm_image[FW_NVM_IMAGE_BYTES];
static fw_nvm_contents_t nvm;
static int nvm_status;

/* Thermal zeroing. */
static fw_thermal_params_t thermal_params;
static uint8_t dac_codes[HAL_DAC_CHANNELS];
static float gyro_remainder_codes[FW_THERMAL_GYROS]; /* subtracted from each gyro code */
static uint16_t thermal_flags;

static fw_plaus_state_t plausibility;
static fw_watchdog_policy_t watchdog;
static bool watchdog_running;
static bool scanning;
static fw_cmd_parser_t command_parser;

static void reset_state(void)
{
    for (size_t slot = 0; slot < FW_SCAN_RING; ++slot) {
        for (size_t channel = 0; channel < HAL_ADC_CHANNELS; ++channel) {
            scan_ring[slot].codes[channel] = 0;
        }
        scan_ring[slot].t_ns = 0;
    }
    scan_ring_head = 0;
    scan_ring_tail = 0;
    adc_overruns = 0;
    pending_scan_count = 0;
    previous_scan_t_ns = 0;
    scans_since_status = 0;
    last_temperature_code = 0;
    have_temperature = false;
    next_sequence = 0;
    resets = 0;
    last_command_sequence = 0;
    last_command_type = 0;
    last_command_status = 0;
    reset_cause = HAL_RESET_POWER_ON;
    boot_time_ns = 0;
    scans_accepted = 0;
    packets_built = 0;
    packets_sent = 0;
    tx_overflows = 0;
    tx_bytes_written = 0;
    loop_iterations = 0;
    fw_byte_queue_reset(&tx_queue);
    transmitting = true;
    scan_period_us = (uint16_t)FW_SCAN_PERIOD_US;
    status_period_scans = FW_STATUS_PERIOD_SCANS;
    sample_packets_since_status = 0;
    sample_crc_state = FW_CRC32_INIT;
    nvm_status = FW_OK;
    fw_nvm_nominal(&nvm);
    fw_thermal_default_params(&thermal_params);
    for (size_t i = 0; i < HAL_DAC_CHANNELS; ++i) {
        dac_codes[i] = (uint8_t)FW_DAC_MID_CODE;
        gyro_remainder_codes[i] = 0.0f;
    }
    thermal_flags = 0;
    fw_plaus_config_t plaus_config;
    fw_plaus_default_config(&plaus_config);
    fw_plaus_reset(&plausibility, &plaus_config);
    fw_watchdog_progress_t initial = {true, 0u, 0u, 0u};
    fw_watchdog_policy_reset(&watchdog, &initial);
    watchdog_running = false;
    scanning = false;
    fw_cmd_parser_reset(&command_parser);
}

/* ---- Retained RAM: byte copies, so that the HAL's area needs no particular alignment. ---- */
static uint32_t retained_check(const fw_retained_t *r)
{
    return ~(r->magic ^ (uint32_t)r->next_sequence ^ ((uint32_t)r->resets << 16) ^
             ((uint32_t)r->last_command_sequence << 8) ^ ((uint32_t)r->last_command_type << 24) ^
             (uint32_t)r->last_command_status);
}

static void retained_copy(void *to, const void *from, size_t bytes)
{
    unsigned char *t = (unsigned char *)to;
    const unsigned char *f = (const unsigned char *)from;
    for (size_t i = 0; i < bytes; ++i) {
        t[i] = f[i];
    }
}

static void retained_save(void)
{
    size_t bytes = 0;
    void *area = hal_retained_ram(&bytes);
    if (area == NULL || bytes < sizeof(fw_retained_t)) {
        return;
    }
    fw_retained_t r = {FW_RETAINED_MAGIC, next_sequence, resets, last_command_sequence, last_command_type,
                       last_command_status, 0u};
    r.check = retained_check(&r);
    retained_copy(area, &r, sizeof r);
}

/* After a warm reset the sequence goes on where it was (receivers see no restart) and the reset is
 * counted; after power-up, or if the retained bytes do not check, both start at 0. */
static void retained_restore(void)
{
    size_t bytes = 0;
    void *area = hal_retained_ram(&bytes);
    if (reset_cause == HAL_RESET_POWER_ON || area == NULL || bytes < sizeof(fw_retained_t)) {
        return;
    }
    fw_retained_t r;
    retained_copy(&r, area, sizeof r);
    if (r.magic != FW_RETAINED_MAGIC || r.check != retained_check(&r)) {
        return;
    }
    next_sequence = r.next_sequence;
    last_command_sequence = r.last_command_sequence;
    last_command_type = r.last_command_type;
    last_command_status = r.last_command_status;
    resets = r.resets == UINT16_MAX ? r.resets : (uint16_t)(r.resets + 1u);
}

/* End-of-scan interrupt: as short as possible, no packet work here. */
static void on_scan_complete(const uint16_t codes[HAL_ADC_CHANNELS], uint32_t flags)
{
    uint64_t now_ns = hal_time_ns();
    FW_ASSERT(codes != NULL);
    if ((flags & HAL_ADC_FLAG_OVERRUN) != 0u) {
        adc_overruns = adc_overruns + 1u;
    }
    uint32_t head = scan_ring_head;
    if (head - scan_ring_tail >= FW_SCAN_RING) {
        adc_overruns = adc_overruns + 1u; /* ring full: this scan is lost, and counted */
        return;
    }
    volatile fw_scan_t *slot = &scan_ring[head % FW_SCAN_RING];
    for (size_t channel = 0; channel < HAL_ADC_CHANNELS; ++channel) {
        slot->codes[channel] = codes[channel];
    }
    slot->t_ns = now_ns;
    scan_ring_head = head + 1u;
}

/* A packet takes the next sequence number whether or not it fits the queue, so a packet dropped here
 * shows at the receiver as a sequence gap, and the status packet's tx_overflows says where it went. */
static bool enqueue_packet(int packet_bytes)
{
    FW_ASSERT(packet_bytes > 0);
    if (packet_bytes <= 0) {
        return false;
    }
    next_sequence = (uint16_t)(next_sequence + 1u);
    retained_save();
    packets_built++;
    if (fw_byte_queue_push_all(&tx_queue, packet_buffer, (size_t)packet_bytes)) {
        packets_sent++;
        return true;
    }
    tx_overflows++;
    return false;
}

static void flush_sample_packet(void)
{
    if (pending_scan_count == 0u) {
        return;
    }
    int bytes = fw_packet_build_samples(packet_buffer, sizeof packet_buffer, next_sequence, scan_period_us,
                                        pending_scans, pending_scan_count);
    if (enqueue_packet(bytes)) {
        /* The end-to-end check covers what left the firmware; a packet dropped here is a gap instead. */
        sample_crc_state = fw_crc32_update(sample_crc_state, &packet_buffer[FW_PACKET_HEADER_BYTES],
                                           (size_t)bytes - FW_PACKET_HEADER_BYTES - FW_PACKET_CRC_BYTES);
        sample_packets_since_status++;
    }
    pending_scan_count = 0;
}

static uint16_t fault_flags_now(void)
{
    uint16_t flags = thermal_flags;
    if (nvm_status != FW_OK) {
        flags |= FW_FAULT_NVM_INVALID;
    }
    if (reset_cause == HAL_RESET_WATCHDOG) {
        flags |= FW_FAULT_WATCHDOG_RESET;
    }
    return (uint16_t)(flags | fw_plaus_take_latched(&plausibility));
}

/* boot: the boot marker (FW_STATUS_STATE_BOOT), sent once as the first packet of every boot. */
static void emit_status_packet(bool boot)
{
    uint16_t battery_mv = 0;
    if (hal_battery_mv(&battery_mv) != HAL_OK) {
        battery_mv = 0;
    }
    const fw_cmd_counters_t *commands = fw_cmd_parser_counters(&command_parser);
    uint64_t now_ns = hal_time_ns();
    fw_status_report_t status = {
        .packets_sent = packets_sent,
        .tx_overflows = tx_overflows,
        .adc_overruns = adc_overruns,
        .fault_flags = fault_flags_now(),
        .last_temperature_code = last_temperature_code,
        .version_major = (uint8_t)FW_VERSION_MAJOR,
        .version_minor = (uint8_t)FW_VERSION_MINOR,
        .uptime_ms = (uint32_t)((now_ns - boot_time_ns) / 1000000u),
        .battery_mv = battery_mv,
        .commands_received = fw_cmd_commands_received(commands),
        .commands_rejected = fw_cmd_commands_rejected(commands),
        .resets = resets,
        .reset_cause = (uint8_t)reset_cause,
        .state = (uint8_t)((transmitting ? FW_STATUS_STATE_TRANSMITTING : 0u) | (boot ? FW_STATUS_STATE_BOOT : 0u)),
        .scan_period_us = scan_period_us,
        .dac_codes = {dac_codes[0], dac_codes[1], dac_codes[2]},
        .sample_packets = sample_packets_since_status,
        .sample_crc32 = fw_crc32_final(sample_crc_state),
    };
    sample_packets_since_status = 0;
    sample_crc_state = FW_CRC32_INIT;
    enqueue_packet(fw_packet_build_status(packet_buffer, sizeof packet_buffer, next_sequence,
                                          (uint32_t)(now_ns / 1000u), &status));
}

/* Thermal zeroing (docs/firmware.md): the table's offsets at the LM335's temperature. A DAC is re-trimmed
 * only when its ideal code is more than the hysteresis away (DAC steps disturb the analog chain; the
 * digital correction is exact either way), and the remainder against the trim in effect is subtracted
 * from that gyro's codes. With may_retrim false the DACs are left alone: the boot-time zeroing of the
 * first scan, which must not disturb the chain it is about to read. */
static void update_thermal_zeroing(bool may_retrim)
{
    if (!have_temperature) {
        return;
    }
    fw_thermal_zeroing_t zeroing;
    if (fw_thermal_zeroing(&nvm.thermal, &thermal_params, last_temperature_code, &zeroing) != FW_OK) {
        thermal_flags = FW_FAULT_THERMAL_SATURATED; /* the table was validated at load: not expected */
        return;
    }
    thermal_flags = (uint16_t)((zeroing.saturated ? FW_FAULT_THERMAL_SATURATED : 0u) |
                               (zeroing.out_of_range ? FW_FAULT_THERMAL_OUT_OF_RANGE : 0u));
    const float lsb_v = thermal_params.adc_reference_v / (float)(1u << HAL_ADC_BITS);
    for (uint8_t gyro = 0; gyro < FW_THERMAL_GYROS; ++gyro) {
        uint8_t ideal = zeroing.gyro[gyro].dac_code;
        int distance = (int)ideal - (int)dac_codes[gyro];
        if (may_retrim && (distance > (int)FW_DAC_RETRIM_HYSTERESIS_CODES ||
                           -distance > (int)FW_DAC_RETRIM_HYSTERESIS_CODES || zeroing.gyro[gyro].saturated)) {
            if (ideal != dac_codes[gyro] && hal_dac_write(gyro, ideal) == HAL_OK) {
                dac_codes[gyro] = ideal;
            }
        }
        float trim_v = ((float)dac_codes[gyro] - (float)thermal_params.dac_mid_code) * thermal_params.dac_trim_step_v;
        float remainder_v = zeroing.lookup.gyro_offset_v[gyro] - trim_v;
        gyro_remainder_codes[gyro] = remainder_v * thermal_params.gain / lsb_v;
    }
}

/* The receiver dates scan i of a packet as device_time + i * scan_period. A scan more than half a
 * period off that grid (scans lost to a full ring, a missed trigger) must start a new packet. */
static bool follows_on_period_grid(uint64_t t_ns)
{
    const uint64_t period_ns = (uint64_t)scan_period_us * 1000u;
    uint64_t step_ns = t_ns - previous_scan_t_ns;
    return step_ns >= period_ns / 2u && step_ns <= period_ns + period_ns / 2u;
}

static void accept_scan(fw_scan_t *scan)
{
    /* Plausibility on the raw codes: a stuck or railed converter must be seen as it is. */
    (void)fw_plaus_update(&plausibility, scan->codes);
    last_temperature_code = scan->codes[FW_CHANNEL_TEMPERATURE];
    if (!have_temperature) {
        /* The first scan brings the first temperature: zero from this scan on, digitally only, so that no
         * scan leaves unzeroed; the DACs follow at the first status period. */
        have_temperature = true;
        update_thermal_zeroing(false);
    }
    for (size_t gyro = 0; gyro < FW_THERMAL_GYROS; ++gyro) {
        size_t channel = FW_FIRST_GYRO_CHANNEL + gyro;
        scan->codes[channel] = fw_thermal_correct_code(scan->codes[channel], gyro_remainder_codes[gyro]);
    }
    scans_accepted++;
    if (transmitting) {
        if (pending_scan_count > 0u && !follows_on_period_grid(scan->t_ns)) {
            flush_sample_packet();
        }
        pending_scans[pending_scan_count++] = *scan;
        previous_scan_t_ns = scan->t_ns;
        if (pending_scan_count == FW_SCANS_PER_PACKET) {
            flush_sample_packet();
        }
    }
    if (++scans_since_status >= status_period_scans) {
        scans_since_status = 0;
        update_thermal_zeroing(true);
        emit_status_packet(false);
    }
}

static void drain_scans(void)
{
    while (scan_ring_tail != scan_ring_head) {
        uint32_t tail = scan_ring_tail;
        const volatile fw_scan_t *slot = &scan_ring[tail % FW_SCAN_RING];
        fw_scan_t scan;
        for (size_t channel = 0; channel < HAL_ADC_CHANNELS; ++channel) {
            scan.codes[channel] = slot->codes[channel];
        }
        scan.t_ns = slot->t_ns;
        scan_ring_tail = tail + 1u; /* the slot is free for the ISR only after it has been copied */
        accept_scan(&scan);
    }
}

/* Moves min(queued, hal_uart_tx_free()) bytes to the UART: at most two writes, as the ring wraps. */
static void pump_tx(void)
{
    size_t uart_free = hal_uart_tx_free();
    while (uart_free > 0u && fw_byte_queue_count(&tx_queue) > 0u) {
        size_t contiguous = 0;
        const uint8_t *bytes = fw_byte_queue_peek(&tx_queue, &contiguous);
        size_t chunk = contiguous < uart_free ? contiguous : uart_free;
        size_t taken = hal_uart_write(bytes, chunk);
        FW_ASSERT(taken <= chunk);
        if (taken > chunk) {
            taken = chunk;
        }
        fw_byte_queue_drop(&tx_queue, taken);
        tx_bytes_written += (uint32_t)taken;
        uart_free -= taken;
        if (taken < chunk) {
            break; /* the FIFO took less than it offered: try again at the next event */
        }
    }
}

/* HAL failures pass through unchanged; a status outside hal_status_t becomes FW_ERR_HAL_STATUS. */
static int error_from_hal(hal_status_t status)
{
    return (int)status < 0 ? (int)status : FW_ERR_HAL_STATUS;
}

static void send_ack(const fw_command_t *command, uint8_t status, uint16_t nvm_offset, uint8_t data_length,
                     const uint8_t *data)
{
    fw_ack_t ack = {command->sequence, command->type, status, nvm_offset, data_length, data};
    /* Remembered before the packet is enqueued: enqueue_packet saves the retained RAM. */
    last_command_sequence = command->sequence;
    last_command_type = command->type;
    last_command_status = status;
    enqueue_packet(fw_ack_build(packet_buffer, sizeof packet_buffer, next_sequence,
                                (uint32_t)(hal_time_ns() / 1000u), &ack));
}

/* Restarts the ADC timer at the current period; status packets stay once a second. */
static hal_status_t restart_scanning(void);

/* Whether the traffic at a scan period fits the UART (8N1: baud / 10 bytes per second): sample packets of
 * FW_SCANS_PER_PACKET scans plus one status packet per second. The radio's air rate is the modem's and
 * not known here (docs/radio-protocol.md, "Bit-rate budget"). */
static bool traffic_fits_uart(uint32_t period_us)
{
    uint64_t sample_bytes_per_s = (uint64_t)FW_PACKET_BYTES(FW_SAMPLE_PAYLOAD_BYTES(FW_SCANS_PER_PACKET)) * 1000000u /
                                  ((uint64_t)period_us * FW_SCANS_PER_PACKET);
    uint64_t needed = sample_bytes_per_s + FW_PACKET_BYTES(FW_STATUS_PAYLOAD_BYTES);
    return needed * 10u <= (uint64_t)hal_uart_baud();
}

/* The watchdog self-test: acknowledge, then hang the main loop the way a busy wait on a dead peripheral
 * would: interrupts still run and the UART is still fed (so the acknowledgement leaves), but no scan is
 * drained and the watchdog is never kicked again. Returns only at power-down. */
static hal_status_t hang_for_watchdog_test(void)
{
    hal_status_t status;
    while ((status = hal_wait_for_event()) == HAL_OK) {
        pump_tx();
    }
    return status;
}

/* Executes one CRC-good command (the parser decided its status) and acknowledges it. A hang requested by
 * the watchdog test is reported through *hang. */
static void execute_command(const fw_command_t *command, bool *hang)
{
    if (last_command_type != 0u && command->sequence == last_command_sequence && command->type == last_command_type) {
        /* A retransmission (docs/radio-protocol.md, "Acknowledgement"): its answer was lost. Answered
         * again with the first answer's status and nothing executed; a read answers with the data again
         * (reading changes nothing). */
        if (command->type == FW_CMD_READ_NVM && last_command_status == FW_ACK_OK) {
            send_ack(command, FW_ACK_OK, command->nvm_offset, command->nvm_length, &nvm_image[command->nvm_offset]);
        } else {
            send_ack(command, last_command_status, 0u, 0u, NULL);
        }
        return;
    }
    if (command->status != FW_ACK_OK) {
        send_ack(command, command->status, 0u, 0u, NULL);
        return;
    }
    switch (command->type) {
    case FW_CMD_START:
        transmitting = true;
        send_ack(command, FW_ACK_OK, 0u, 0u, NULL);
        break;
    case FW_CMD_STOP:
        flush_sample_packet();
        transmitting = false;
        send_ack(command, FW_ACK_OK, 0u, 0u, NULL);
        break;
    case FW_CMD_SET_SCAN_PERIOD:
        /* Only while stopped: a period change mid-stream would break the packets' time grid, and the
         * watchdog's timeout must cover 4 scan periods. */
        if (transmitting || fw_watchdog_check_timeout(FW_WATCHDOG_TIMEOUT_US, command->scan_period_us) != FW_OK ||
            !traffic_fits_uart(command->scan_period_us)) {
            send_ack(command, FW_ACK_REFUSED, 0u, 0u, NULL);
            break;
        }
        scan_period_us = command->scan_period_us;
        send_ack(command, restart_scanning() == HAL_OK ? FW_ACK_OK : FW_ACK_HAL_ERROR, 0u, 0u, NULL);
        break;
    case FW_CMD_READ_NVM:
        send_ack(command, FW_ACK_OK, command->nvm_offset, command->nvm_length, &nvm_image[command->nvm_offset]);
        break;
    case FW_CMD_WRITE_NVM: {
        if (hal_nvm_write(command->nvm_offset, command->nvm_data, command->nvm_length) != HAL_OK) {
            send_ack(command, FW_ACK_NVM_ERROR, 0u, 0u, NULL);
            break;
        }
        for (size_t i = 0; i < command->nvm_length; ++i) {
            nvm_image[command->nvm_offset + i] = command->nvm_data[i];
        }
        /* A block at a time: the image becomes the one the firmware runs on once it is whole and valid. */
        fw_nvm_contents_t parsed;
        if (fw_nvm_parse(nvm_image, sizeof nvm_image, &parsed) == FW_OK) {
            nvm = parsed;
            nvm_status = FW_OK;
        }
        send_ack(command, FW_ACK_OK, 0u, 0u, NULL);
        break;
    }
    case FW_CMD_RESET:
        send_ack(command, FW_ACK_OK, 0u, 0u, NULL);
        /* The acknowledgement goes out first (a reset whose answer is lost would be retransmitted): the
         * queue and then the UART itself must be empty, since a reset loses what is still in its FIFO. */
        while ((fw_byte_queue_count(&tx_queue) > 0u || !hal_uart_tx_idle()) && hal_wait_for_event() == HAL_OK) {
            pump_tx();
        }
        (void)hal_reset();
        break; /* only if the backend cannot reset */
    case FW_CMD_WATCHDOG_TEST:
        send_ack(command, watchdog_running ? FW_ACK_OK : FW_ACK_REFUSED, 0u, 0u, NULL);
        *hang = watchdog_running;
        break;
    default:
        send_ack(command, FW_ACK_UNKNOWN_COMMAND, 0u, 0u, NULL);
        break;
    }
}

static void receive_commands(bool *hang)
{
    uint8_t bytes[16];
    size_t count;
    while ((count = hal_uart_read(bytes, sizeof bytes)) > 0u) {
        for (size_t i = 0; i < count; ++i) {
            fw_command_t command;
            while (!fw_cmd_parser_push(&command_parser, bytes[i])) {
                while (fw_cmd_parser_poll(&command_parser, &command)) {
                    execute_command(&command, hang);
                }
            }
            while (fw_cmd_parser_poll(&command_parser, &command)) {
                execute_command(&command, hang);
            }
        }
    }
}

static hal_status_t restart_scanning(void)
{
    if (scanning) {
        (void)hal_adc_stop();
    }
    flush_sample_packet();
    status_period_scans = (uint32_t)((uint64_t)FW_STATUS_PERIOD_SCANS * FW_SCAN_PERIOD_US / scan_period_us);
    if (status_period_scans == 0u) {
        status_period_scans = 1u;
    }
    scans_since_status = 0;
    hal_status_t status = hal_adc_start_scan(scan_period_us, on_scan_complete);
    scanning = status == HAL_OK;
    return status;
}

static void kick_watchdog_on_progress(void)
{
    loop_iterations++;
    fw_watchdog_progress_t now = {true, scans_accepted, scan_ring_head - scan_ring_tail, loop_iterations};
    if (watchdog_running && fw_watchdog_policy_step(&watchdog, &now)) {
        hal_watchdog_kick();
    }
}

static void boot_nvm(void)
{
    size_t size = hal_nvm_size();
    hal_status_t status = size >= sizeof nvm_image ? hal_nvm_read(0u, nvm_image, sizeof nvm_image) : HAL_ERR_UNSUPPORTED;
    if (status != HAL_OK) {
        for (size_t i = 0; i < sizeof nvm_image; ++i) {
            nvm_image[i] = 0xFFu; /* no NVM: as if erased */
        }
    }
    nvm_status = fw_nvm_load(nvm_image, sizeof nvm_image, &nvm);
}

int fw_main(void)
{
    hal_status_t status = hal_init();
    reset_state();
    if (status != HAL_OK) {
        return status == HAL_STOP ? FW_OK : error_from_hal(status);
    }
    boot_time_ns = hal_time_ns();
    reset_cause = hal_reset_cause();
    retained_restore();
    retained_save();
    boot_nvm();
    for (uint8_t channel = 0; channel < HAL_DAC_CHANNELS; ++channel) {
        status = hal_dac_write(channel, (uint8_t)FW_DAC_MID_CODE);
        if (status != HAL_OK) {
            return error_from_hal(status);
        }
    }
    status = restart_scanning();
    if (status != HAL_OK) {
        return error_from_hal(status);
    }
    /* The boot marker: receivers recognise the new boot from it and count on across it. */
    emit_status_packet(true);
    pump_tx();
    /* A backend without a watchdog runs without one; the status packets then never show its reset. */
    watchdog_running = hal_watchdog_start(FW_WATCHDOG_TIMEOUT_US) == HAL_OK;
    while ((status = hal_wait_for_event()) == HAL_OK) {
        bool hang = false;
        drain_scans();
        receive_commands(&hang);
        pump_tx();
        if (hang) {
            status = hang_for_watchdog_test();
            break;
        }
        kick_watchdog_on_progress();
    }
    return status == HAL_STOP ? FW_OK : error_from_hal(status);
}

void fw_read_counters(fw_counters_t *counters)
{
    if (counters == NULL) {
        return;
    }
    counters->scans_accepted = scans_accepted;
    counters->adc_overruns = adc_overruns;
    counters->packets_built = packets_built;
    counters->packets_sent = packets_sent;
    counters->tx_overflows = tx_overflows;
    counters->tx_bytes_written = tx_bytes_written;
}
