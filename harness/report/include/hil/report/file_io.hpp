// Whole-file reads and writes for the harness's outputs. Every write and close is checked: the first failure
// throws std::runtime_error naming the file.
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace hil::harness {

// The file's bytes; throws std::runtime_error naming the file when it cannot be read.
inline std::string read_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + file.string());
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Writes `bytes` as the whole file; throws std::runtime_error naming the file when a write or the close fails.
inline void write_file(const std::filesystem::path& file, const std::string& bytes) {
  std::ofstream out(file, std::ios::binary);
  if (!out) throw std::runtime_error("cannot write " + file.string());
  out << bytes;
  out.close();
  if (!out) throw std::runtime_error("writing " + file.string() + " failed (disk full?)");
}

// Written beside, then renamed: a reader never sees half a file under its name.
inline void write_file_atomically(const std::filesystem::path& file, const std::string& bytes) {
  const auto partial = std::filesystem::path(file.string() + ".partial");
  try {
    write_file(partial, bytes);
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(partial, ignored);
    throw;
  }
  std::filesystem::rename(partial, file);
}

}  // namespace hil::harness
