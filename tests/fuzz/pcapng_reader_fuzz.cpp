// Fuzz target: the pcapng reader (hil/radio/pcapng_reader.hpp) on arbitrary files. Besides the
// sanitizers, it checks what the header promises: the reader either refuses the file at its start or
// reads blocks until the end or the first damage; frame numbers count up from 1; every packet belongs to
// a described interface and carries no more bytes than the file had.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string>

#include "fuzz_support.hpp"
#include "hil/radio/pcapng_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    hil::harness::PcapngReader reader(in);
    std::uint64_t frame = 0, bytes = 0;
    while (auto packet = reader.next()) {
      HIL_FUZZ_CHECK(packet->frame == ++frame, "frame numbers do not count up from 1");
      HIL_FUZZ_CHECK(packet->interface_id < reader.interfaces().size(), "a packet of an undescribed interface");
      bytes += packet->data.size();
      HIL_FUZZ_CHECK(bytes <= size, "more packet bytes than the file holds");
      HIL_FUZZ_CHECK(packet->file_offset < size, "a block beyond the end of the file");
    }
    HIL_FUZZ_CHECK(!reader.next(), "the reader went on after its end");
  } catch (const std::invalid_argument&) {
    // Not a capture: refused at its start, as promised.
  }
  return 0;
}
