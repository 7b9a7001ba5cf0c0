// The radio faults (docs/fault-injection.md, "radio"): impairments of the channel active only within their
// window, drawing from their own stream, counted in the channel's truth and confirmed by the channel.
#include "hil/radio/radio_channel.hpp"
#include "hil/radio/radio_link.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>

namespace {

using hil::harness::ChannelFault;
using hil::harness::LinkDirection;
using hil::harness::LinkImpairments;
using hil::harness::RadioChannel;
using Chunks = google::protobuf::RepeatedPtrField<hil::v1::RadioChunk>;

constexpr int64_t kBytePeriodNs = 260416;  // 38400 bit/s, 10 bits per byte
constexpr int64_t kSecond = 1'000'000'000;
constexpr double kZ99 = 2.5758;

// What crossed: every byte's air time, the value received (or -1 when dropped).
struct Crossing {
  std::vector<int64_t> t_ns;
  std::vector<int> received;
};

// Zero bytes back to back for `seconds`, in slices of 0.1 s; the channel has no latency, so received
// bytes come back in order and the dropped ones are found by their times.
Crossing run_zeros(RadioChannel& channel, double seconds, std::vector<hil::v1::FaultApplied>* reports = nullptr) {
  Crossing c;
  const int64_t end_ns = static_cast<int64_t>(seconds * 1e9);
  const int64_t slice = static_cast<int64_t>(0.1 * 1e9) / kBytePeriodNs;
  int64_t t = 0;
  std::vector<int64_t> times;
  std::string received;
  std::vector<int64_t> received_t;
  while (t + kBytePeriodNs <= end_ns) {
    hil::v1::RadioChunk chunk;
    chunk.set_t_first_byte_ns(t);
    chunk.set_byte_period_ns(kBytePeriodNs);
    const int64_t n = std::min<int64_t>(slice, (end_ns - t) / kBytePeriodNs);
    chunk.set_data(std::string(static_cast<size_t>(n), '\0'));
    for (int64_t i = 0; i < n; ++i) times.push_back(t + i * kBytePeriodNs);
    channel.send(chunk);
    t += n * kBytePeriodNs;
    Chunks out;
    channel.advance(t, out);
    for (const auto& o : out) {
      for (size_t i = 0; i < o.data().size(); ++i) {
        received.push_back(o.data()[i]);
        received_t.push_back(o.t_first_byte_ns() + static_cast<int64_t>(i) * kBytePeriodNs);
      }
    }
    if (reports) channel.take_fault_reports(t, *reports);
  }
  Chunks out;
  channel.finish(t, true, out);
  for (const auto& o : out) {
    for (size_t i = 0; i < o.data().size(); ++i) {
      received.push_back(o.data()[i]);
      received_t.push_back(o.t_first_byte_ns() + static_cast<int64_t>(i) * kBytePeriodNs);
    }
  }
  if (reports) channel.take_fault_reports(t, *reports);
  size_t r = 0;
  for (const int64_t bt : times) {
    c.t_ns.push_back(bt);
    if (r < received.size() && received_t[r] == bt) {
      c.received.push_back(static_cast<uint8_t>(received[r]));
      ++r;
    } else {
      c.received.push_back(-1);
    }
  }
  EXPECT_EQ(r, received.size()) << "every received byte is one that was sent";
  return c;
}

ChannelFault fault(ChannelFault::Kind kind, double start_s, double duration_s, uint64_t draw_seed = 99) {
  ChannelFault f;
  f.kind = kind;
  f.id = 3;
  f.start_ns = static_cast<int64_t>(std::llround(start_s * 1e9));
  f.duration_ns = static_cast<int64_t>(std::llround(duration_s * 1e9));
  f.draw_seed = draw_seed;
  return f;
}

TEST(RadioFault, WindowFollowsTheContract) {
  ChannelFault f = fault(ChannelFault::Kind::fade, 1.0, 1.0);
  EXPECT_FALSE(f.active_at(kSecond - 1));
  EXPECT_TRUE(f.active_at(kSecond));
  EXPECT_TRUE(f.active_at(2 * kSecond - 1));
  EXPECT_FALSE(f.active_at(2 * kSecond));
  EXPECT_EQ(f.last_activation_end(), std::make_pair(2 * kSecond, uint64_t{1}));
  f.period_ns = kSecond / 5;
  f.duty = 0.25;
  EXPECT_TRUE(f.active_at(kSecond + kSecond / 20 - 1));
  EXPECT_FALSE(f.active_at(kSecond + kSecond / 20));
  EXPECT_TRUE(f.active_at(kSecond + kSecond / 5));
  // Activations at 1.0, 1.2, ..., 1.8 s, the last ending at 1.85 s.
  EXPECT_EQ(f.last_activation_end(), std::make_pair(kSecond + 4 * kSecond / 5 + kSecond / 20, uint64_t{5}));
  f.duration_ns = 0;
  EXPECT_EQ(f.last_activation_end().first, -1) << "a permanent fault never ends";
}

TEST(RadioFault, BitErrorsOnlyInsideTheWindowAtTheirRate) {
  RadioChannel channel(LinkDirection::uplink, LinkImpairments{}, 1, kBytePeriodNs);
  ChannelFault f = fault(ChannelFault::Kind::bit_errors, 1.0, 0.5);
  f.bit_error_rate = 0.01;
  channel.add_faults({f});
  std::vector<hil::v1::FaultApplied> reports;
  const Crossing c = run_zeros(channel, 2.0, &reports);
  uint64_t flipped = 0, bits_in_window = 0;
  for (size_t i = 0; i < c.t_ns.size(); ++i) {
    ASSERT_GE(c.received[i], 0) << "no byte is lost";
    const bool inside = f.active_at(c.t_ns[i]);
    if (!inside) EXPECT_EQ(c.received[i], 0) << "byte at " << c.t_ns[i] << " ns is outside the window";
    if (inside) bits_in_window += 8;
    flipped += static_cast<uint64_t>(std::popcount(static_cast<unsigned>(c.received[i])));
  }
  const auto& truth = channel.fault_truth().at(0);
  EXPECT_EQ(truth.bits_in_window, bits_in_window);
  EXPECT_EQ(truth.bits_flipped, flipped);
  EXPECT_EQ(channel.truth().bits_flipped, flipped) << "the channel's own truth counts the fault's flips";
  EXPECT_GE(truth.first_effect_ns, f.start_ns);
  EXPECT_LT(truth.last_effect_ns, f.start_ns + f.duration_ns);
  const double mean = 0.01 * static_cast<double>(bits_in_window);
  EXPECT_NEAR(static_cast<double>(flipped), mean, kZ99 * std::sqrt(mean * 0.99));
  // Confirmed at its start, ended at its end, once each.
  ASSERT_EQ(reports.size(), 2u);
  EXPECT_EQ(reports[0].id(), 3u);
  EXPECT_FALSE(reports[0].ended());
  EXPECT_EQ(reports[0].t_ns(), f.start_ns);
  EXPECT_EQ(reports[0].location(), "uplink channel");
  EXPECT_EQ(reports[0].what(), "bit error rate 0.01 on the uplink");
  EXPECT_TRUE(reports[1].ended());
  EXPECT_EQ(reports[1].t_ns(), f.start_ns + f.duration_ns);
  EXPECT_EQ(reports[1].activations(), 1u);
  EXPECT_NE(reports[1].what().find(std::to_string(flipped) + " flipped by it"), std::string::npos) << reports[1].what();
}

TEST(RadioFault, IntermittentFadeDropsEveryByteOfItsActivationsAndNoOther) {
  RadioChannel channel(LinkDirection::downlink, LinkImpairments{}, 1, kBytePeriodNs);
  ChannelFault f = fault(ChannelFault::Kind::fade, 0.5, 1.0);
  f.period_ns = kSecond / 5;
  f.duty = 0.25;
  channel.add_faults({f});
  std::vector<hil::v1::FaultApplied> reports;
  const Crossing c = run_zeros(channel, 2.0, &reports);
  uint64_t dropped = 0;
  for (size_t i = 0; i < c.t_ns.size(); ++i) {
    EXPECT_EQ(c.received[i] < 0, f.active_at(c.t_ns[i])) << "byte at " << c.t_ns[i] << " ns";
    dropped += c.received[i] < 0;
  }
  EXPECT_GT(dropped, 0u);
  EXPECT_EQ(channel.fault_truth()[0].bytes_dropped, dropped);
  EXPECT_EQ(channel.truth().bytes_dropped, dropped);
  EXPECT_EQ(channel.truth().bytes_sent, channel.truth().bytes_delivered + channel.truth().bytes_dropped);
  ASSERT_EQ(reports.size(), 2u);
  EXPECT_EQ(reports[1].t_ns(), f.last_activation_end().first);
  EXPECT_EQ(reports[1].activations(), 5u);
}

TEST(RadioFault, BurstsOnlyInsideTheWindow) {
  RadioChannel channel(LinkDirection::uplink, LinkImpairments{}, 1, kBytePeriodNs);
  ChannelFault f = fault(ChannelFault::Kind::burst_errors, 0.3, 0.4);
  f.burst.enabled = true;
  f.burst.p_good_to_bad = 0.01;
  f.burst.p_bad_to_good = 0.1;
  f.burst.ber_bad = 0.5;
  channel.add_faults({f});
  const Crossing c = run_zeros(channel, 1.0);
  uint64_t flipped = 0;
  for (size_t i = 0; i < c.t_ns.size(); ++i) {
    if (!f.active_at(c.t_ns[i])) EXPECT_EQ(c.received[i], 0) << "byte at " << c.t_ns[i] << " ns";
    flipped += static_cast<uint64_t>(std::popcount(static_cast<unsigned>(c.received[i])));
  }
  // pi_B = 0.01 / 0.11, half the bad bits flipped: about 4.5 % of the window's bits.
  EXPECT_GT(flipped, 0u);
  EXPECT_EQ(channel.fault_truth()[0].bits_flipped, flipped);
  EXPECT_GE(channel.fault_truth()[0].first_effect_ns, f.start_ns);
  EXPECT_LT(channel.fault_truth()[0].last_effect_ns, f.start_ns + f.duration_ns);
}

TEST(RadioFault, DrawsFromItsOwnStreamLeavingTheLinksAsTheyWere) {
  LinkImpairments base;
  base.bit_error_rate = 0.002;
  RadioChannel plain(LinkDirection::uplink, base, 5, kBytePeriodNs);
  const Crossing without = run_zeros(plain, 1.0);
  ChannelFault f = fault(ChannelFault::Kind::bit_errors, 0.4, 0.2);
  f.bit_error_rate = 0.05;
  auto with_fault = [&](uint64_t draw_seed) {
    RadioChannel channel(LinkDirection::uplink, base, 5, kBytePeriodNs);
    f.draw_seed = draw_seed;
    channel.add_faults({f});
    return run_zeros(channel, 1.0);
  };
  const Crossing a = with_fault(1), b = with_fault(1), other = with_fault(2);
  EXPECT_EQ(a.received, b.received) << "the same draw seed, the same bits";
  EXPECT_NE(a.received, other.received) << "another draw seed, other bits";
  for (size_t i = 0; i < a.t_ns.size(); ++i) {
    // Outside the window, exactly the link's own errors.
    if (!f.active_at(a.t_ns[i])) EXPECT_EQ(a.received[i], without.received[i]) << "byte at " << a.t_ns[i] << " ns";
  }
}

TEST(RadioFault, RefusedAfterTheFirstByteAndOutOfRange) {
  RadioChannel channel(LinkDirection::uplink, LinkImpairments{}, 1, kBytePeriodNs);
  ChannelFault f = fault(ChannelFault::Kind::bit_errors, 0.1, 0.1);
  f.bit_error_rate = 2;
  EXPECT_THROW(channel.add_faults({f}), std::invalid_argument);
  f.bit_error_rate = 0.1;
  hil::v1::RadioChunk chunk;
  chunk.set_byte_period_ns(kBytePeriodNs);
  chunk.set_data("x");
  channel.send(chunk);
  EXPECT_THROW(channel.add_faults({f}), std::logic_error);
}

TEST(RadioFault, LinkRoutesFaultsByDirection) {
  hil::harness::RadioChannelConfig config;
  hil::harness::RadioLink link(config, 1, kBytePeriodNs, {});
  hil::v1::Fault up, down, wrong;
  up.set_id(0);
  up.set_kind(hil::v1::Fault::KIND_RADIO_FADE);
  up.set_target("uplink");
  up.set_start_ns(100);
  down = up;
  down.set_id(1);
  down.set_target("downlink");
  down.set_start_ns(50);
  link.add_faults({up, down});
  std::vector<hil::v1::FaultApplied> reports;
  link.take_fault_reports(75, reports);
  ASSERT_EQ(reports.size(), 1u);
  EXPECT_EQ(reports[0].location(), "downlink channel");
  link.take_fault_reports(200, reports);
  ASSERT_EQ(reports.size(), 2u);
  EXPECT_EQ(reports[1].id(), 0u);
  wrong = up;
  wrong.set_kind(hil::v1::Fault::KIND_SENSOR_STUCK_AT);
  hil::harness::RadioLink other(config, 1, kBytePeriodNs, {});
  EXPECT_THROW(other.add_faults({wrong}), std::invalid_argument);
}

}  // namespace
