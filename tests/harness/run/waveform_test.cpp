// `hil run --trace FILE.fst --trace-window T1:T2` as a user runs it: the FST file read back with fst2vcd
// (gtkwave), each conversion's SAR bit sequence rebuilt from the trial code and the comparator and held
// against the code the ADC produced (the VCD's result_code and the radio's samples.csv), the bits of a
// traced run against an untraced one, and the options' bad input (exit 2, nothing written).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "../run_helpers.hpp"

namespace {

using hil::test::hil;
using hil::test::read_file;
using hil::test::scratch;
using hil::test::summary;

constexpr const char* kScenario = "scenarios/rotation_60deg_1hz.yaml --duration 0.5";
constexpr const char* kWindow = "0.2:0.26";

// A VCD as fst2vcd writes it, replayed one time step at a time.
struct Vcd {
  std::map<std::string, std::string> name_of_id;   // identifier code -> signal name (scope sar_adc_waveform)
  std::set<std::string> signals;                   // the names in scope sar_adc_waveform
  std::string timescale;
  std::vector<std::pair<int64_t, std::map<std::string, std::string>>> steps;  // time, name -> value text
};

Vcd parse_vcd(const std::string& text) {
  Vcd vcd;
  std::istringstream in(text);
  std::vector<std::string> scope;
  std::string word;
  bool header = true;
  std::map<std::string, std::string> changes;
  int64_t t = -1;
  auto flush = [&] {
    if (t >= 0) vcd.steps.emplace_back(t, changes);
    changes.clear();
  };
  while (in >> word) {
    if (header) {
      if (word == "$scope") {
        std::string kind, name;
        in >> kind >> name;
        scope.push_back(name);
      } else if (word == "$upscope") {
        scope.pop_back();
      } else if (word == "$timescale") {
        for (std::string w; in >> w && w != "$end";) vcd.timescale += w;
        continue;
      } else if (word == "$var") {
        std::string type, bits, id, name;
        in >> type >> bits >> id >> name;
        if (!scope.empty() && scope.back() == "sar_adc_waveform") {
          vcd.name_of_id[id] = name;
          vcd.signals.insert(name);
        }
      } else if (word == "$enddefinitions") {
        header = false;
      }
      if (word != "$end" && word.front() == '$' && word != "$scope" && word != "$var" && word != "$upscope") {
        for (std::string w; word != "$enddefinitions" && in >> w && w != "$end";) {
        }
      }
      continue;
    }
    if (word.front() == '#') {
      flush();
      t = std::stoll(word.substr(1));
    } else if (word.front() == 'b' || word.front() == 'r') {
      std::string id;
      in >> id;
      const auto it = vcd.name_of_id.find(id);
      if (it != vcd.name_of_id.end()) changes[it->second] = word.substr(1);
    } else if (word.front() == '0' || word.front() == '1' || word.front() == 'x' || word.front() == 'z') {
      const auto it = vcd.name_of_id.find(word.substr(1));
      if (it != vcd.name_of_id.end()) changes[it->second] = word.substr(0, 1);
    }
    // $dumpvars / $end markers around the first values carry no value themselves.
  }
  flush();
  return vcd;
}

uint32_t bits_of(const std::string& text) { return static_cast<uint32_t>(std::stoul(text, nullptr, 2)); }

// One conversion as the waveform shows it.
struct Conversion {
  int64_t t_ns = 0;         // the edge that produced result_valid
  unsigned channel = 0;
  uint32_t rebuilt = 0;     // from the comparator's answers to each trial bit
  uint32_t result_code = 0; // what the RTL reported
  int bits_seen = 0;
  double held_v = 0.0;
  double filter_v = 0.0;    // the converted input's low-pass output at its last analog grid point
};

// Replays the VCD: before each rising clock edge during a conversion, the trial code's lowest set bit is
// the bit under test and the comparator says whether it stays; at the LSB's edge result_valid rises.
std::vector<Conversion> conversions(const Vcd& vcd) {
  std::map<std::string, std::string> state;
  std::vector<Conversion> done;
  Conversion current;
  bool converting = false;
  for (const auto& [t, changes] : vcd.steps) {
    const auto before = state;
    for (const auto& [name, value] : changes) state[name] = value;
    const bool rising = before.count("clk") && before.at("clk") == "0" && state["clk"] == "1";
    if (!rising) continue;
    if (before.count("busy") == 0 || before.at("busy") != "1" || before.at("sample") != "0") continue;
    const uint32_t trial = bits_of(before.at("trial"));
    const uint32_t under_test = bits_of(before.at("bit_under_test"));
    EXPECT_EQ(trial, bits_of(before.at("sar_register")) | under_test) << "trial = sar_register | bit_under_test at " << t;
    if (trial == 0) continue;
    const uint32_t bit = trial & (~trial + 1);  // lowest set bit: the one under test
    EXPECT_EQ(bit, under_test) << "at " << t << " ns";
    if (bit == 0x800) {
      current = Conversion{};
      current.channel = bits_of(before.at("mux_sel"));
      current.held_v = std::stod(before.at("held_v"));
      current.filter_v = std::stod(before.at("mux" + std::to_string(current.channel) + "_filter_v"));
      converting = true;
    }
    if (!converting) continue;  // the window opened inside this conversion
    ++current.bits_seen;
    if (before.at("comparator") == "1") current.rebuilt |= bit;
    if (bit == 1) {  // the LSB's edge: the result is out after it
      converting = false;
      EXPECT_EQ(state["result_valid"], "1") << "no result_valid after the LSB's edge at " << t << " ns";
      EXPECT_EQ(bits_of(state["result_channel"]), current.channel) << "at " << t << " ns";
      current.t_ns = t;
      current.result_code = bits_of(state["result_code"]);
      done.push_back(current);
    }
  }
  return done;
}

// samples.csv's code columns, one row of 7 codes per decoded scan.
std::vector<std::vector<uint32_t>> sample_codes(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  std::vector<int> code_columns;
  {
    std::istringstream header(line);
    int i = 0;
    for (std::string cell; std::getline(header, cell, ','); ++i) {
      if (cell.ends_with("_code")) code_columns.push_back(i);  // in profile order: mux inputs 0..6 in the paper profile
    }
  }
  EXPECT_EQ(code_columns.size(), 7u) << "samples.csv header: " << line;
  std::vector<std::vector<uint32_t>> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::istringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    std::vector<uint32_t> codes;
    for (int c : code_columns) codes.push_back(static_cast<uint32_t>(std::stoul(cells.at(static_cast<size_t>(c)))));
    rows.push_back(codes);
  }
  return rows;
}

