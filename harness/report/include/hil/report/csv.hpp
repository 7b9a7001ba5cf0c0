// The one CSV writer of the harness: a header row with units, numbers in their shortest round-trip form
// (std::to_chars), an empty field for a value that does not exist (NaN, ±inf), flushed as it goes so that an
// interrupted run leaves whole rows behind. Every write is checked: the first failure throws, naming the file.
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace hil::harness {

class CsvWriter {
 public:
  CsvWriter() = default;
  // Creates `file` with the header row; throws std::runtime_error naming the file when it cannot.
  CsvWriter(const std::filesystem::path& file, const std::vector<std::string>& columns)
      : file_(file), out_(file, std::ios::binary) {
    if (!out_) throw std::runtime_error("cannot write " + file.string());
    for (size_t i = 0; i < columns.size(); ++i) {
      if (i) buffer_.push_back(',');
      buffer_ += columns[i];
    }
    buffer_.push_back('\n');
  }
  // Closes without throwing: call close() first to learn of a failed write.
  ~CsvWriter() {
    try {
      close();
    } catch (...) {
    }
  }
  CsvWriter(CsvWriter&&) = default;
  CsvWriter& operator=(CsvWriter&&) = default;

  bool is_open() const { return out_.is_open(); }
  const std::filesystem::path& file() const { return file_; }

  CsvWriter& add(double value) {
    separator();
    if (!std::isfinite(value)) return *this;
    char text[32];
    const auto result = std::to_chars(text, text + sizeof text, value);
    buffer_.append(text, result.ptr);
    return *this;
  }
  CsvWriter& add(int64_t value) {
    separator();
    char text[24];
    const auto result = std::to_chars(text, text + sizeof text, value);
    buffer_.append(text, result.ptr);
    return *this;
  }
  // Text as it is: callers pass names and states, never commas or quotes.
  CsvWriter& add(const std::string& text) {
    separator();
    buffer_ += text;
    return *this;
  }
  void end_row() {
    buffer_.push_back('\n');
    first_in_row_ = true;
    if (buffer_.size() > (1u << 16)) flush();
  }
  // Writes the buffered rows; throws std::runtime_error naming the file when the write fails.
  void flush() {
    if (!out_.is_open()) return;
    out_.write(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
    out_.flush();
    buffer_.clear();
    if (!out_) fail();
  }
  // Flushes and closes; throws std::runtime_error naming the file when either fails.
  void close() {
    if (!out_.is_open()) return;
    flush();
    out_.close();
    if (!out_) fail();
  }

 private:
  [[noreturn]] void fail() {
    out_.close();
    throw std::runtime_error("writing " + file_.string() + " failed (disk full?)");
  }
  void separator() {
    if (!first_in_row_) buffer_.push_back(',');
    first_in_row_ = false;
  }
  std::filesystem::path file_;
  std::ofstream out_;
  std::string buffer_;
  bool first_in_row_ = true;
};

}  // namespace hil::harness
