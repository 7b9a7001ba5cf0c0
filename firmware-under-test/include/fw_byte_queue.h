/*
 * The transmit queue: a byte ring of FW_TX_QUEUE_BYTES that takes a packet whole or not at all, so
 * the UART never carries a partial packet. Used by the main loop only (no interrupt touches it).
 */
#ifndef FW_BYTE_QUEUE_H
#define FW_BYTE_QUEUE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "fw_config.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    uint8_t bytes[FW_TX_QUEUE_BYTES];
    size_t read_index; /* oldest queued byte */
    size_t count;      /* queued bytes */
} fw_byte_queue_t;

void fw_byte_queue_reset(fw_byte_queue_t *queue);
size_t fw_byte_queue_count(const fw_byte_queue_t *queue);
size_t fw_byte_queue_free(const fw_byte_queue_t *queue);

/* Appends all len bytes and returns true, or appends nothing and returns false if they do not fit. */
bool fw_byte_queue_push_all(fw_byte_queue_t *queue, const uint8_t *data, size_t len);

/* The oldest queued bytes that are contiguous in memory; *len is set to their number (0 if empty). */
const uint8_t *fw_byte_queue_peek(const fw_byte_queue_t *queue, size_t *len);

/* Removes the len oldest bytes (len <= count). */
void fw_byte_queue_drop(fw_byte_queue_t *queue, size_t len);

#ifdef __cplusplus
}
#endif

#endif /* FW_BYTE_QUEUE_H */