TEST(Waveform, ConversionsRebuiltFromTheTraceEqualTheCodesTheRadioCarried) {
  const auto dir = scratch("waveform-traced");
  const auto fst = dir.string() + ".fst";
  const auto r = hil(std::string(kScenario) + " --quiet --trace " + fst + " --trace-window " + kWindow + " --out " + dir.string(), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto s = summary(dir);
  EXPECT_EQ(s["trace"]["file"], std::filesystem::absolute(fst).string());
  EXPECT_EQ(s["trace"]["written"], true);
  EXPECT_DOUBLE_EQ(s["trace"]["window_s"]["begin"].get<double>(), 0.2);
  EXPECT_DOUBLE_EQ(s["trace"]["window_s"]["end"].get<double>(), 0.26);

  const auto vcd_file = dir.string() + ".vcd";
  ASSERT_EQ(std::system(("fst2vcd -f " + fst + " -o " + vcd_file + " >/dev/null 2>&1").c_str()), 0) << "fst2vcd (gtkwave) failed";
  const Vcd vcd = parse_vcd(read_file(vcd_file));
  EXPECT_EQ(vcd.timescale, "1ns");
  EXPECT_EQ(vcd.signals.size(), s["trace"]["signal_count"].get<size_t>());
  for (const char* name : {"clk", "sample", "trial", "comparator", "result_valid", "result_code", "mux_sel", "scan_done",
                           "sar_register", "bit_under_test", "held_v", "mux0_sensor_v", "mux6_amplifier_v", "mux3_filter_v"}) {
    EXPECT_TRUE(vcd.signals.count(name)) << name << " is not in the waveform";
  }
  ASSERT_FALSE(vcd.steps.empty());
  EXPECT_GE(vcd.steps.front().first, 200'000'000);
  EXPECT_LE(vcd.steps.back().first, 260'000'000);

  const auto all = conversions(vcd);
  // 60 ms at 200 scans/s: 12 scans of 7 conversions, less the one the window may cut.
  ASSERT_GE(all.size(), 70u);
  for (const auto& c : all) {
    EXPECT_EQ(c.bits_seen, 12) << "at " << c.t_ns;
    EXPECT_EQ(c.rebuilt, c.result_code) << "conversion of mux input " << c.channel << " ending at " << c.t_ns << " ns";
  }
  // Each whole scan in the window (mux inputs 0..6 in a row) is a scan the radio carried, in order.
  const auto rows = sample_codes(dir / "samples.csv");
  size_t scans = 0, last_row = 0;
  for (size_t i = 0; i + 7 <= all.size(); ++i) {
    if (all[i].channel != 0) continue;
    std::vector<uint32_t> scan;
    for (size_t k = 0; k < 7; ++k) {
      if (all[i + k].channel == k) scan.push_back(all[i + k].rebuilt);
    }
    if (scan.size() != 7) continue;
    size_t row = last_row;
    while (row < rows.size() && rows[row] != scan) ++row;
    ASSERT_LT(row, rows.size()) << "the scan rebuilt at " << all[i].t_ns << " ns is not in samples.csv (in order)";
    if (scans > 0) EXPECT_EQ(row, last_row + 1) << "scans of the window are consecutive rows";
    last_row = row;
    ++scans;
  }
  EXPECT_GE(scans, 10u);
  // The analog side: the held voltage is the converted input's filter output (interpolated within 100 us
  // of a 14 Hz low-pass signal), and it converts to the code within the ADC's drawn errors.
  const auto& adc = s["adc_errors"];
  const double error_lsb = std::abs(adc["offset_lsb"].get<double>()) + std::abs(adc["gain_error"].get<double>()) * 4096 +
                           std::abs(adc["reference_error"].get<double>()) * 4096 + adc["max_abs_inl_lsb"].get<double>() + 1;
  const double lsb_v = 5.0 / 4096;  // the paper profile's 5 V reference
  for (const auto& c : all) {
    EXPECT_NEAR(c.held_v, c.filter_v, 0.005) << "mux input " << c.channel << " at " << c.t_ns << " ns";
    EXPECT_NEAR(c.held_v / lsb_v, c.result_code, error_lsb) << "mux input " << c.channel << " at " << c.t_ns << " ns";
  }
}

// ... and the two traces are the same bytes: the FST header's wall-clock date is replaced by a fixed text.
TEST(Waveform, ATracedRunHasTheBitsOfAnUntracedOneOnIpcAndInproc) {
  const auto plain = scratch("waveform-plain");
  ASSERT_EQ(hil(std::string(kScenario) + " --quiet --out " + plain.string(), plain).exit_code, 0);
  std::vector<std::string> traces;
  for (const std::string transport : {"ipc", "inproc"}) {
    const auto dir = scratch("waveform-bits-" + transport);
    const auto fst = dir.string() + ".fst";
    const auto r = hil(std::string(kScenario) + " --quiet --transport " + transport + " --trace " + fst + " --out " + dir.string(), dir);
    ASSERT_EQ(r.exit_code, 0) << transport << ": " << r.err;
    EXPECT_GT(std::filesystem::file_size(fst), 1000u) << transport;
    EXPECT_EQ(summary(dir)["trace"]["window_s"]["end"].get<double>(), 0.5) << "the default window is the whole run";
    for (const char* file : {"radio.bin", "samples.csv"}) {
      EXPECT_TRUE(read_file(dir / file) == read_file(plain / file)) << transport << ": " << file << " differs from the untraced run's";
    }
    traces.push_back(read_file(fst));
    EXPECT_EQ(traces.back().substr(202, 12), "virtual time") << transport << ": the header's date field";
  }
  ASSERT_EQ(traces.size(), 2u);
  EXPECT_TRUE(traces[0] == traces[1]) << "the ipc and inproc traces differ";
}

TEST(Waveform, BadTraceOptionsAreBadInputBeforeTheRun) {
  const auto dir = scratch("waveform-bad");
  std::filesystem::create_directories(dir);
  const std::string fst = (dir / "t.fst").string();
  const std::string existing = (dir / "existing.fst").string();
  std::ofstream(existing) << "an older trace";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--trace " + fst + " --trace-window 0.1-0.2", "--trace-window"},
      {"--trace " + fst + " --trace-window abc:0.2", "--trace-window"},
      {"--trace " + fst + " --trace-window 0.3:0.2", "--trace-window"},
      {"--trace " + fst + " --trace-window 0.2:0.2", "--trace-window"},
      {"--trace " + fst + " --trace-window -0.1:0.2", "--trace-window"},
      {"--trace " + fst + " --trace-window 0.4:0.9", "past the run's end"},
      {"--trace-window 0.1:0.2", "--trace-window: needs --trace"},
      {"--trace " + (dir / "no-such-folder" / "t.fst").string(), "does not exist"},
      {"--trace " + (dir / "t.vcd").string(), "*.fst"},
      {"--trace " + existing, "exists"},
      {"--trace " + (dir / "run" / "t.fst").string(), "inside the run's folder"},
  };
  for (const auto& [options, expected] : cases) {
    const auto out = dir / "run";
    const auto r = hil(std::string(kScenario) + " --quiet " + options + " --out " + out.string(), dir / "log");
    EXPECT_EQ(r.exit_code, 2) << options << ": " << r.err;
    EXPECT_NE(r.err.find(expected), std::string::npos) << options << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << options << ": the run started";
    EXPECT_FALSE(std::filesystem::exists(fst)) << options;
  }
  EXPECT_EQ(read_file(existing), "an older trace");
}

}  // namespace
