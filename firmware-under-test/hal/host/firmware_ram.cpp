#include "hil/firmware_host/firmware_ram.hpp"

#include <elf.h>
#include <link.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <map>
#include <stdexcept>

namespace hil::firmware_host {

namespace {

constexpr const char* kSelf = "/proc/self/exe";

class ElfFile {
 public:
  ElfFile() : in_(kSelf, std::ios::binary) {
    if (!in_) throw std::runtime_error(std::string("cannot open ") + kSelf);
  }
  template <typename T>
  T read_at(std::uint64_t offset) {
    T value{};
    read_bytes(offset, &value, sizeof value);
    return value;
  }
  void read_bytes(std::uint64_t offset, void* to, std::size_t bytes) {
    in_.seekg(static_cast<std::streamoff>(offset));
    in_.read(static_cast<char*>(to), static_cast<std::streamsize>(bytes));
    if (!in_) throw std::runtime_error(std::string(kSelf) + ": truncated at offset " + std::to_string(offset));
  }
  std::string read_string(std::uint64_t offset, std::size_t max_bytes) {
    std::string s(max_bytes, '\0');
    in_.clear();
    in_.seekg(static_cast<std::streamoff>(offset));
    in_.read(s.data(), static_cast<std::streamsize>(max_bytes));
    in_.clear();
    s.resize(std::strlen(s.c_str()));
    return s;
  }

