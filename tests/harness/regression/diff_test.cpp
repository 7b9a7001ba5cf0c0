// Golden runs and the first divergence: a one-code change injected into one sample packet of a real
// run's radio.bin (its CRC made good again) is found by `hil diff` at exactly that packet, scan channel
// and pair of codes, and nowhere else; the goldens localise it to its device second; a float stream's
// tolerance hides a difference below it and not one above it.
#include <gtest/gtest.h>

#include <fstream>

#include "../run_helpers.hpp"
#include "hil/radio/decoder.hpp"
#include "hil/regression/golden.hpp"

namespace {

using hil::test::hil;
using hil::test::hil_command;
using hil::test::read_file;
using hil::test::scratch;

const std::string kDefault = "scenarios/rotation_60deg_1hz.yaml";
constexpr uint16_t kInjectedSequence = 120;  // t = 2.4 s

std::filesystem::path reference_run() {
  static const auto dir = [] {
    const auto d = scratch("diff-reference");
    EXPECT_EQ(hil(kDefault + " --transport inproc --quiet --out " + d.string(), d).exit_code, 0);
    return d;
  }();
  return dir;
}

std::filesystem::path copy_of_reference(const std::string& name) {
  const auto dir = scratch(name);
  std::filesystem::copy(reference_run(), dir, std::filesystem::copy_options::recursive);
  return dir;
}

struct Injection {
  size_t scan = 0, channel = 0;
  uint16_t code_before = 0, code_after = 0;
  double t_s = 0;
};

// Flips bit 0 of one packed-code byte of the sample packet `sequence` and rewrites its CRC-16.
Injection inject_one_code_change(const std::filesystem::path& radio_bin, uint16_t sequence) {
  std::string bytes = read_file(radio_bin);
  hil::harness::RadioDecoder decoder;
  decoder.feed(std::span(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()));
  decoder.finish();
  for (auto packet : decoder.take_packets()) {
    if (packet.sequence != sequence || packet.type != hil::harness::RadioPacketType::samples) continue;
    const auto before = *hil::harness::parse_samples(packet);
    const size_t at = hil::harness::kRadioHeaderBytes + 3 + 20;  // a byte of the packed codes
    bytes[packet.stream_offset + at] = static_cast<char>(bytes[packet.stream_offset + at] ^ 0x01);
    packet.payload[at - hil::harness::kRadioHeaderBytes] ^= 0x01;
    const size_t n = packet.payload.size();
    const auto* p = reinterpret_cast<const uint8_t*>(bytes.data()) + packet.stream_offset;
    const uint16_t crc = hil::harness::radio_crc16(std::span(p + 2, hil::harness::kRadioHeaderBytes - 2 + n));
    bytes[packet.stream_offset + hil::harness::kRadioHeaderBytes + n] = static_cast<char>(crc & 0xFF);  // little-endian
    bytes[packet.stream_offset + hil::harness::kRadioHeaderBytes + n + 1] = static_cast<char>(crc >> 8);
    const auto after = *hil::harness::parse_samples(packet);
    for (size_t s = 0; s < before.scans.size(); ++s) {
      for (size_t c = 0; c < hil::harness::kRadioChannels; ++c) {
        if (before.scans[s][c] == after.scans[s][c]) continue;
        std::ofstream(radio_bin, std::ios::binary | std::ios::trunc) << bytes;
        return {s, c, before.scans[s][c], after.scans[s][c],
                static_cast<double>(packet.device_time_us + static_cast<int64_t>(s) * before.scan_period_us) * 1e-6};
      }
    }
  }
  ADD_FAILURE() << "no sample packet " << sequence << " in " << radio_bin;
  return {};
}

TEST(Diff, AOneCodeChangeIsFoundAtExactlyItsPacket) {
  const auto changed = copy_of_reference("diff-injected");
  const Injection injected = inject_one_code_change(changed / "radio.bin", kInjectedSequence);
  const std::vector<std::string> channels = {"acc_x", "acc_y", "acc_z", "gyro_x", "gyro_y", "gyro_z", "temp"};
  const auto report_file = changed.parent_path() / "diff-injected.json";
  const auto r = hil_command("diff " + reference_run().string() + " " + changed.string() + " --out " + report_file.string(), changed.parent_path() / "diff");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  const std::string field = channels[injected.channel] + "_code";
  const std::string expected_line = "packet sequence " + std::to_string(kInjectedSequence) + ", " + field + ": " +
                                    std::to_string(injected.code_before) + " (A) vs " + std::to_string(injected.code_after) + " (B)";
  EXPECT_NE(r.out.find(expected_line), std::string::npos) << "expected: " << expected_line << "\n" << r.out;

  const auto report = nlohmann::json::parse(read_file(report_file))["streams"];
  EXPECT_EQ(report["scans"]["records_differing"], 1) << report.dump();
  EXPECT_EQ(report["scans"]["first"]["sequence"], kInjectedSequence);
  EXPECT_EQ(report["scans"]["first"]["field"], field);
  EXPECT_NEAR(report["scans"]["first"]["t_s"].get<double>(), injected.t_s, 1e-9);
  EXPECT_EQ(report["radio"]["records_differing"], 1);
  EXPECT_EQ(report["radio"]["first"]["sequence"], kInjectedSequence);
  EXPECT_DOUBLE_EQ(report["scans"]["max_abs_difference"][field].get<double>(),
                   std::abs(double(injected.code_after) - double(injected.code_before)));
  for (const char* same : {"status", "acks", "truth", "pose"}) EXPECT_FALSE(report[same].contains("first")) << same;

  // The goldens, which keep no stream, say where: the radio and scans streams, in device second 2 only.
  const auto golden = hil::harness::golden_of_run(reference_run(), nlohmann::json::parse(read_file(reference_run() / "summary.json")));
  const auto mine = hil::harness::golden_of_run(changed, nlohmann::json::parse(read_file(changed / "summary.json")));
  const auto comparison = hil::harness::compare_with_golden(golden, mine);
  EXPECT_FALSE(comparison["matches"].get<bool>());
  EXPECT_EQ(comparison["first"], "stream radio from device second 2") << comparison.dump();
  for (const char* stream : {"radio", "scans"}) {
    EXPECT_EQ(comparison["streams"][stream]["first_differing_second"], 2) << stream;
    EXPECT_EQ(comparison["streams"][stream]["seconds_differing"], 1) << stream;
  }
  EXPECT_TRUE(comparison["streams"]["status"]["matches"].get<bool>());
}

TEST(Diff, ATolerancePerStreamHidesOnlyWhatIsBelowIt) {
  const auto changed = copy_of_reference("diff-tolerance");
  std::string pose = read_file(changed / "pose.csv");
  const auto row = pose.find('\n', pose.find('\n', pose.find('\n') + 1) + 1) + 1;  // the fourth line
  const auto comma = pose.find(',', row);
  const double t = std::stod(pose.substr(row, comma - row));
  const auto next = pose.find(',', comma + 1);
  const double x = std::stod(pose.substr(comma + 1, next - comma - 1));
  char shifted[64];
  std::snprintf(shifted, sizeof shifted, "%.17g", x + 1e-9);
  pose.replace(comma + 1, next - comma - 1, shifted);
  std::ofstream(changed / "pose.csv", std::ios::trunc) << pose;

  const auto exact = hil_command("diff " + reference_run().string() + " " + changed.string(), changed.parent_path() / "tol-exact");
  EXPECT_EQ(exact.exit_code, 1);
  EXPECT_NE(exact.out.find("first divergence: stream pose, record 2"), std::string::npos) << exact.out;
  EXPECT_NE(exact.out.find(", x_m: "), std::string::npos) << exact.out;
  (void)t;
  const auto loose = hil_command("diff " + reference_run().string() + " " + changed.string() + " --tolerance pose=1e-6",
                                 changed.parent_path() / "tol-loose");
  EXPECT_EQ(loose.exit_code, 0) << loose.out;
  EXPECT_NE(loose.out.find("no divergence"), std::string::npos) << loose.out;
  const auto tight = hil_command("diff " + reference_run().string() + " " + changed.string() + " --tolerance pose=1e-12",
                                 changed.parent_path() / "tol-tight");
  EXPECT_EQ(tight.exit_code, 1);
  const auto bad = hil_command("diff " + reference_run().string() + " " + changed.string() + " --tolerance posse=1",
                               changed.parent_path() / "tol-bad");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--tolerance: expected STREAM=X"), std::string::npos) << bad.err;
}

TEST(Golden, AMissingGoldenIsBadInputBeforeTheRun) {
  const auto dir = scratch("golden-missing");
  std::filesystem::create_directories(dir);
  const auto r = hil("scenarios/static_level.yaml --golden " + dir.string() + " --out " + (dir / "out").string(), dir / "hil");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--golden: no golden of scenario 'static_level'"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

TEST(Golden, EveryStoredGoldenMatchesItsScenario) {
  const auto goldens = std::filesystem::path(HIL_SOURCE_DIR) / "tests/golden";
  size_t checked = 0;
  for (const auto& entry : std::filesystem::directory_iterator(goldens)) {
    if (entry.path().extension() != ".json") continue;
    const auto golden = nlohmann::json::parse(read_file(entry.path()));
    const auto dir = scratch("golden-" + entry.path().stem().string());
    const auto r = hil(golden["scenario_file"].get<std::string>() + " --seed " + std::to_string(golden["seed"].get<uint64_t>()) +
                           " --golden tests/golden --out " + dir.string(), dir);
    EXPECT_EQ(r.exit_code, 0) << entry.path() << "\n" << r.out << r.err;
    ++checked;
  }
  EXPECT_GE(checked, 3u);
}

}  // namespace
