// The radio channel between the device's modem and the PC (docs/radio-channel.md): independent bit errors,
// Gilbert–Elliott bursts, fades, false bytes while idle, latency and jitter, for one direction of the link.
// Every draw comes from seeded streams of the channel's own, and the channel keeps its own truth: what it did
// to every byte, per packet as the sender framed it, for the run's accounting and the capture's comments.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "hil/device/rng.hpp"
#include "hil/v1/frames.pb.h"

namespace hil::harness {

enum class LinkDirection { uplink, downlink };

// A window of virtual time in which the link loses every byte.
struct Fade {
  int64_t start_ns = 0;
  int64_t end_ns = 0;  // exclusive
};

// Two-state burst model: the state changes before each data bit; a bit is in error with the state's BER.
struct GilbertElliott {
  bool enabled = false;
  double p_good_to_bad = 0;  // per bit
  double p_bad_to_good = 1;  // per bit
  double ber_good = 0;
  double ber_bad = 0;
};

// The impairments of one direction; all zero: the bytes pass unchanged and at once.
struct LinkImpairments {
  double bit_error_rate = 0;          // independent errors, per data bit
  GilbertElliott gilbert_elliott;
  std::vector<Fade> fades;            // in start order, not overlapping
  double false_bytes_per_s = 0;       // noise bytes while the air is idle (Poisson)
  int64_t latency_ns = 0;             // air to receiver
  int64_t jitter_ns = 0;              // extra delay per burst, uniform in [0, jitter_ns]

  bool any() const;
};

// A fault of one direction (docs/fault-injection.md, "radio"): an impairment active only within its
// window, drawing from its own stream (Rng::for_stream(draw_seed, 0)), on top of the link's impairments.
struct ChannelFault {
  enum class Kind { bit_errors, burst_errors, fade };
  Kind kind = Kind::bit_errors;
  uint32_t id = 0;                  // the scenario's fault id
  int64_t start_ns = 0;
  int64_t duration_ns = 0;          // 0: to the end of the run
  int64_t period_ns = 0;            // intermittent: active for duty · period at the start of each period
  double duty = 1;
  double bit_error_rate = 0;        // bit_errors
  GilbertElliott burst;             // burst_errors (enabled; ber_good 0); the chain restarts in G at each activation
  uint64_t draw_seed = 0;