 private:
  std::ifstream in_;
};

// The load bias of the main program (PIE: symbol values are relative to it; 0 otherwise).
std::uintptr_t main_program_bias() {
  std::uintptr_t bias = 0;
  dl_iterate_phdr(
      [](dl_phdr_info* info, std::size_t, void* data) {
        *static_cast<std::uintptr_t*>(data) = info->dlpi_addr;
        return 1;  // the first entry is the main program
      },
      &bias);
  return bias;
}

bool is_firmware_source(const std::string& path) {
  const std::string base = path.substr(path.find_last_of('/') + 1);
  return base.size() > 5 && base.rfind("fw_", 0) == 0 && base.compare(base.size() - 2, 2, ".c") == 0;
}

}  // namespace

FirmwareRam FirmwareRam::of_this_process() {
  ElfFile elf;
  const auto header = elf.read_at<Elf64_Ehdr>(0);
  if (std::memcmp(header.e_ident, ELFMAG, SELFMAG) != 0 || header.e_ident[EI_CLASS] != ELFCLASS64) {
    throw std::runtime_error(std::string(kSelf) + " is not an ELF64 executable");
  }
  std::vector<Elf64_Shdr> sections(header.e_shnum);
  for (std::size_t i = 0; i < sections.size(); ++i) {
    sections[i] = elf.read_at<Elf64_Shdr>(header.e_shoff + i * header.e_shentsize);
  }
  const Elf64_Shdr& section_names = sections.at(header.e_shstrndx);
  auto section_name = [&](const Elf64_Shdr& s) { return elf.read_string(section_names.sh_offset + s.sh_name, 64); };
  const auto symtab = std::find_if(sections.begin(), sections.end(), [](const Elf64_Shdr& s) { return s.sh_type == SHT_SYMTAB; });
  if (symtab == sections.end()) throw std::runtime_error(std::string(kSelf) + " has no symbol table (stripped)");
  const Elf64_Shdr& strtab = sections.at(symtab->sh_link);

  // Writable sections that hold RAM at run time: .data-like (file bytes) or .bss-like (zero). Not TLS,
  // and not .data.rel.ro, which the loader makes read-only after relocation.
  std::map<std::size_t, bool> ram_sections;  // index -> in_bss
  for (std::size_t i = 0; i < sections.size(); ++i) {
    const Elf64_Shdr& s = sections[i];
    if ((s.sh_flags & (SHF_ALLOC | SHF_WRITE)) != (SHF_ALLOC | SHF_WRITE) || (s.sh_flags & SHF_TLS) != 0) continue;
    if (s.sh_type == SHT_NOBITS) {
      ram_sections[i] = true;
    } else if (s.sh_type == SHT_PROGBITS && section_name(s).rfind(".data.rel.ro", 0) != 0) {
      ram_sections[i] = false;
    }
  }

  // The symbol and string tables in one read each: a large executable has 10^5 symbols.
  std::vector<Elf64_Sym> symbols(symtab->sh_size / sizeof(Elf64_Sym));
  elf.read_bytes(symtab->sh_offset, symbols.data(), symbols.size() * sizeof(Elf64_Sym));
  std::vector<char> strings(strtab.sh_size + 1, '\0');
  elf.read_bytes(strtab.sh_offset, strings.data(), strtab.sh_size);
  auto name_of = [&strings](const Elf64_Sym& sym) {
    return sym.st_name < strings.size() ? std::string(strings.data() + sym.st_name) : std::string();
  };

  const std::uintptr_t bias = main_program_bias();
  FirmwareRam ram;
  std::string file;  // local symbols follow the STT_FILE entry of their source file
  for (std::size_t i = 1; i < symbols.size(); ++i) {
    const Elf64_Sym& sym = symbols[i];
    const unsigned type = ELF64_ST_TYPE(sym.st_info);
    if (type == STT_FILE) {
      file = name_of(sym);
      continue;
    }
    if (ELF64_ST_BIND(sym.st_info) != STB_LOCAL) file.clear();  // globals belong to no file entry
    if (type != STT_OBJECT || sym.st_size == 0 || file.empty() || !is_firmware_source(file)) continue;
    const auto section = ram_sections.find(sym.st_shndx);
    if (section == ram_sections.end()) continue;  // a constant
    FirmwareObject object;
    object.file = file.substr(file.find_last_of('/') + 1);
    object.name = name_of(sym);
    object.address = reinterpret_cast<std::uint8_t*>(bias + sym.st_value);
    object.size_bytes = sym.st_size;
    object.in_bss = section->second;
    object.power_on_bytes.assign(object.size_bytes, 0);
    if (!object.in_bss) {
      const Elf64_Shdr& s = sections[sym.st_shndx];
      elf.read_bytes(s.sh_offset + (sym.st_value - s.sh_addr), object.power_on_bytes.data(), object.size_bytes);
    }
    ram.objects_.push_back(std::move(object));
  }
  if (ram.objects_.empty()) {
    throw std::runtime_error(std::string(kSelf) + ": no object of the firmware's fw_*.c sources in its symbol table");
  }
  std::sort(ram.objects_.begin(), ram.objects_.end(), [](const FirmwareObject& a, const FirmwareObject& b) {
    return a.file != b.file ? a.file < b.file : a.name < b.name;
  });
  return ram;
}

const FirmwareRam& FirmwareRam::this_process() {
  static const FirmwareRam ram = of_this_process();
  return ram;
}

std::vector<const FirmwareObject*> FirmwareRam::resolve(const std::string& target, std::string* error) const {
  std::vector<const FirmwareObject*> found;
  if (target == "firmware.data" || target == "firmware.bss" || target == "firmware.ram") {
    for (const auto& o : objects_) {
      if (target == "firmware.ram" || o.in_bss == (target == "firmware.bss")) found.push_back(&o);
    }
    if (found.empty()) *error = "region '" + target + "' holds no firmware object in this build";
    return found;
  }
  const auto colon = target.find(':');
  const std::string file = colon == std::string::npos ? "" : target.substr(0, colon);
  const std::string name = colon == std::string::npos ? target : target.substr(colon + 1);
  std::string files;
  for (const auto& o : objects_) {
    if (o.name == name && (file.empty() || o.file == file)) {
      found.push_back(&o);
      files += (files.empty() ? "" : ", ") + o.file;
    }
  }
  if (found.empty()) {
    *error = "no firmware object '" + target + "' in RAM (a static of the fw_*.c sources, or firmware.data, "
             "firmware.bss, firmware.ram)";
  } else if (found.size() > 1) {
    *error = "'" + target + "' is in several files (" + files + "): name it as FILE:SYMBOL";
    found.clear();
  }
  return found;
}

void FirmwareRam::restore_power_on() const {
  for (const auto& o : objects_) std::memcpy(o.address, o.power_on_bytes.data(), o.size_bytes);
}

std::size_t target_bytes(const std::vector<const FirmwareObject*>& target) {
  std::size_t bytes = 0;
  for (const auto* o : target) bytes += o->size_bytes;
  return bytes;
}

RamLocation locate(const std::vector<const FirmwareObject*>& target, std::size_t offset) {
  for (const auto* o : target) {
    if (offset < o->size_bytes) return {o, offset};
    offset -= o->size_bytes;
  }
  return {};
}

}  // namespace hil::firmware_host
