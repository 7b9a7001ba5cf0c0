#include "fw_pack12.h"

void fw_pack12_put(uint8_t *packed, size_t index, uint16_t code)
{
    size_t pair = 3u * (index / 2u);
    if ((index & 1u) == 0u) {
        packed[pair] = (uint8_t)(code & 0xFFu);
        packed[pair + 1u] = (uint8_t)((code >> 8) & 0x0Fu);
    } else {
        packed[pair + 1u] = (uint8_t)((packed[pair + 1u] & 0x0Fu) | ((code & 0x0Fu) << 4));
        packed[pair + 2u] = (uint8_t)((code >> 4) & 0xFFu);
    }
}

uint16_t fw_pack12_get(const uint8_t *packed, size_t index)
{
    size_t pair = 3u * (index / 2u);
    if ((index & 1u) == 0u) {
        return (uint16_t)(packed[pair] | ((packed[pair + 1u] & 0x0Fu) << 8));
    }
    return (uint16_t)((packed[pair + 1u] >> 4) | (packed[pair + 2u] << 4));
}

size_t fw_pack12(const uint16_t *codes, size_t code_count, uint8_t *packed)
{
    for (size_t i = 0; i < code_count; ++i) {
        fw_pack12_put(packed, i, codes[i]);
    }
    return FW_PACK12_BYTES(code_count);
}

size_t fw_unpack12(const uint8_t *packed, size_t code_count, uint16_t *codes)
{
    for (size_t i = 0; i < code_count; ++i) {
        codes[i] = fw_pack12_get(packed, i);
    }
    return FW_PACK12_BYTES(code_count);
}
