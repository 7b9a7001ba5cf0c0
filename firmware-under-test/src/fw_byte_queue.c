#include "fw_byte_queue.h"

#include <string.h>

void fw_byte_queue_reset(fw_byte_queue_t *queue)
{
    queue->read_index = 0;
    queue->count = 0;
}

size_t fw_byte_queue_count(const fw_byte_queue_t *queue)
{
    return queue->count;
}

size_t fw_byte_queue_free(const fw_byte_queue_t *queue)
{
    return FW_TX_QUEUE_BYTES - queue->count;
}

bool fw_byte_queue_push_all(fw_byte_queue_t *queue, const uint8_t *data, size_t len)
{
    if (len > fw_byte_queue_free(queue)) {
        return false;
    }
    size_t write_index = (queue->read_index + queue->count) % FW_TX_QUEUE_BYTES;
    size_t until_end = FW_TX_QUEUE_BYTES - write_index;
    size_t first = len < until_end ? len : until_end;
    memcpy(&queue->bytes[write_index], data, first);
    memcpy(&queue->bytes[0], data + first, len - first);
    queue->count += len;
    return true;
}

const uint8_t *fw_byte_queue_peek(const fw_byte_queue_t *queue, size_t *len)
{
    size_t until_end = FW_TX_QUEUE_BYTES - queue->read_index;
    *len = queue->count < until_end ? queue->count : until_end;
    return &queue->bytes[queue->read_index];
}

void fw_byte_queue_drop(fw_byte_queue_t *queue, size_t len)
{
    if (len > queue->count) {
        len = queue->count; /* callers never ask for more; clamp rather than corrupt the ring */
    }
    queue->read_index = (queue->read_index + len) % FW_TX_QUEUE_BYTES;
    queue->count -= len;
}