  // The contract's window (every node the same): t >= start, before start + duration (if any), and within
  // the first duty · period of its period (if any).
  bool active_at(int64_t t_ns) const;
  // The end of its last activation (exclusive) and how many activations it has; end -1 when it never ends.
  std::pair<int64_t, uint64_t> last_activation_end() const;
};

// What a fault did, counted by the channel.
struct ChannelFaultTruth {
  uint32_t id = 0;
  uint64_t bits_in_window = 0;      // data bits sent while it was active
  uint64_t bits_flipped = 0;        // by its own draws
  uint64_t bytes_dropped = 0;       // by its fade
  int64_t first_effect_ns = -1;     // air time of the first and last byte it flipped or dropped; -1: none
  int64_t last_effect_ns = -1;
};

struct RadioChannelConfig {
  LinkImpairments uplink, downlink;
};

// The random streams of a direction (docs/radio-channel.md, "Random streams").
inline constexpr uint64_t kUplinkChannelStreams = 0x52414455504C0000ull;    // "RADUPL"
inline constexpr uint64_t kDownlinkChannelStreams = 0x524144444E4C0000ull;  // "RADDNL"
enum class ChannelStream : uint64_t { bit_errors = 0, gilbert_elliott = 1, false_bytes = 2, jitter = 3 };

// One block of a capture: the bytes of one sent packet (or run of bytes that belong to no packet), as sent
// or as received, or false bytes. Comment empty: the channel did not touch it.
struct CaptureBlock {
  bool received = false;   // false: as sent on the air
  int64_t t_ns = 0;        // first byte: on the air (sent) or at the receiver (received)
  std::vector<uint8_t> bytes;
  std::string comment;
};

// The channel's own count of what it did, per direction.
struct ChannelTruth {
  uint64_t bytes_sent = 0, bits_sent = 0;      // data bits, 8 per byte
  uint64_t bytes_delivered = 0;                // sent bytes that reached the receiver (corrupted or not)
  uint64_t bytes_dropped = 0;                  // lost in fades
  uint64_t bytes_in_flight = 0;                // still on their way when the run ended
  uint64_t bytes_corrupted = 0, bits_flipped = 0;
  uint64_t false_bytes = 0;
  uint64_t packets_sent = 0;                   // packets as the sender framed them
  uint64_t packets_intact = 0, packets_corrupt = 0, packets_lost_whole = 0, packets_in_flight = 0;
  uint64_t other_blocks = 0, other_bytes = 0;  // sent bytes that belong to no packet
  uint64_t ge_bits_bad = 0, ge_bursts = 0;     // Gilbert–Elliott: bits sent in the bad state, entries into it
  std::vector<uint64_t> bytes_dropped_by_fade;
  // Every delivered byte is in the received stream at a known offset: the intact packets' offsets let the
  // run check, packet by packet, that its receiver accepted exactly them.
  uint64_t received_stream_bytes = 0;
};

class RadioChannel {
 public:
  using BlockSink = std::function<void(const CaptureBlock&)>;
  // An intact packet delivered at this offset of the received stream, `bytes` long.
  using IntactSink = std::function<void(uint64_t received_offset, uint64_t bytes)>;

  // Throws std::invalid_argument for parameters out of range (probabilities outside [0, 1], fades that
  // overlap or end before they start, negative delays or rates).
  // byte_period_ns: one byte on the air (false bytes take as long).
  RadioChannel(LinkDirection direction, const LinkImpairments& impairments, uint64_t seed, int64_t byte_period_ns);

  // Where decided capture blocks and intact packets go (either may be empty).
  void set_sinks(BlockSink blocks, IntactSink intact);
  // Called with (bad, bits) at each end of a Gilbert–Elliott sojourn, for the model's tests.
  void set_sojourn_observer(std::function<void(bool bad, uint64_t bits)> observer);

  // Adds the faults of this direction; before the first send (throws std::invalid_argument for parameters
  // out of range, std::logic_error after a send).
  void add_faults(const std::vector<ChannelFault>& faults);
  // The confirmations due by t_ns (applied at a fault's start, ended at its last activation's end), in
  // time order; each reported once.
  void take_fault_reports(int64_t t_ns, std::vector<hil::v1::FaultApplied>& out);
  const std::vector<ChannelFaultTruth>& fault_truth() const { return fault_truth_; }
  const std::vector<ChannelFault>& faults() const { return faults_; }

  // Takes the next sent chunk; chunks come in air-time order.
  void send(const hil::v1::RadioChunk& chunk);

  // No sent byte will start before t_ns: false bytes up to t_ns are drawn, and the received bytes that reach
  // the receiver before t_ns are appended to `out`.
  void advance(int64_t t_ns, google::protobuf::RepeatedPtrField<hil::v1::RadioChunk>& out);

  // End of the run at t_ns. deliver_rest: every byte still on its way is appended to `out` (the PC keeps
  // listening); otherwise those bytes are counted in flight. Every block is then decided.
  void finish(int64_t t_ns, bool deliver_rest, google::protobuf::RepeatedPtrField<hil::v1::RadioChunk>& out);

  const ChannelTruth& truth() const { return truth_; }
  const LinkImpairments& impairments() const { return impairments_; }
  LinkDirection direction() const { return direction_; }

