// Whole-file reads and writes for the harness's outputs. Private to the harness's sources.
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

inline void write_file(const std::filesystem::path& file, const std::string& bytes) {
  std::ofstream out(file, std::ios::binary);
  out << bytes;
  if (!out) throw std::runtime_error("cannot write " + file.string());
}

// Written beside, then renamed: a reader never sees half a file under its name.
inline void write_file_atomically(const std::filesystem::path& file, const std::string& bytes) {
  const auto partial = std::filesystem::path(file.string() + ".partial");
  write_file(partial, bytes);
  std::filesystem::rename(partial, file);
}

}  // namespace hil::harness
