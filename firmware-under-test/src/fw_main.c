/*
 * The firmware's main loop. The scan ISR only copies codes and a time stamp into a ring; the main loop,
 * woken by hal_wait_for_event, turns accepted scans into packets and moves packet bytes to the UART.
 * All state is file-scope and reset by fw_main, so fw_main can run again in the same process.
 */
#include "fw_main.h"

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "fw_assert.h"
#include "fw_byte_queue.h"
#include "fw_config.h"
#include "fw_error.h"
#include "fw_packet.h"
#include "hal.h"

_Static_assert((FW_SCAN_RING & (FW_SCAN_RING - 1u)) == 0u && FW_SCAN_RING >= 2u,
               "FW_SCAN_RING must be a power of two (free-running ring counters wrap at 2^32)");
_Static_assert(FW_SCANS_PER_PACKET >= 1u && FW_SCANS_PER_PACKET <= FW_SAMPLE_MAX_SCANS,
               "FW_SCANS_PER_PACKET must fit the one-byte payload length");
_Static_assert(FW_SCAN_PERIOD_US >= 1u && FW_SCAN_PERIOD_US <= 0xFFFFu,
               "the scan period field of a sample packet is 16 bits of microseconds");
_Static_assert(FW_STATUS_PERIOD_SCANS >= 1u, "FW_STATUS_PERIOD_SCANS must be at least 1");
_Static_assert(FW_DAC_MID_CODE <= 0xFFu, "the trim DACs are 8 bits");
_Static_assert(FW_PACKET_BYTES(FW_SAMPLE_PAYLOAD_BYTES(FW_SCANS_PER_PACKET)) <= FW_TX_QUEUE_BYTES &&
                   FW_PACKET_BYTES(FW_STATUS_PAYLOAD_BYTES) <= FW_TX_QUEUE_BYTES,
               "the transmit queue must hold at least one packet of each type");

/* ---- Scan ring: the ISR is the only writer of head, the main loop the only writer of tail. ----
 * Counters run free, so head - tail is the fill level across wrap. volatile because the ISR interrupts
 * the main loop: each slot is written before head moves, and read before tail moves. */
static volatile fw_scan_t scan_ring[FW_SCAN_RING];
static volatile uint32_t scan_ring_head;
static volatile uint32_t scan_ring_tail;
static volatile uint32_t adc_overruns; /* written by the ISR only; a 32-bit read is atomic */

/* ---- Main-loop state. ---- */
static fw_scan_t pending_scans[FW_SCANS_PER_PACKET]; /* scans of the sample packet being filled */
static size_t pending_scan_count;
static uint64_t previous_scan_t_ns;
static uint32_t scans_since_status;
static uint16_t last_temperature_code;
static uint16_t next_sequence; /* shared by all packet types, wraps 65535 -> 0 */
static uint32_t scans_accepted;
static uint32_t packets_built;
static uint32_t packets_sent;
static uint32_t tx_overflows;
static uint32_t tx_bytes_written;
static fw_byte_queue_t tx_queue;
static uint8_t packet_buffer[FW_PACKET_MAX_BYTES];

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
    next_sequence = 0;
    scans_accepted = 0;
    packets_built = 0;
    packets_sent = 0;
    tx_overflows = 0;
    tx_bytes_written = 0;
    fw_byte_queue_reset(&tx_queue);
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
static void enqueue_packet(int packet_bytes)
{
    FW_ASSERT(packet_bytes > 0);
    if (packet_bytes <= 0) {
        return;
    }
    next_sequence = (uint16_t)(next_sequence + 1u);
    packets_built++;
    if (fw_byte_queue_push_all(&tx_queue, packet_buffer, (size_t)packet_bytes)) {
        packets_sent++;
    } else {
        tx_overflows++;
    }
}

static void flush_sample_packet(void)
{
    if (pending_scan_count == 0u) {
        return;
    }
    enqueue_packet(fw_packet_build_samples(packet_buffer, sizeof packet_buffer, next_sequence,
                                           (uint16_t)FW_SCAN_PERIOD_US, pending_scans,
                                           pending_scan_count));
    pending_scan_count = 0;
}

static void emit_status_packet(void)
{
    fw_status_report_t status = {
        .packets_sent = packets_sent,
        .tx_overflows = tx_overflows,
        .adc_overruns = adc_overruns,
        .fault_flags = 0,
        .last_temperature_code = last_temperature_code,
        .version_major = (uint8_t)FW_VERSION_MAJOR,
        .version_minor = (uint8_t)FW_VERSION_MINOR,
    };
    uint32_t now_us = (uint32_t)(hal_time_ns() / 1000u);
    enqueue_packet(fw_packet_build_status(packet_buffer, sizeof packet_buffer, next_sequence, now_us,
                                          &status));
}

/* The receiver dates scan i of a packet as device_time + i * scan_period. A scan more than half a
 * period off that grid (scans lost to a full ring, a missed trigger) must start a new packet. */
static bool follows_on_period_grid(uint64_t t_ns)
{
    const uint64_t period_ns = (uint64_t)FW_SCAN_PERIOD_US * 1000u;
    uint64_t step_ns = t_ns - previous_scan_t_ns;
    return step_ns >= period_ns / 2u && step_ns <= period_ns + period_ns / 2u;
}

static void accept_scan(const fw_scan_t *scan)
{
    if (pending_scan_count > 0u && !follows_on_period_grid(scan->t_ns)) {
        flush_sample_packet();
    }
    pending_scans[pending_scan_count++] = *scan;
    previous_scan_t_ns = scan->t_ns;
    last_temperature_code = scan->codes[FW_CHANNEL_TEMPERATURE];
    scans_accepted++;
    if (pending_scan_count == FW_SCANS_PER_PACKET) {
        flush_sample_packet();
    }
    if (++scans_since_status == FW_STATUS_PERIOD_SCANS) {
        scans_since_status = 0;
        emit_status_packet();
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

int fw_main(void)
{
    hal_status_t status = hal_init();
    reset_state();
    if (status != HAL_OK) {
        return error_from_hal(status);
    }
    for (uint8_t channel = 0; channel < HAL_DAC_CHANNELS; ++channel) {
        status = hal_dac_write(channel, (uint8_t)FW_DAC_MID_CODE);
        if (status != HAL_OK) {
            return error_from_hal(status);
        }
    }
    status = hal_adc_start_scan(FW_SCAN_PERIOD_US, on_scan_complete);
    if (status != HAL_OK) {
        return error_from_hal(status);
    }
    while ((status = hal_wait_for_event()) == HAL_OK) {
        drain_scans();
        pump_tx();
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
