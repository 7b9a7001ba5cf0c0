// The radio channel (docs/radio-channel.md): its statistics against the model over millions of bits, with
// fixed seeds and 99 % intervals (deterministic, and a wrong model fails them), its truth, its blocks.
#include "hil/radio/radio_channel.hpp"
#include "hil/radio/radio_link.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "hil/radio/decoder.hpp"
#include "hil/report/statistics.hpp"

namespace {

using hil::harness::CaptureBlock;
using hil::harness::LinkDirection;
using hil::harness::LinkImpairments;
using hil::harness::RadioChannel;
using Chunks = google::protobuf::RepeatedPtrField<hil::v1::RadioChunk>;

constexpr int64_t kBytePeriodNs = 260416;  // 38400 bit/s, 10 bits per byte
constexpr double kZ99 = 2.5758;            // two-sided 99 % of the normal

hil::v1::RadioChunk chunk_of(int64_t t_ns, const std::vector<uint8_t>& bytes) {
  hil::v1::RadioChunk c;
  c.set_t_first_byte_ns(t_ns);
  c.set_byte_period_ns(kBytePeriodNs);
  c.set_data(std::string(bytes.begin(), bytes.end()));
  return c;
}

// A status packet of the uplink format (59 bytes) with this sequence number.
std::vector<uint8_t> status_packet(uint16_t sequence) {
  std::vector<uint8_t> p = {0xEB, 0x90, 0x12, 47, static_cast<uint8_t>(sequence), static_cast<uint8_t>(sequence >> 8), 1, 2, 3, 4};
  for (int i = 0; i < 47; ++i) p.push_back(static_cast<uint8_t>(i * 7 + sequence));
  const uint16_t crc = hil::harness::radio_crc16(std::span(p).subspan(2));
  p.push_back(static_cast<uint8_t>(crc));
  p.push_back(static_cast<uint8_t>(crc >> 8));
  return p;
}

std::string bytes_of(const Chunks& chunks) {
  std::string s;
  for (const auto& c : chunks) s += c.data();
  return s;
}

// Zero bytes back to back through a channel, in slices; returns the flipped bits counted from the output.
uint64_t run_zeros(RadioChannel& channel, uint64_t bytes) {
  uint64_t flipped = 0;
  int64_t t = 0;
  const std::vector<uint8_t> slice(10000, 0);
  for (uint64_t sent = 0; sent < bytes; sent += slice.size()) {
    channel.send(chunk_of(t, slice));
    t += static_cast<int64_t>(slice.size()) * kBytePeriodNs;
    Chunks out;
    channel.advance(t, out);
    for (const char b : bytes_of(out)) flipped += static_cast<uint64_t>(std::popcount(static_cast<uint8_t>(b)));
  }
  Chunks out;
  channel.finish(t, true, out);
  for (const char b : bytes_of(out)) flipped += static_cast<uint64_t>(std::popcount(static_cast<uint8_t>(b)));
  return flipped;
}

TEST(RadioChannel, MeasuredBitErrorRateIsInsideItsInterval) {
  // 2·10^6 bits per seed: flips ~ Binomial(n, p), inside p ± 2.576 sqrt(p (1 - p) / n).
  for (const double ber : {1e-3, 1e-4}) {
    for (const uint64_t seed : {1u, 2u, 3u}) {
      LinkImpairments l;
      l.bit_error_rate = ber;
      RadioChannel channel(LinkDirection::uplink, l, seed, kBytePeriodNs);
      const uint64_t flipped = run_zeros(channel, 250000);
      const double n = static_cast<double>(channel.truth().bits_sent);
      ASSERT_EQ(n, 2e6);
      EXPECT_EQ(flipped, channel.truth().bits_flipped);
      const double measured = static_cast<double>(flipped) / n;
      const double half = kZ99 * std::sqrt(ber * (1 - ber) / n);
      EXPECT_NEAR(measured, ber, half) << "BER " << ber << ", seed " << seed;
    }
  }
}

TEST(RadioChannel, GilbertElliottBurstsAndOccupancyAsTheModelPredicts) {
  LinkImpairments l;
  l.gilbert_elliott = {true, 1e-3, 0.05, 0.0, 0.1};
  const double pgb = 1e-3, pbg = 0.05;
  RadioChannel channel(LinkDirection::uplink, l, 11, kBytePeriodNs);
  std::vector<double> bad_sojourns, good_sojourns;
  channel.set_sojourn_observer([&](bool bad, uint64_t bits) { (bad ? bad_sojourns : good_sojourns).push_back(static_cast<double>(bits)); });
  const uint64_t flipped = run_zeros(channel, 1'000'000);
  const auto& t = channel.truth();
  const double n = static_cast<double>(t.bits_sent);
  ASSERT_GT(bad_sojourns.size(), 5000u);

  // A bad sojourn is geometric: mean 1 / p_bad_to_good, SD sqrt(1 - p) / p; the mean of the measured ones
  // lies within 2.576 SD / sqrt(count) of it.
  const double mean_bad = hil::harness::mean_of(bad_sojourns), sd_bad = hil::harness::sample_sd_of(bad_sojourns);
  EXPECT_NEAR(mean_bad, 1 / pbg, kZ99 * std::sqrt(1 - pbg) / pbg / std::sqrt(static_cast<double>(bad_sojourns.size())));
  EXPECT_NEAR(sd_bad, std::sqrt(1 - pbg) / pbg, 0.05 * std::sqrt(1 - pbg) / pbg);
  good_sojourns.erase(good_sojourns.begin());  // the first starts with the run, not with a transition
  const double mean_good = hil::harness::mean_of(good_sojourns);
  EXPECT_NEAR(mean_good, 1 / pgb, kZ99 * std::sqrt(1 - pgb) / pgb / std::sqrt(static_cast<double>(good_sojourns.size())));

  // Occupancy of the bad state: pi_B = p_gb / (p_gb + p_bg); for a two-state chain the fraction over n bits
  // has variance pi_B pi_G (1 + lambda) / ((1 - lambda) n), lambda = 1 - p_gb - p_bg.
  const double pi_bad = pgb / (pgb + pbg), lambda = 1 - pgb - pbg;
  const double occupancy = static_cast<double>(t.ge_bits_bad) / n;
  EXPECT_NEAR(occupancy, pi_bad, kZ99 * std::sqrt(pi_bad * (1 - pi_bad) * (1 + lambda) / ((1 - lambda) * n)));
  EXPECT_EQ(t.ge_bursts, bad_sojourns.size() + (t.ge_bits_bad > 0 && bad_sojourns.size() < t.ge_bursts ? 1 : 0));

  // Errors only in the bad state, at its BER: Binomial(bits in bad, ber_bad).
  const double bad_bits = static_cast<double>(t.ge_bits_bad);
  EXPECT_NEAR(static_cast<double>(flipped) / bad_bits, 0.1, kZ99 * std::sqrt(0.1 * 0.9 / bad_bits));
}

TEST(RadioChannel, AllOffPassesTheChunksUnchanged) {
  RadioChannel channel(LinkDirection::uplink, LinkImpairments{}, 1, kBytePeriodNs);
  std::vector<CaptureBlock> blocks;
  channel.set_sinks([&](const CaptureBlock& b) { blocks.push_back(b); }, nullptr);
  std::vector<uint8_t> two = status_packet(1);
  const auto second = status_packet(2);
  two.insert(two.end(), second.begin(), second.end());
  const auto in = chunk_of(5000, two);
  channel.send(in);
  Chunks out;
  channel.advance(1, out);  // not yet due, but passed on at once
  ASSERT_EQ(out.size(), 1);
  EXPECT_EQ(out.Get(0).SerializeAsString(), in.SerializeAsString());
  channel.finish(10'000'000'000, true, out);
  const auto& t = channel.truth();
  EXPECT_EQ(t.packets_sent, 2u);
  EXPECT_EQ(t.packets_intact, 2u);
  ASSERT_EQ(blocks.size(), 4u);  // each packet as sent and as received, uncommented
  for (const auto& b : blocks) {
    EXPECT_EQ(b.bytes.size(), 59u);
    EXPECT_TRUE(b.comment.empty());
  }
}

TEST(RadioChannel, FadeLosesExactlyTheBytesInItsWindowAndSaysSo) {
  LinkImpairments l;
  // Packet 0 before the fade, packet 1 inside it, packet 2 cut by its end.
  const int64_t packet_ns = 59 * kBytePeriodNs;
  l.fades = {{packet_ns + 1000, 2 * packet_ns + 30 * kBytePeriodNs}};
  RadioChannel channel(LinkDirection::uplink, l, 1, kBytePeriodNs);
  std::vector<CaptureBlock> blocks;
  channel.set_sinks([&](const CaptureBlock& b) { blocks.push_back(b); }, nullptr);
  std::vector<uint8_t> all;
  for (uint16_t s = 0; s < 3; ++s) {
    const auto p = status_packet(s);
    all.insert(all.end(), p.begin(), p.end());
  }
  channel.send(chunk_of(0, all));
  Chunks out;
  channel.finish(3 * packet_ns, true, out);
  const auto& t = channel.truth();
  // Byte 59 starts at 59 periods, before the fade's start 1000 ns later: delivered.
  EXPECT_EQ(t.bytes_dropped, 58u + 30u);
  EXPECT_EQ(t.packets_intact, 1u);
  EXPECT_EQ(t.packets_corrupt, 2u);  // packet 1 kept its first byte
  EXPECT_EQ(t.packets_lost_whole, 0u);
  EXPECT_EQ(bytes_of(out).size(), all.size() - 88);
  ASSERT_EQ(blocks.size(), 6u);
  EXPECT_EQ(blocks[2].comment, "bytes 1-58 lost in fade 1");
  EXPECT_EQ(blocks[3].bytes.size(), 1u);
  EXPECT_EQ(blocks[4].comment, "bytes 0-29 lost in fade 1");
  EXPECT_EQ(blocks[5].bytes.size(), 29u);
}

TEST(RadioChannel, PacketLostWholeHasNoReceivedBlock) {
  LinkImpairments l;
  l.fades = {{0, 59 * kBytePeriodNs}};
  RadioChannel channel(LinkDirection::uplink, l, 1, kBytePeriodNs);
  std::vector<CaptureBlock> blocks;
  channel.set_sinks([&](const CaptureBlock& b) { blocks.push_back(b); }, nullptr);
  channel.send(chunk_of(0, status_packet(9)));
  Chunks out;
  channel.finish(1'000'000'000, true, out);
  ASSERT_EQ(blocks.size(), 1u);
  EXPECT_FALSE(blocks[0].received);
  EXPECT_EQ(blocks[0].comment, "lost whole in fade 1");
  EXPECT_EQ(channel.truth().packets_lost_whole, 1u);
  EXPECT_TRUE(out.empty());
}

TEST(RadioChannel, LatencyAndJitterDelayBurstsInOrder) {
  LinkImpairments l;
  l.latency_ns = 5'000'000;
  l.jitter_ns = 3'000'000;
  RadioChannel channel(LinkDirection::downlink, l, 4, kBytePeriodNs);
  std::vector<int64_t> sent_t, received_t;
  channel.set_sinks([&](const CaptureBlock& b) { (b.received ? received_t : sent_t).push_back(b.t_ns); }, nullptr);
  const auto command = hil::harness::encode_command(0x8, 1, {});
  Chunks out;
  for (int i = 0; i < 200; ++i) {
    channel.send(chunk_of(i * 20'000'000ll, command));
    channel.advance(i * 20'000'000ll + 1, out);  // nothing arrives before its latency
  }
  EXPECT_TRUE(out.empty() || out.Get(0).t_first_byte_ns() >= l.latency_ns);
  channel.finish(4'100'000'000, false, out);
  ASSERT_EQ(sent_t.size(), 200u);
  ASSERT_EQ(received_t.size(), 200u);
  std::vector<double> delays;
  for (size_t i = 0; i < 200; ++i) {
    const int64_t d = received_t[i] - sent_t[i];
    EXPECT_GE(d, l.latency_ns);
    EXPECT_LE(d, l.latency_ns + l.jitter_ns);
    delays.push_back(static_cast<double>(d));
  }
  // Uniform on [L, L + J]: mean L + J/2, SD J / sqrt(12).
  const double sd = 3e6 / std::sqrt(12.0);
  EXPECT_NEAR(hil::harness::mean_of(delays), 6.5e6, kZ99 * sd / std::sqrt(200.0));
  EXPECT_EQ(bytes_of(out).size(), 200 * command.size());
}

TEST(RadioChannel, FalseBytesOnlyWhileIdleAtTheirRate) {
  LinkImpairments l;
  l.false_bytes_per_s = 50;
  RadioChannel channel(LinkDirection::uplink, l, 5, kBytePeriodNs);
  std::vector<CaptureBlock> blocks;
  channel.set_sinks([&](const CaptureBlock& b) { blocks.push_back(b); }, nullptr);
  // 100 s: a packet of 59 bytes (15.4 ms) every 100 ms, idle the rest.
  Chunks out;
  for (int i = 0; i < 1000; ++i) {
    channel.send(chunk_of(i * 100'000'000ll, status_packet(static_cast<uint16_t>(i))));
    channel.advance(i * 100'000'000ll + 100'000'000ll, out);
  }
  channel.finish(100'000'000'000, true, out);
  const auto& t = channel.truth();
  EXPECT_EQ(t.packets_intact + t.packets_corrupt, 1000u);
  // Poisson with mean rate * idle time; 99 % interval by the normal approximation.
  const double idle_s = 100.0 - 1000 * 59 * kBytePeriodNs * 1e-9;
  const double expected = 50 * idle_s;
  EXPECT_NEAR(static_cast<double>(t.false_bytes), expected, kZ99 * std::sqrt(expected));
  // Every false byte is in a block of its own, and the received blocks concatenate to the stream.
  std::string received;
  uint64_t false_in_blocks = 0;
  for (const auto& b : blocks) {
    if (!b.received) continue;
    received.append(b.bytes.begin(), b.bytes.end());
    if (b.comment == "false bytes (noise while idle)") false_in_blocks += b.bytes.size();
  }
  EXPECT_EQ(false_in_blocks, t.false_bytes);
  EXPECT_EQ(received, bytes_of(out));
}

// Every impairment on: sent = intact + corrupt + lost whole, bytes likewise, and the blocks as sent and as
// received concatenate to the streams in and out.
TEST(RadioChannel, AccountingIsExactWithEveryImpairmentOn) {
  LinkImpairments l;
  l.bit_error_rate = 2e-4;
  l.gilbert_elliott = {true, 1e-4, 0.05, 0.0, 0.2};
  l.fades = {{3'000'000'000, 3'400'000'000}, {7'000'000'000, 7'010'000'000}};
  l.false_bytes_per_s = 30;
  l.latency_ns = 2'000'000;
  l.jitter_ns = 4'000'000;
  RadioChannel channel(LinkDirection::uplink, l, 21, kBytePeriodNs);
  std::string sent_blocks, received_blocks, sent_stream;
  int64_t last_received_t = INT64_MIN;
  uint64_t intact_reported = 0;
  channel.set_sinks(
      [&](const CaptureBlock& b) {
        (b.received ? received_blocks : sent_blocks).append(b.bytes.begin(), b.bytes.end());
        if (b.received) {
          EXPECT_GE(b.t_ns, last_received_t);
          last_received_t = b.t_ns;
        }
      },
      [&](uint64_t, uint64_t) { ++intact_reported; });
  Chunks out;
  for (int i = 0; i < 500; ++i) {
    auto p = status_packet(static_cast<uint16_t>(i));
    if (i % 50 == 7) p.resize(30);  // a fragment, as a modem overflow leaves: bytes of no packet
    sent_stream.append(p.begin(), p.end());
    channel.send(chunk_of(i * 20'000'000ll, p));
    channel.advance(i * 20'000'000ll + 20'000'000ll, out);
  }
  channel.finish(10'000'000'000, true, out);
  const auto& t = channel.truth();
  EXPECT_EQ(t.packets_sent, 490u);
  EXPECT_EQ(t.packets_sent, t.packets_intact + t.packets_corrupt + t.packets_lost_whole);
  EXPECT_EQ(t.bytes_sent, t.bytes_delivered + t.bytes_dropped);
  EXPECT_EQ(t.other_bytes, 10u * 30u);
  EXPECT_GT(t.packets_corrupt, 0u);
  EXPECT_GT(t.packets_lost_whole, 0u);
  EXPECT_GT(t.false_bytes, 0u);
  EXPECT_EQ(intact_reported, t.packets_intact);
  EXPECT_EQ(sent_blocks, sent_stream);
  EXPECT_EQ(received_blocks, bytes_of(out));
  EXPECT_EQ(t.received_stream_bytes, received_blocks.size());
  EXPECT_EQ(t.bytes_delivered + t.false_bytes, received_blocks.size());

  // The same seed gives the same bytes; another seed others.
  auto again = [&](uint64_t seed) {
    RadioChannel c(LinkDirection::uplink, l, seed, kBytePeriodNs);
    Chunks o;
    for (int i = 0; i < 500; ++i) {
      auto p = status_packet(static_cast<uint16_t>(i));
      if (i % 50 == 7) p.resize(30);
      c.send(chunk_of(i * 20'000'000ll, p));
      c.advance(i * 20'000'000ll + 20'000'000ll, o);
    }
    c.finish(10'000'000'000, true, o);
    return bytes_of(o);
  };
  EXPECT_EQ(again(21), bytes_of(out));
  EXPECT_NE(again(22), bytes_of(out));
}

TEST(RadioChannel, FlippedBitsAreListedInAirOrder) {
  EXPECT_EQ(hil::harness::flipped_bits_text({{16, 0x08}, {16, 0x20}}), "bits 131, 133 flipped");
  EXPECT_EQ(hil::harness::flipped_bits_text({{0, 0x01}}), "bit 0 flipped");
  EXPECT_EQ(hil::harness::flipped_bits_text({{0, 0xFF}}, 3), "bits 0, 1, 2 and 5 more flipped");
  EXPECT_EQ(hil::harness::flipped_bits_text({}), "");
}

TEST(RadioChannel, RefusesParametersOutOfRange) {
  auto make = [](LinkImpairments l) { RadioChannel(LinkDirection::uplink, l, 1, kBytePeriodNs); };
  LinkImpairments l;
  l.bit_error_rate = 1.5;
  EXPECT_THROW(make(l), std::invalid_argument);
  l = {};
  l.fades = {{10, 5}};
  EXPECT_THROW(make(l), std::invalid_argument);
  l.fades = {{0, 10}, {5, 20}};
  EXPECT_THROW(make(l), std::invalid_argument);
  l = {};
  l.latency_ns = -1;
  EXPECT_THROW(make(l), std::invalid_argument);
}

}  // namespace

namespace {

// The link's check can fail: a receiver whose counters differ from what the channel delivered is refused.
TEST(RadioLink, ReceiverThatSawOtherPacketsDoesNotAgree) {
  LinkImpairments lossy;
  lossy.fades = {{59 * kBytePeriodNs, 2 * 59 * kBytePeriodNs}};  // the second packet lost whole
  hil::harness::RadioLink link({lossy, {}}, 3, kBytePeriodNs, {});
  Chunks air, to_pc;
  std::vector<uint8_t> three;
  for (uint16_t s = 0; s < 3; ++s) {
    const auto p = status_packet(s);
    three.insert(three.end(), p.begin(), p.end());
  }
  *air.Add() = chunk_of(0, three);
  link.uplink(air, 0, to_pc);
  link.finish(1'000'000'000, to_pc);
  hil::harness::RadioDecoder receiver;
  for (const auto& c : to_pc) receiver.feed(std::span(reinterpret_cast<const uint8_t*>(c.data().data()), c.data().size()));
  receiver.finish();
  EXPECT_EQ(receiver.counters().packets_ok, 2u);
  EXPECT_TRUE(link.receiver_agrees(receiver.counters()));
  nlohmann::json summary;
  link.report(receiver.counters(), summary);
  const auto& a = summary["radio_channel"]["accounting"];
  EXPECT_EQ(a["channel_truth"]["lost_whole"], 1);
  EXPECT_EQ(a["packets_matched"], 2);
  EXPECT_TRUE(a["receiver_agrees"].get<bool>());

  // A receiver that missed one of the delivered packets, or saw one more, is a defect.
  auto missed = receiver.counters();
  missed.packets_ok = 1;
  EXPECT_FALSE(link.receiver_agrees(missed));
  auto extra = receiver.counters();
  extra.packets_ok = 3;
  EXPECT_FALSE(link.receiver_agrees(extra));
  link.report(missed, summary);
  EXPECT_FALSE(summary["radio_channel"]["accounting"]["receiver_agrees"].get<bool>());
}

}  // namespace
