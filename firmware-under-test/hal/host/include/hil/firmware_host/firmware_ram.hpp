// The firmware's RAM as the running executable lays it out: every object of the firmware's C sources
// (`fw_*.c`) in .data or .bss, found in the executable's own ELF symbol table. The memory faults flip
// bits in it, and a brown-out restores it to its power-on contents (docs/fault-injection.md).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace hil::firmware_host {

// One firmware object in RAM.
struct FirmwareObject {
  std::string file;               // its source file, "fw_main.c"
  std::string name;               // "scan_ring"
  std::uint8_t* address = nullptr;  // where it lives in this process
  std::size_t size_bytes = 0;
  bool in_bss = false;            // .bss (zero at power-on) or .data
  std::vector<std::uint8_t> power_on_bytes;  // what the startup code puts there (.data from the file)
};

// A byte of a memory fault's target.
struct RamLocation {
  const FirmwareObject* object = nullptr;
  std::size_t offset = 0;  // within the object
};

class FirmwareRam {
 public:
  // Reads the running executable's symbol table (/proc/self/exe). Throws std::runtime_error naming
  // what is missing (no symbol table, not ELF64, no firmware object).
  static FirmwareRam of_this_process();
  // The same, read once per process (the objects do not move); throws as of_this_process, and tries
  // again at the next call after a failure.
  static const FirmwareRam& this_process();

  // Objects in a fixed order (source file, then name): a region's byte offsets mean the same object
  // and byte in every executable that links the firmware, whatever the linker's placement.
  const std::vector<FirmwareObject>& objects() const { return objects_; }

  // The objects a target names: a symbol ("scan_ring", or "fw_main.c:scan_ring" where a name occurs
  // in two files), or a region ("firmware.data", "firmware.bss", "firmware.ram" = both). Empty with
  // *error set when the target names nothing (or is ambiguous).
  std::vector<const FirmwareObject*> resolve(const std::string& target, std::string* error) const;

  // Writes every object's power-on contents back (.data from the file, .bss zero), as the C startup
  // code does after a power loss.
  void restore_power_on() const;

 private:
  std::vector<FirmwareObject> objects_;
};

// Total bytes of a target's objects, and the location of byte `offset` of their concatenation.
std::size_t target_bytes(const std::vector<const FirmwareObject*>& target);
RamLocation locate(const std::vector<const FirmwareObject*>& target, std::size_t offset);

}  // namespace hil::firmware_host
