// read_csv_stream and read_run_streams: every cell read as strtod reads it (the same bits, the same cells
// accepted), errors naming the file and line, and the files a reader leaves out left unread.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>

#include "../run_helpers.hpp"
#include "hil/run/run_streams.hpp"

namespace {

using hil::harness::Stream;

std::filesystem::path fresh_dir(const std::string& name) {
  const auto dir = hil::test::scratch("run-streams-" + name);
  std::filesystem::create_directories(dir);
  return dir;
}

// Reading `file` fails with a message that contains `expected` (the file and the line).
void expect_read_error(const std::filesystem::path& file, const std::string& expected) {
  Stream s;
  try {
    hil::harness::read_csv_stream(file, s);
    FAIL() << file << " was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
  }
}

void write(const std::filesystem::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary);
  out << text;
  ASSERT_TRUE(out.good()) << file;
}

uint64_t bits_of(double x) {
  uint64_t b = 0;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

TEST(RunStreams, EveryCellIsTheBitsStrtodGives) {
  const std::vector<std::string> cells = {
      "0",  "-0", "1", "0.1", "3.141592653589793", "-2.718281828459045e-300", "4.9406564584124654e-324",
      "1.7976931348623157e308", "123456789012345678901234567890", "0.30000000000000004", "1e-5", "2.5E+3",
      "+1.5", " 2", "0x1p-3", "inf", "-inf", "9007199254740993"};
  std::string text = "t_s";
  for (size_t i = 1; i < cells.size(); ++i) text += ",c" + std::to_string(i);
  text += "\n";
  for (size_t i = 0; i < cells.size(); ++i) text += (i ? "," : "") + cells[i];
  text += "\n";
  const auto dir = fresh_dir("cells");
  write(dir / "cells.csv", text);
  Stream s;
  hil::harness::read_csv_stream(dir / "cells.csv", s);
  ASSERT_EQ(s.records.size(), 1u);
  ASSERT_EQ(s.records[0].values.size(), cells.size() - 1);
  EXPECT_EQ(bits_of(s.records[0].t_s), bits_of(std::strtod(cells[0].c_str(), nullptr)));
  for (size_t i = 1; i < cells.size(); ++i) {
    EXPECT_EQ(bits_of(s.records[0].values[i - 1]), bits_of(std::strtod(cells[i].c_str(), nullptr))) << cells[i];
  }
}

TEST(RunStreams, EmptyCellsAreMissingAndATrailingCommaOpensNoCell) {
  const auto dir = fresh_dir("empty");
  write(dir / "a.csv", "t_s,x,y\n0.5,,2\n1.0,3,4\n");
  Stream s;
  hil::harness::read_csv_stream(dir / "a.csv", s);
  ASSERT_EQ(s.fields, (std::vector<std::string>{"x", "y"}));
  ASSERT_EQ(s.records.size(), 2u);
  EXPECT_TRUE(std::isnan(s.records[0].values[0]));
  EXPECT_EQ(s.records[0].values[1], 2.0);
  // "1.0,3," is two cells, as a split at each comma of "1.0,3" would give: one column short.
  write(dir / "b.csv", "t_s,x,y\n1.0,3,\n");
  expect_read_error(dir / "b.csv", "b.csv:2: 2 columns, the header has 3");
}

TEST(RunStreams, AMalformedCellNamesTheFileAndTheLine) {
  const auto dir = fresh_dir("malformed");
  write(dir / "m.csv", "t_s,x\n0,1\n0.1,1.5x\n");
  expect_read_error(dir / "m.csv", "m.csv:3: not a number: '1.5x'");
  write(dir / "crlf.csv", "t_s,x\r\n0,1\r\n");
  Stream crlf;
  EXPECT_THROW(hil::harness::read_csv_stream(dir / "crlf.csv", crlf), std::runtime_error);
  write(dir / "empty.csv", "\n0,1\n");
  Stream no_header;
  EXPECT_THROW(hil::harness::read_csv_stream(dir / "empty.csv", no_header), std::runtime_error);
}

TEST(RunStreams, FilesLeftOutAreNotRead) {
  const auto dir = fresh_dir("selected");
  write(dir / "truth.csv", "t_s,x\n0,1\nnot a number\n");  // would throw if it were read
  write(dir / "pose.csv", "t_s,roll_deg\n0,1\n0.005,2\n");
  const auto streams = hil::harness::read_run_streams(dir, {.radio = true, .truth = false, .pose = true});
  ASSERT_EQ(streams.size(), 6u);
  for (const Stream& s : streams) {
    if (s.name == "pose") {
      EXPECT_EQ(s.records.size(), 2u);
    } else {
      EXPECT_TRUE(s.records.empty()) << s.name;
    }
  }
  EXPECT_THROW(hil::harness::read_run_streams(dir), std::runtime_error);
}

}  // namespace