 private:
  struct AirByte {
    bool sent = true;          // false: a false byte
    uint8_t value_sent = 0;
    uint8_t value_received = 0;
    int fade = 0;              // 1-based fade that dropped it; -(k + 1): fault k's fade; 0: not dropped
    bool in_flight = false;
    int64_t t_air_ns = 0;
    int64_t t_received_ns = 0;
  };
  struct Block {
    uint64_t first_pos = 0, end_pos = 0;  // air positions [first, end): its sent bytes and false bytes among them
    bool packet = false;
  };

  void draw_false_bytes(int64_t until_ns);
  void add_false_byte(int64_t t_ns);
  uint8_t flip_mask();
  uint8_t fault_mask(int64_t t_ns, int& faded_by);
  void note_fault_effect(size_t fault, int64_t t_ns);
  std::string fade_name(int fade) const;
  int64_t deliver_at(int64_t nominal_ns);
  void frame(bool end_of_stream);
  void decide(uint64_t first_sent, uint64_t end_sent, bool packet);
  uint8_t sent_value(uint64_t sent_index) const;
  void release(int64_t before_ns, bool all, google::protobuf::RepeatedPtrField<hil::v1::RadioChunk>& out);
  void emit_ready_blocks(bool end_of_stream);
  void emit_false_bytes(uint64_t end_pos);
  void emit_block(const Block& block);

  LinkDirection direction_;
  LinkImpairments impairments_;
  bool pass_through_;
  hil::device::Rng bit_rng_, ge_rng_, noise_rng_, jitter_rng_;
  BlockSink block_sink_;
  IntactSink intact_sink_;
  std::function<void(bool, uint64_t)> sojourn_observer_;

  int64_t byte_period_ns_ = 0;   // of the last sent chunk: false bytes take as long
  int64_t air_free_ns_ = INT64_MIN;  // end of the last sent byte on the air
  int64_t burst_delay_ns_ = 0;
  int64_t receiver_free_ns_ = INT64_MIN;  // end of the last byte handed to the receiver
  int64_t next_false_byte_ns_ = -1;       // -1: not drawn yet
  bool ge_bad_ = false;
  uint64_t ge_sojourn_bits_ = 0;
  size_t fade_cursor_ = 0;

  // Air bytes in air order, from the oldest whose block is not yet written; air_base_ counts those gone.
  std::deque<AirByte> air_;
  uint64_t air_base_ = 0;
  uint64_t sent_count_ = 0;          // sent bytes so far
  std::deque<uint64_t> sent_pos_;    // air positions of the sent bytes not yet in a decided block
  uint64_t sent_pos_base_ = 0;       // sent index of sent_pos_.front()
  uint64_t scan_ = 0;                // framer: next sent index to look at
  uint64_t loose_first_ = 0;         // first sent index of the run of bytes that belong to no packet
  std::vector<hil::v1::RadioChunk> passed_;  // pass-through: the sent chunks, handed on unchanged
  std::deque<Block> decided_;
  uint64_t released_ = 0;            // absolute air positions handed to the receiver (or given up)
  uint64_t received_offset_ = 0;
  ChannelTruth truth_;
  // Faults: their own streams, the Gilbert–Elliott state and activation of each, what they did, what is reported.
  std::vector<ChannelFault> faults_;
  std::vector<hil::device::Rng> fault_rngs_;
  std::vector<bool> fault_ge_bad_;
  std::vector<int64_t> fault_activation_;
  std::vector<ChannelFaultTruth> fault_truth_;
  std::vector<int> fault_reported_;  // 0 nothing, 1 applied, 2 ended
  std::vector<uint8_t> fault_masks_; // each fault's flips of the byte being sent
};

// "bits 131, 133 flipped"-style list of the set bits of masks, bit n = byte n / 8, bit n % 8 from the least
// significant (the order a UART sends them); at most `limit` listed, then "and N more".
std::string flipped_bits_text(const std::vector<std::pair<uint64_t, uint8_t>>& masks, size_t limit = 24);

}  // namespace hil::harness
