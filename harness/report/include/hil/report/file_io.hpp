// Whole-file reads and writes for the harness's outputs. Every write and close is checked: the first failure
// throws std::runtime_error naming the file.
#pragma once

#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <string>

namespace hil::harness {

// The file's bytes; throws std::runtime_error naming the file when it cannot be read.
// A regular file is read into a string of its size at once (a stream's copy would grow it by doubling).
inline std::string read_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + file.string());
  std::error_code ec;
  const auto size = std::filesystem::is_regular_file(file, ec) ? std::filesystem::file_size(file, ec) : 0;
  if (!ec && size > 0) {
    std::string bytes(static_cast<size_t>(size), '\0');
    in.read(bytes.data(), static_cast<std::streamsize>(size));
    if (in.gcount() == static_cast<std::streamsize>(size) && in.peek() == std::char_traits<char>::eof()) return bytes;
    in.clear();
    in.seekg(0);  // it changed while read: the whole of what it holds now
  }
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

// Writes `bytes` as `file`: staged beside it (name.partial.ext), fdatasync'd, renamed, and the folder
// synced, so that neither a reader nor a crash ever finds half a file under its name; throws
// std::runtime_error naming `file` at the first failed step, leaving no staging file.
void write_file_atomically(const std::filesystem::path& file, const std::string& bytes);

// Runs `write` on a staging path beside `file`, then syncs and renames it to `file`, as above: for a file
// another tool writes (rsvg-convert) or a writer of its own (CsvWriter).
void write_staged(const std::filesystem::path& file, const std::function<void(const std::filesystem::path&)>& write);
// The staging name write_staged gives `file` (NAME.partial.EXT beside it).
std::filesystem::path staging_name(const std::filesystem::path& file);

// Removes what a killed writer left staged in `dir` (the names write_staged uses).
void remove_staging_files(const std::filesystem::path& dir);

}  // namespace hil::harness
