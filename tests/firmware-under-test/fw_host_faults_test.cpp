// The host HAL's injected faults (docs/fault-injection.md, "Power, clock and memory"), at node level:
// the real firmware on the real host HAL over an inproc lockstep link, with this test as the harness and
// a device that delivers timer-triggered scans the way the device node times them. The firmware's UART
// bytes are read with the harness's decoder.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>

#include "hil/firmware_host/fault_injector.hpp"
#include "hil/firmware_host/firmware_ram.hpp"
#include "hil/firmware_host/hal_host.hpp"
#include "decoded_uplink.hpp"
#include "hil/radio/decoder.hpp"
#include "hil/transport/link.hpp"

#include "hil/radio/receiver.hpp"

extern "C" {
#include "fw_fault_flags.h"
#include "fw_nvm.h"
#include "fw_packet.h"
#include "hal.h"
}

namespace {

using hil::v1::Fault;
using hil::v1::FirmwareReset;
using namespace std::chrono_literals;

constexpr int64_t kMs = 1'000'000;
constexpr int64_t kQuantumNs = 10 * kMs;
constexpr int64_t kConversionNs = 100'000;  // trigger to end of scan

struct NodeRun {
  hil::v1::Ready ready;
  std::vector<hil::v1::FirmwareOutput> outputs;
  std::vector<uint8_t> uart;
  std::vector<hil::v1::FirmwareReset> resets;
  std::vector<hil::v1::FaultApplied> applied;
  std::vector<hil::v1::AdcConfig> adc_configs;
  uint64_t rx_overrun_bytes = 0;
  std::vector<int64_t> scan_done_ns;  // every scan the device delivered
};

Fault fault(uint32_t id, Fault::Kind kind, const std::string& target, int64_t start_ns) {
  Fault f;
  f.set_id(id);
  f.set_kind(kind);
  f.set_target(target);
  f.set_start_ns(start_ns);
  return f;
}

// Runs the firmware node for `duration_ns` with the given faults; the device triggers a scan every
// period after each AdcConfig, as the device node does.
// Downlink bytes: (time of the first byte, bytes), delivered in the quantum that holds that time.
using Downlink = std::vector<std::pair<int64_t, std::vector<uint8_t>>>;

NodeRun run_node(const std::vector<Fault>& faults, int64_t duration_ns, const std::string& nvm_file = "",
                 const Downlink& downlink = {}) {
  hil::transport::Context context;
  auto link = hil::transport::Link::listen(context, hil::transport::Kind::inproc, "firmware", nullptr);
  const std::string endpoint = link.endpoint();
  std::thread node([&context, endpoint] {
    hil::firmware_host::attach(hil::transport::Link::connect(context, endpoint), "firmware");
    hil::firmware_host::run_firmware();
  });
  auto receive = [&link]() {
    auto frame = link.receive(20s);
    if (!frame) throw std::runtime_error("the firmware node did not answer");
    if (frame->has_error()) throw std::runtime_error("firmware node error: " + frame->error().what());
    return *frame;
  };
  NodeRun run;
  try {
    EXPECT_TRUE(receive().has_hello());
    hil::v1::Frame ack;
    ack.mutable_hello_ack()->set_protocol_version(hil::v1::PROTOCOL_VERSION_CURRENT);
    ack.mutable_hello_ack()->set_accepted(true);
    link.send(ack);
    hil::v1::Frame configure;
    auto* config = configure.mutable_configure()->mutable_firmware();
    config->set_uart_baud(57600);
    config->set_adc_channels(7);
    config->set_battery_mv(3700);
    config->set_nvm_file(nvm_file);
    for (const auto& f : faults) *configure.mutable_configure()->add_injected_faults() = f;
    link.send(configure);
    const auto ready = receive();
    EXPECT_TRUE(ready.has_ready());
    run.ready = ready.ready();
    bool adc_on = false;
    int64_t period_ns = 0;
    int64_t next_trigger_ns = 0;
    auto take = [&](const hil::v1::FirmwareOutput& out, int64_t t_begin_ns) {
      for (const auto& c : out.uart()) run.uart.insert(run.uart.end(), c.data().begin(), c.data().end());
      for (const auto& r : out.resets()) run.resets.push_back(r);
      for (const auto& a : out.faults_applied()) run.applied.push_back(a);
      run.rx_overrun_bytes += out.uart_rx_overrun_bytes();
      for (const auto& c : out.adc_config()) {
        run.adc_configs.push_back(c);
        adc_on = c.enabled();
        if (!adc_on) continue;
        period_ns = c.scan_period_ns();
        next_trigger_ns = c.t_ns() + period_ns;
        if (next_trigger_ns < t_begin_ns) next_trigger_ns += (t_begin_ns - next_trigger_ns + period_ns - 1) / period_ns * period_ns;
      }
    };
    take(run.ready.boot(), 0);
    uint32_t scan_index = 0;
    for (int64_t t = 0; t < duration_ns; t += kQuantumNs) {
      hil::v1::Frame step;
      auto* s = step.mutable_firmware_step();
      s->set_t_begin_ns(t);
      s->set_t_end_ns(t + kQuantumNs);
      while (adc_on && next_trigger_ns + kConversionNs < t + kQuantumNs) {
        if (next_trigger_ns + kConversionNs >= t) {
          auto* scan = s->add_scans();
          scan->set_trigger_t_ns(next_trigger_ns);
          scan->set_done_t_ns(next_trigger_ns + kConversionNs);
          run.scan_done_ns.push_back(scan->done_t_ns());
          for (uint32_t c = 0; c < 7; ++c) scan->add_codes(2048 + (scan_index + c) % 3);  // alive, mid scale
          ++scan_index;
        }
        next_trigger_ns += period_ns;
      }
      for (const auto& [first_ns, bytes] : downlink) {
        if (first_ns < t || first_ns >= t + kQuantumNs) continue;
        auto* chunk = s->add_uart_rx();
        chunk->set_t_first_byte_ns(first_ns);
        chunk->set_data(std::string(bytes.begin(), bytes.end()));
      }
      link.send(step);
      const auto out = receive();
      EXPECT_TRUE(out.has_firmware_output());
      run.outputs.push_back(out.firmware_output());
      take(out.firmware_output(), t + kQuantumNs);
    }
    hil::v1::Frame stop;
    stop.mutable_stop()->set_reason("end");
    link.send(stop);
    EXPECT_TRUE(receive().has_stopped());
  } catch (...) {
    context.shutdown();
    node.join();
    throw;
  }
  node.join();
  return run;
}

using Decoded = hil::test::DecodedUplink;
constexpr auto decode = &hil::test::decode_uplink;

const hil::v1::FaultApplied* applied_of(const NodeRun& run, uint32_t id, bool ended) {
  for (const auto& a : run.applied) {
    if (a.id() == id && a.ended() == ended) return &a;
  }
  return nullptr;
}

std::filesystem::path scratch_file(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("hil-fw-faults-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir / name;
}

TEST(FwHostFaults, ABrownOutResetsWithItsCauseAndTheRamIsLost) {
  Fault brown_out = fault(0, Fault::KIND_BROWN_OUT, "mcu", 1000 * kMs + 50'000);
  brown_out.set_duration_ns(20 * kMs);
  const NodeRun run = run_node({brown_out}, 2000 * kMs);
  ASSERT_EQ(run.ready.rejected_faults_size(), 0);
  ASSERT_EQ(run.resets.size(), 1u);
  EXPECT_EQ(run.resets[0].cause(), FirmwareReset::CAUSE_BROWN_OUT);
  EXPECT_EQ(run.resets[0].t_ns(), 1020 * kMs + 50'000) << "boots when the supply returns";
  const auto* on = applied_of(run, 0, false);
  const auto* off = applied_of(run, 0, true);
  ASSERT_NE(on, nullptr);
  ASSERT_NE(off, nullptr);
  EXPECT_EQ(on->t_ns(), 1000 * kMs + 50'000) << "exactly at its start, between two events";
  EXPECT_EQ(off->t_ns(), 1020 * kMs + 50'000);
  EXPECT_EQ(off->activations(), 1u);
  // The ADC timer stops with the MCU.
  bool stopped = false;
  for (const auto& c : run.adc_configs) stopped = stopped || (!c.enabled() && c.t_ns() == on->t_ns());
  EXPECT_TRUE(stopped);
  // No UART byte starts while the MCU is held in reset.
  for (const auto& out : run.outputs) {
    for (const auto& c : out.uart()) EXPECT_FALSE(c.t_first_byte_ns() >= on->t_ns() && c.t_first_byte_ns() < off->t_ns());
  }
  const Decoded d = decode(run.uart);
  ASSERT_EQ(d.boot_markers.size(), 2u);
  EXPECT_EQ(d.boot_markers[1].reset_cause, HAL_RESET_BROWN_OUT);
  EXPECT_EQ(d.boot_markers[1].reset_cause, 3);
  EXPECT_EQ(d.boot_markers[1].resets, 0u) << "the reset count lived in retained RAM, lost with the supply";
  EXPECT_EQ(d.boot_sequences[1], 0u) << "the sequence numbering restarts as after a power-up";
  EXPECT_EQ(d.counters.crc_rejected, 0u);
  EXPECT_EQ(hil::harness::reset_cause_name(3), "brown_out");
}

TEST(FwHostFaults, AnIntermittentBrownOutBootsOncePerActivation) {
  Fault brown_out = fault(0, Fault::KIND_BROWN_OUT, "mcu", 500 * kMs);
  brown_out.set_period_ns(400 * kMs);
  brown_out.set_duty(0.0025);  // 1 ms of every 400 ms
  brown_out.set_duration_ns(800 * kMs);
  const NodeRun run = run_node({brown_out}, 1500 * kMs);
  ASSERT_EQ(run.resets.size(), 2u) << "an intermittent brown-out: one boot per activation";
  EXPECT_EQ(run.resets[0].t_ns(), 501 * kMs);
  EXPECT_EQ(run.resets[1].t_ns(), 901 * kMs);
  const auto* off = applied_of(run, 0, true);
  ASSERT_NE(off, nullptr);
  EXPECT_EQ(off->activations(), 2u);
  EXPECT_EQ(off->t_ns(), 901 * kMs);
}

TEST(FwHostFaults, RestoringThePowerOnRamZeroesTheBssObjects) {
  const auto ram = hil::firmware_host::FirmwareRam::of_this_process();
  std::string error;
  const auto head = ram.resolve("scan_ring_head", &error);
  ASSERT_EQ(head.size(), 1u) << error;
  EXPECT_EQ(head[0]->file, "fw_main.c");
  EXPECT_TRUE(head[0]->in_bss);
  EXPECT_EQ(head[0]->size_bytes, 4u);
  std::memset(head[0]->address, 0x5A, head[0]->size_bytes);
  ram.restore_power_on();
  EXPECT_EQ(std::memcmp(head[0]->address, "\0\0\0\0", 4), 0);
  EXPECT_FALSE(ram.resolve("firmware.bss", &error).empty());
  EXPECT_GE(hil::firmware_host::target_bytes(ram.resolve("firmware.ram", &error)),
            hil::firmware_host::target_bytes(ram.resolve("firmware.bss", &error)));
}

TEST(FwHostFaults, ARunStartsFromThePowerOnRamWhateverTheRunBeforeLeftInIt) {
  run_node({}, 20 * kMs);  // this process has run the firmware: its RAM is no longer the loader's
  const auto& ram = hil::firmware_host::FirmwareRam::this_process();
  for (const auto& o : ram.objects()) std::memset(o.address, 0xA5, o.size_bytes);
  // Slot 0's padding between its codes and its time: no field, so no reset of the firmware writes it.
  static_assert(offsetof(fw_scan_t, t_ns) > sizeof(fw_scan_t::codes), "fw_scan_t has padding after its codes");
  Fault flip = fault(0, Fault::KIND_RAM_BIT_FLIP, "scan_ring", 1 * kMs);
  flip.set_offset(offsetof(fw_scan_t, t_ns) - 1);
  flip.set_bit(0);
  const NodeRun run = run_node({flip}, 20 * kMs);
  const auto* on = applied_of(run, 0, false);
  ASSERT_NE(on, nullptr);
  EXPECT_EQ(on->old_value(), 0u) << "the byte a fresh process would hold at power-on";
  EXPECT_EQ(on->new_value(), 1u);
}

TEST(FwHostFaults, ABatterySagShowsInTheStatusPacketsBatteryField) {
  Fault sag = fault(0, Fault::KIND_BATTERY_SAG, "mcu", 1500 * kMs);
  sag.set_duration_ns(1000 * kMs);
  sag.set_value(0.5);
  const NodeRun run = run_node({sag}, 3500 * kMs);
  const Decoded d = decode(run.uart);
  ASSERT_EQ(d.statuses.size(), 3u);  // at 1, 2 and 3 s
  EXPECT_EQ(d.statuses[0].battery_mv, 3700u);
  EXPECT_EQ(d.statuses[1].battery_mv, 3200u);
  EXPECT_EQ(d.statuses[2].battery_mv, 3700u);
  const auto* on = applied_of(run, 0, false);
  ASSERT_NE(on, nullptr);
  EXPECT_EQ(on->t_ns(), 1500 * kMs);
  EXPECT_EQ(on->old_value(), 3700);
  EXPECT_EQ(on->new_value(), 3200);
  ASSERT_NE(applied_of(run, 0, true), nullptr);
  EXPECT_EQ(applied_of(run, 0, true)->t_ns(), 2500 * kMs);
}

TEST(FwHostFaults, AnOscillatorDriftChangesTheScanPeriodTheDeviceIsAskedForByItsPpm) {
  Fault drift = fault(0, Fault::KIND_OSCILLATOR_DRIFT, "mcu", 500 * kMs + 1234);
  drift.set_value(100.0);  // ppm: the MCU's clock runs fast
  const NodeRun run = run_node({drift}, 1500 * kMs);
  ASSERT_NE(applied_of(run, 0, false), nullptr);
  std::vector<int64_t> periods;
  for (const auto& c : run.adc_configs) {
    if (c.enabled()) periods.push_back(c.scan_period_ns());
  }
  ASSERT_EQ(periods.size(), 2u);
  EXPECT_EQ(periods[0], 5'000'000);
  // 5 ms of the MCU's clock last 5 ms / (1 + 100e-6) of true time.
  EXPECT_EQ(periods[1], std::llround(5e6 / (1.0 + 100e-6)));
  EXPECT_EQ(periods[1], 4'999'500);
  // The firmware's own time runs fast too: the status packet sent at the 200th scan's end T carries the
  // MCU's time then, exact up to the drift's start S and 100 ppm fast after it.
  const Decoded d = decode(run.uart);
  ASSERT_FALSE(d.statuses.empty());
  EXPECT_EQ(d.counters.crc_rejected, 0u) << "100 ppm is far within an 8N1 receiver's tolerance";
  const int64_t s_ns = 500 * kMs + 1234;
  const int64_t t_ns = run.scan_done_ns.at(199);
  const int64_t local_ns = t_ns + (t_ns - s_ns) / 10000;
  const auto status = std::find_if(d.packets.begin(), d.packets.end(), [](const auto& p) {
    return p.type == hil::harness::RadioPacketType::status && p.sequence > 0;
  });
  ASSERT_NE(status, d.packets.end());
  EXPECT_EQ(status->device_time_us, local_ns / 1000);
  EXPECT_GT(local_ns / 1000, t_ns / 1000) << "ahead of true time";
}

TEST(FwHostFaults, TheWatchdogTimeoutIsCountedInTheDriftedClock) {
  // The watchdog self-test (0xE, key 0x5A) hangs the main loop; the last kick was at the last scan before
  // the command's last byte, and the 100 ms of the MCU's clock running 2 % fast expire 100 / 1.02 ms later.
  Fault drift = fault(0, Fault::KIND_OSCILLATOR_DRIFT, "mcu", 100 * kMs);
  drift.set_value(20000.0);
  const auto command = hil::harness::encode_command(0xE, 1, std::vector<uint8_t>{0x5A});
  const int64_t sent_ns = 600 * kMs + 1000;
  const NodeRun run = run_node({drift}, 900 * kMs, "", Downlink{{sent_ns, command}});
  ASSERT_EQ(run.resets.size(), 1u);
  EXPECT_EQ(run.resets[0].cause(), FirmwareReset::CAUSE_WATCHDOG);
  const int64_t last_byte_ns = sent_ns + static_cast<int64_t>(command.size()) * 10 * 1'000'000'000 / 57600;
  int64_t last_kick_ns = 0;
  for (int64_t done : run.scan_done_ns) {
    if (done <= last_byte_ns) last_kick_ns = done;
  }
  const double expected_ns = 100e6 / 1.02;
  EXPECT_NEAR(static_cast<double>(run.resets[0].t_ns() - last_kick_ns), expected_ns, 2.0);
}

TEST(FwHostFaults, TheMcuClockStaysContinuousAndRoundTrips) {
  hil::firmware_host::McuClock clock;
  EXPECT_EQ(clock.to_local(123456789), 123456789);
  clock.set_offset(1'000'000'000, 100'000'000);  // +100 ppm in ppt
  EXPECT_EQ(clock.to_local(1'000'000'000), 1'000'000'000);
  EXPECT_EQ(clock.to_local(2'000'000'000), 2'000'100'000);
  for (int64_t local : {1'000'000'000LL, 1'500'000'001LL, 2'000'100'000LL}) {
    const int64_t t = clock.to_true(local);
    EXPECT_GE(clock.to_local(t), local);
    EXPECT_LT(clock.to_local(t - 1), local);
  }
  clock.set_offset(2'000'000'000, 0);
  EXPECT_EQ(clock.to_local(3'000'000'000), 3'000'100'000) << "the offset gained stays";
}

TEST(FwHostFaults, UartBytesSurviveAClockOffsetWithinTheEightN1ToleranceAndAreGarbledBeyond) {
  using hil::firmware_host::uart_byte_as_received;
  const int64_t tolerance_ppt = 1'000'000'000'000 / 19;
  int garbled_within = 0;
  int garbled_beyond = 0;
  for (int b = 0; b < 256; ++b) {
    const auto byte = static_cast<uint8_t>(b);
    garbled_within += uart_byte_as_received(byte, tolerance_ppt - 1) != byte;
    garbled_within += uart_byte_as_received(byte, -(tolerance_ppt - 1)) != byte;
    garbled_beyond += uart_byte_as_received(byte, 70'000'000'000) != byte;  // +7 %
  }
  EXPECT_EQ(garbled_within, 0);
  // +7 %: data bit 6 is sampled in bit 7 and bit 7 in the stop bit, so only bytes 0b11xxxxxx come through.
  EXPECT_EQ(garbled_beyond, 192);
  EXPECT_FALSE(hil::firmware_host::uart_offset_beyond_8n1_tolerance(tolerance_ppt - 1));
  EXPECT_TRUE(hil::firmware_host::uart_offset_beyond_8n1_tolerance(tolerance_ppt));
  // In the loop: at +7 % the modem receives garbage, the receiver rejects it.
  Fault drift = fault(0, Fault::KIND_OSCILLATOR_DRIFT, "mcu", 0);
  drift.set_value(70000.0);
  const NodeRun run = run_node({drift}, 300 * kMs);
  const Decoded d = decode(run.uart);
  EXPECT_GT(run.uart.size(), 500u);
  EXPECT_EQ(d.packets.size(), 0u) << "the sync word's second byte 0x90 does not survive";
  // At +5 % (within 1/19) the same traffic arrives whole.
  drift.set_value(50000.0);
  const Decoded within = decode(run_node({drift}, 300 * kMs).uart);
  EXPECT_GT(within.packets.size(), 10u);
  EXPECT_EQ(within.counters.crc_rejected + within.counters.bytes_skipped, 0u);
}

TEST(FwHostFaults, ARamFlipInThePacketQueueShowsACrcRejectAtTheReceiver) {
  // The status packet at the 200th scan (done at 1000.1 ms) waits in the queue behind the UART's FIFO:
  // 59 + 50 · 57 + 59 = 2968 bytes pushed so far, the ring holds 1024, so its bytes are at 2909 ... 2967
  // mod 1024 = 861 ... 919. Byte 900 is in it and not yet sent 0.1 ms later.
  Fault flip = fault(0, Fault::KIND_RAM_BIT_FLIP, "tx_queue", 1000 * kMs + 200'000);
  flip.set_offset(900);
  flip.set_bit(3);
  const NodeRun run = run_node({flip}, 1500 * kMs);
  ASSERT_EQ(run.ready.rejected_faults_size(), 0) << run.ready.rejected_faults(0).reason();
  const auto* on = applied_of(run, 0, false);
  ASSERT_NE(on, nullptr);
  EXPECT_EQ(on->location(), "tx_queue+900 bit 3");
  EXPECT_EQ(on->new_value(), on->old_value() ^ 0x08);
  EXPECT_EQ(on->t_ns(), 1000 * kMs + 200'000);
  const Decoded d = decode(run.uart);
  EXPECT_EQ(d.counters.crc_rejected, 1u);
  EXPECT_EQ(d.statuses.size(), 0u) << "the one status packet is the one rejected";
}

std::vector<uint8_t> nominal_image() {
  fw_nvm_contents_t contents;
  fw_nvm_nominal(&contents);
  std::vector<uint8_t> image(FW_NVM_IMAGE_BYTES);
  EXPECT_EQ(fw_nvm_serialise(&contents, image.data(), image.size()), static_cast<int>(FW_NVM_IMAGE_BYTES));
  image.resize(1024, 0xFF);
  return image;
}

TEST(FwHostFaults, AnNvmFlipPersistsAndTheNextBootReportsTheImageInvalid) {
  const auto path = scratch_file("nvm_flip.bin");
  const auto image = nominal_image();
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(image.data()), static_cast<std::streamsize>(image.size()));
    ASSERT_TRUE(out.good());
  }
  Fault flip = fault(0, Fault::KIND_NVM_BIT_FLIP, "nvm", 300 * kMs);
  flip.set_offset(150);
  flip.set_bit(0);
  Fault brown_out = fault(1, Fault::KIND_BROWN_OUT, "mcu", 1200 * kMs);
  brown_out.set_duration_ns(5 * kMs);
  const NodeRun run = run_node({flip, brown_out}, 2400 * kMs, path.string());
  const auto* on = applied_of(run, 0, false);
  ASSERT_NE(on, nullptr);
  EXPECT_EQ(on->location(), "nvm+150 bit 0");
  EXPECT_EQ(on->old_value(), image[150]);
  const Decoded d = decode(run.uart);
  ASSERT_EQ(d.boot_markers.size(), 2u);
  EXPECT_EQ(d.boot_markers[0].fault_flags & FW_FAULT_NVM_INVALID, 0u);
  ASSERT_GE(d.statuses.size(), 1u);
  EXPECT_EQ(d.statuses[0].fault_flags & FW_FAULT_NVM_INVALID, 0u) << "the firmware runs on the image it read at boot";
  EXPECT_NE(d.boot_markers[1].fault_flags & FW_FAULT_NVM_INVALID, 0u) << "the next boot reads the flipped image";
  std::ifstream in(path, std::ios::binary);
  std::vector<uint8_t> stored((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_EQ(stored.size(), 1024u);
  EXPECT_EQ(stored[150], image[150] ^ 0x01) << "written through to the NVM file";
  std::filesystem::remove_all(path.parent_path());
}

TEST(FwHostFaults, FaultsItCannotApplyAreRejectedInReadyAndOthersKindsIgnored) {
  Fault unknown = fault(0, Fault::KIND_RAM_BIT_FLIP, "no_such_symbol", 100 * kMs);
  Fault outside = fault(1, Fault::KIND_RAM_BIT_FLIP, "scan_ring_head", 100 * kMs);
  outside.set_offset(4);  // a uint32_t
  Fault bad_bit = fault(2, Fault::KIND_NVM_BIT_FLIP, "nvm", 100 * kMs);
  bad_bit.set_bit(8);
  Fault bad_target = fault(3, Fault::KIND_BROWN_OUT, "gyro_y", 100 * kMs);
  Fault device_kind = fault(4, Fault::KIND_SENSOR_STUCK_AT, "gyro_y", 100 * kMs);  // the device's
  Fault nvm_outside = fault(5, Fault::KIND_NVM_BYTE_WRITE, "nvm", 100 * kMs);
  nvm_outside.set_offset(1024);
  const NodeRun run = run_node({unknown, outside, bad_bit, bad_target, device_kind, nvm_outside}, 200 * kMs);
  ASSERT_EQ(run.ready.rejected_faults_size(), 5);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(run.ready.rejected_faults(i).id(), static_cast<uint32_t>(i < 4 ? i : 5));
  EXPECT_NE(run.ready.rejected_faults(0).reason().find("no_such_symbol"), std::string::npos);
  EXPECT_NE(run.ready.rejected_faults(1).reason().find("outside"), std::string::npos);
  EXPECT_TRUE(run.applied.empty());
}

TEST(FwHostFaults, TheSameSeedDrawsTheSameOffsetAndBit) {
  auto drawn = [](uint64_t seed) {
    Fault flip = fault(0, Fault::KIND_RAM_BIT_FLIP, "firmware.bss", 50 * kMs);
    flip.set_offset(-1);
    flip.set_draw_seed(seed);
    const NodeRun run = run_node({flip}, 100 * kMs);
    const auto* on = applied_of(run, 0, false);
    return on == nullptr ? std::string("none") : on->location();
  };
  const std::string first = drawn(42);
  EXPECT_NE(first, "none");
  EXPECT_EQ(drawn(42), first);
  EXPECT_NE(drawn(43), first);
  const auto a = hil::firmware_host::draw_bit(42, 1000);
  const auto b = hil::firmware_host::draw_bit(42, 1000);
  EXPECT_EQ(a.offset, b.offset);
  EXPECT_EQ(a.bit, b.bit);
  EXPECT_LT(a.offset, 1000);
  EXPECT_LT(a.bit, 8u);
}

TEST(FwHostFaults, ABitGivenBesideADrawnOffsetIsTheBitFlipped) {
  for (uint32_t bit = 0; bit < 8; ++bit) {
    Fault flip = fault(0, Fault::KIND_RAM_BIT_FLIP, "firmware.bss", 50 * kMs);
    flip.set_offset(-1);
    flip.set_draw_seed(42);
    flip.set_bit(bit);
    const NodeRun run = run_node({flip}, 100 * kMs);
    const auto* on = applied_of(run, 0, false);
    ASSERT_NE(on, nullptr);
    EXPECT_EQ(on->location().substr(on->location().find(" bit ")), " bit " + std::to_string(bit)) << on->location();
    EXPECT_EQ(on->new_value() ^ on->old_value(), 1u << bit);
  }
}

TEST(FwHostFaults, TheWindowFollowsTheContract) {
  Fault f = fault(0, Fault::KIND_BATTERY_SAG, "mcu", 100);
  f.set_duration_ns(1000);
  f.set_period_ns(300);
  f.set_duty(0.5);
  const auto fault_active_at = hil::transport::fault_window_active;
  const auto fault_next_toggle_ns = hil::transport::next_fault_window_change_ns;
  EXPECT_FALSE(fault_active_at(f, 99));
  EXPECT_TRUE(fault_active_at(f, 100));
  EXPECT_TRUE(fault_active_at(f, 249));
  EXPECT_FALSE(fault_active_at(f, 250));
  EXPECT_TRUE(fault_active_at(f, 400));
  EXPECT_FALSE(fault_active_at(f, 1100));
  EXPECT_EQ(fault_next_toggle_ns(f, 0), 100);
  EXPECT_EQ(fault_next_toggle_ns(f, 100), 250);
  EXPECT_EQ(fault_next_toggle_ns(f, 250), 400);
  EXPECT_EQ(fault_next_toggle_ns(f, 700), 850);
  EXPECT_EQ(fault_next_toggle_ns(f, 850), 1000);
  EXPECT_EQ(fault_next_toggle_ns(f, 1000), 1100) << "the last activation is cut by the end of the window";
  EXPECT_EQ(fault_next_toggle_ns(f, 1100), hil::firmware_host::kNeverNs);
}

}  // namespace
