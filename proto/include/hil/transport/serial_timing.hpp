// Timing of bytes on an asynchronous serial line (UART 8N1, or a modem that frames bytes the same way):
// 10 bits per byte. Shared by the firmware's host UART and the device's modem so both see the same times.
#pragma once

#include <cstdint>

namespace hil::transport {

// End time of byte `index` of a back-to-back run that starts at start_ns, rounded up to the next ns so
// that the byte is complete at that time. Exact integer arithmetic (128-bit product): long runs do not drift.
inline int64_t serial_byte_end_ns(int64_t start_ns, uint64_t index, uint32_t bits_per_s) {
  const unsigned __int128 bit_ns = static_cast<unsigned __int128>(index + 1) * 10'000'000'000ull;
  const unsigned __int128 ns = (bit_ns + bits_per_s - 1) / bits_per_s;
  return start_ns + static_cast<int64_t>(ns);
}

// Bytes of such a run completely sent by t_ns.
inline uint64_t serial_bytes_done(int64_t start_ns, int64_t t_ns, uint32_t bits_per_s) {
  if (t_ns <= start_ns) return 0;
  return static_cast<uint64_t>(static_cast<unsigned __int128>(t_ns - start_ns) * bits_per_s / 10'000'000'000ull);
}

}  // namespace hil::transport
