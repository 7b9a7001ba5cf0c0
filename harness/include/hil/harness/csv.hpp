// A small buffered CSV writer: header row with units, numbers formatted with std::to_chars (shortest
// round-trip form), flushed as it goes so that an interrupted run leaves whole rows behind.
#pragma once

#include <charconv>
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
  CsvWriter(const std::filesystem::path& file, const std::vector<std::string>& columns) : out_(file, std::ios::binary) {
    if (!out_) throw std::runtime_error("cannot write " + file.string());
    for (size_t i = 0; i < columns.size(); ++i) {
      if (i) buffer_.push_back(',');
      buffer_ += columns[i];
    }
    buffer_.push_back('\n');
  }
  ~CsvWriter() { close(); }
  CsvWriter(CsvWriter&&) = default;
  CsvWriter& operator=(CsvWriter&&) = default;

  bool is_open() const { return out_.is_open(); }

  CsvWriter& add(double value) {
    separator();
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
  void flush() {
    if (!out_.is_open()) return;
    out_.write(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
    out_.flush();
    buffer_.clear();
  }
  void close() {
    if (!out_.is_open()) return;
    flush();
    out_.close();
  }

 private:
  void separator() {
    if (!first_in_row_) buffer_.push_back(',');
    first_in_row_ = false;
  }
  std::ofstream out_;
  std::string buffer_;
  bool first_in_row_ = true;
};

}  // namespace hil::harness
