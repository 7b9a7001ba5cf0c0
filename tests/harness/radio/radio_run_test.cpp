// The channel in whole runs (`hil run`, real processes): exact accounting with every impairment on, the
// capture against radio.bin and the summary, determinism across transports, replay equality, bad input.
#include <gtest/gtest.h>

#include <fstream>

#include "../run_helpers.hpp"
#include "hil/radio/decoder.hpp"
#include "hil/radio/pcapng_reader.hpp"
#include "hil/run/scenario.hpp"

namespace {

using hil::test::hil;
using hil::test::hil_command;
using hil::test::scratch;
using hil::test::summary;

const std::string kImpaired = "tests/harness/radio/data/impaired_link.yaml";
const std::string kDefault = "scenarios/rotation_60deg_1hz.yaml";

struct Interface {
  std::string bytes;
  size_t blocks = 0, commented = 0;
  bool ordered = true;
  uint64_t last_t = 0;
};

std::map<std::string, Interface> read_capture(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  hil::harness::PcapngReader reader(in);
  std::map<std::string, Interface> by_name;
  while (const auto p = reader.next()) {
    const auto& info = reader.interfaces().at(p->interface_id);
    EXPECT_EQ(info.link_type, 147);
    EXPECT_EQ(info.tsresol_exponent, 9);
    Interface& i = by_name[info.name];
    i.bytes.append(p->data.begin(), p->data.end());
    ++i.blocks;
    if (!p->comment.empty()) ++i.commented;
    if (static_cast<uint64_t>(p->timestamp_ns) < i.last_t) i.ordered = false;
    i.last_t = static_cast<uint64_t>(p->timestamp_ns);
  }
  EXPECT_EQ(reader.interfaces().size(), 4u);
  EXPECT_TRUE(reader.damage().empty()) << reader.damage();
  return by_name;
}

TEST(RadioRun, AccountingIsExactWithEveryImpairmentOn) {
  const auto dir = scratch("impaired");
  const auto r = hil(kImpaired + " --out " + dir.string(), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto s = summary(dir);
  EXPECT_EQ(s["status"], "ok");
  const auto& c = s["radio_channel"];
  const auto& a = c["accounting"];
  const auto& truth = a["channel_truth"];
  const uint64_t sent = a["packets_sent"];
  EXPECT_EQ(sent, truth["received_intact"].get<uint64_t>() + truth["received_corrupt"].get<uint64_t>() +
                      truth["lost_whole"].get<uint64_t>());
  // Every impairment did something, and the receiver accepted exactly the packets delivered intact.
  EXPECT_GT(truth["received_corrupt"].get<uint64_t>(), 0u);
  EXPECT_GT(truth["lost_whole"].get<uint64_t>(), 0u);
  EXPECT_GT(c["uplink"]["truth"]["false_bytes"].get<uint64_t>(), 0u);
  EXPECT_GT(c["uplink"]["truth"]["bits_flipped"].get<uint64_t>(), 0u);
  EXPECT_GT(c["downlink"]["truth"]["false_bytes"].get<uint64_t>(), 0u);
  EXPECT_GT(c["downlink"]["truth"]["bytes_dropped"].get<uint64_t>(), 0u);
  EXPECT_TRUE(c["uplink"]["truth"]["balanced"].get<bool>());
  EXPECT_TRUE(c["downlink"]["truth"]["balanced"].get<bool>());
  EXPECT_TRUE(a["receiver_agrees"].get<bool>()) << a.dump(1);
  EXPECT_EQ(a["packets_matched"], truth["received_intact"]);
  EXPECT_EQ(a["receiver"]["received_intact"], truth["received_intact"]);
  EXPECT_EQ(s["radio"]["packets_received"], truth["received_intact"]);
  // No modem overflow here: the packets on the air are the firmware's.
  EXPECT_EQ(s["device"]["modem_overflow_bytes"], 0);
  EXPECT_EQ(sent, s["radio"]["packets_sent"].get<uint64_t>());
  // The received stream's CRC rejects cannot be fewer than the corrupt packets whose header survived; they
  // are the decoder's view, shown beside the truth.
  EXPECT_GT(a["receiver"]["crc_rejected"].get<uint64_t>(), 0u);

  // The capture: the streams of the four interfaces, in time order, commented where the channel acted.
  const auto capture = read_capture(dir / "radio.pcapng");
  const auto& up_sent = capture.at("uplink-sent");
  const auto& up_received = capture.at("uplink-received");
  EXPECT_EQ(up_sent.bytes, hil::test::read_file(dir / "radio.bin"));
  EXPECT_EQ(up_received.bytes.size(), s["radio"]["bytes_received"].get<uint64_t>());
  EXPECT_EQ(up_received.bytes.size(), c["uplink"]["truth"]["received_stream_bytes"].get<uint64_t>());
  EXPECT_EQ(up_sent.commented, truth["received_corrupt"].get<uint64_t>() + truth["lost_whole"].get<uint64_t>());
  EXPECT_EQ(up_sent.blocks, sent);
  EXPECT_EQ(capture.at("downlink-sent").bytes.size(), s["commands"]["downlink_bytes"].get<uint64_t>());
  EXPECT_EQ(capture.at("downlink-received").bytes.size(),
            c["downlink"]["truth"]["received_stream_bytes"].get<uint64_t>());
  for (const auto& [name, i] : capture) EXPECT_TRUE(i.ordered) << name;
}

TEST(RadioRun, ImpairedRunIsTheSameOnEveryTransport) {
  const auto a = scratch("impaired-inproc"), b = scratch("impaired-ipc");
  ASSERT_EQ(hil(kImpaired + " --duration 3 --transport inproc --out " + a.string(), a).exit_code, 0);
  ASSERT_EQ(hil(kImpaired + " --duration 3 --transport ipc --out " + b.string(), b).exit_code, 0);
  EXPECT_EQ(hil::test::sha256_of(a / "radio.pcapng"), hil::test::sha256_of(b / "radio.pcapng"));
  EXPECT_EQ(hil::test::sha256_of(a / "samples.csv"), hil::test::sha256_of(b / "samples.csv"));
  EXPECT_EQ(summary(a)["radio_channel"], summary(b)["radio_channel"]);
  const auto c = scratch("impaired-seed");
  ASSERT_EQ(hil(kImpaired + " --duration 3 --seed 8 --out " + c.string(), c).exit_code, 0);
  EXPECT_NE(summary(a)["radio_channel"]["uplink"]["truth"], summary(c)["radio_channel"]["uplink"]["truth"]);
}

// Replay gives the run's samples.csv and radio counters bit for bit, from the capture alone.
void expect_replay_equals(const std::filesystem::path& run, const std::string& capture_name) {
  const auto out = scratch(run.filename().string() + "-replay-" + capture_name);
  const auto r = hil_command("radio replay " + (run / capture_name).string() + " --out " + out.string(), out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(hil::test::sha256_of(out / "samples.csv"), hil::test::sha256_of(run / "samples.csv")) << capture_name;
  const auto original = summary(run)["radio"], replayed = summary(out)["radio"];
  for (const auto& [key, value] : replayed.items()) EXPECT_EQ(value, original[key]) << capture_name << ": " << key;
}

TEST(RadioRun, ReplayOfAnUnimpairedRunEqualsTheOriginal) {
  const auto run = scratch("clean");
  ASSERT_EQ(hil(kDefault + " --out " + run.string(), run).exit_code, 0);
  expect_replay_equals(run, "radio.pcapng");
  expect_replay_equals(run, "radio.bin");
}

TEST(RadioRun, ReplayOfAnImpairedRunEqualsTheOriginal) {
  const auto run = scratch("lossy");
  ASSERT_EQ(hil(kImpaired + " --duration 3 --out " + run.string(), run).exit_code, 0);
  expect_replay_equals(run, "radio.pcapng");
}

// A packet lost just after a status packet makes the next interval unverifiable, not failed, however the
// bytes come: radio.bin replays as one chunk, in which the status packet and the gap after it arrive
// together. (The receiver once judged the gap at the end of the chunk and so failed the next interval.)
TEST(RadioRun, AGapMakesItsOwnIntervalUnverifiableWhateverTheChunks) {
  const auto run = scratch("gap-source");
  ASSERT_EQ(hil(kDefault + " --out " + run.string(), run).exit_code, 0);
  const std::string bytes = hil::test::read_file(run / "radio.bin");
  hil::harness::RadioDecoder decoder;
  decoder.feed(std::span(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()));
  decoder.finish();
  const auto packets = decoder.take_packets();
  // The second status packet (the first is the boot's), and the sample packet after it.
  size_t status = 0, seen = 0;
  for (size_t i = 0; i < packets.size() && seen < 2; ++i) {
    if (packets[i].type == hil::harness::RadioPacketType::status && ++seen == 2) status = i;
  }
  ASSERT_EQ(seen, 2u);
  ASSERT_LT(status + 2, packets.size());
  ASSERT_EQ(packets[status + 1].type, hil::harness::RadioPacketType::samples);
  const size_t cut_begin = packets[status + 1].stream_offset, cut_end = packets[status + 2].stream_offset;
  {
    std::ofstream cut(run / "gap.bin", std::ios::binary);
    cut << bytes.substr(0, cut_begin) << bytes.substr(cut_end);
  }
  const auto out = scratch("gap-replay");
  const auto r = hil_command("radio replay " + (run / "gap.bin").string() + " --out " + out.string(), out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto replayed = summary(out)["radio"];
  EXPECT_EQ(replayed["sequence_gaps"], 1);
  const auto original = summary(run)["radio"]["end_to_end"];
  EXPECT_EQ(original["intervals_failed"], 0);
  EXPECT_EQ(replayed["end_to_end"]["intervals_failed"], 0) << replayed["end_to_end"].dump();
  EXPECT_EQ(replayed["end_to_end"]["intervals_unverifiable"], original["intervals_unverifiable"].get<int>() + 1);
  EXPECT_EQ(replayed["end_to_end"]["intervals_checked"], original["intervals_checked"].get<int>() - 1);
}

TEST(RadioRun, ReplayRefusesACutCaptureAndWritesNothing) {
  const auto run = scratch("to-cut");
  ASSERT_EQ(hil(kDefault + " --duration 1 --out " + run.string(), run).exit_code, 0);
  const std::string whole = hil::test::read_file(run / "radio.pcapng");
  {
    std::ofstream cut(run / "cut.pcapng", std::ios::binary);
    cut << whole.substr(0, whole.size() - 7);
  }
  const auto out = scratch("cut-replay");
  const auto r = hil_command("radio replay " + (run / "cut.pcapng").string() + " --out " + out.string(), out);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("cut.pcapng: "), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(RadioRun, BadRadioFieldIsRefusedWithFileLineAndField) {
  const auto dir = scratch("bad-radio");
  const auto file = dir.parent_path() / "bad-radio.yaml";
  {
    std::ofstream out(file);
    out << "name: bad\nduration_s: 1\nseed: 1\nmotion: {kind: rotation, axis: z, amplitude_deg: 60, frequency_hz: 1}\n"
           "device: {profile: paper}\nradio:\n  uplink:\n    bit_error_rate: 2\n";
  }
  const auto r = hil(file.string() + " --out " + dir.string(), dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(file.string() + ":8: radio.uplink.bit_error_rate"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir));
}

// The profile's radio.channel gives the defaults; the scenario's radio block replaces them field by field.
TEST(RadioRun, ProfileGivesTheChannelsDefaults) {
  const auto dir = scratch("profile-defaults");
  std::filesystem::create_directories(dir);
  std::string profile = hil::test::read_file(std::string(HIL_SOURCE_DIR) + "/virtual-device/profiles/paper.yaml");
  const auto at = profile.find("\nradio:\n");
  ASSERT_NE(at, std::string::npos);
  profile.insert(at + 8, "  channel:\n    uplink: {bit_error_rate: 1.0e-5, latency_ms: 3}\n    downlink: {false_bytes_per_s: 2}\n");
  { std::ofstream(dir / "lossy.yaml") << profile; }
  { std::ofstream(dir / "s.yaml") << "name: s\nduration_s: 1\nseed: 1\nmotion: {kind: rotation, axis: z, amplitude_deg: 60, "
                                     "frequency_hz: 1}\ndevice: {profile: lossy.yaml}\nradio:\n  uplink: {latency_ms: 7}\n"; }
  const auto s = hil::harness::load_scenario(dir / "s.yaml", std::string(HIL_SOURCE_DIR) + "/virtual-device/profiles");
  EXPECT_EQ(s.radio_channel.uplink.bit_error_rate, 1.0e-5);
  EXPECT_EQ(s.radio_channel.uplink.latency_ns, 7'000'000);
  EXPECT_EQ(s.radio_channel.downlink.false_bytes_per_s, 2);
  EXPECT_FALSE(s.radio_channel.downlink.gilbert_elliott.enabled);
}

}  // namespace
