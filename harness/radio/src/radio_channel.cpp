#include "hil/radio/radio_channel.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "hil/radio/decoder.hpp"

namespace hil::harness {

bool LinkImpairments::any() const {
  return bit_error_rate > 0 || gilbert_elliott.enabled || !fades.empty() || false_bytes_per_s > 0 || latency_ns > 0 ||
         jitter_ns > 0;
}

namespace {

void check_probability(double p, const char* name) {
  if (!(p >= 0 && p <= 1)) throw std::invalid_argument(std::string(name) + ": must be in [0, 1]");
}

hil::device::Rng stream(uint64_t seed, LinkDirection direction, ChannelStream s) {
  const uint64_t base = direction == LinkDirection::uplink ? kUplinkChannelStreams : kDownlinkChannelStreams;
  return hil::device::Rng::for_stream(seed, base + static_cast<uint64_t>(s));
}

std::string range_text(uint64_t first, uint64_t last) {
  return first == last ? "byte " + std::to_string(first) : "bytes " + std::to_string(first) + "-" + std::to_string(last);
}

const char* direction_name(LinkDirection d) { return d == LinkDirection::uplink ? "uplink" : "downlink"; }

std::string number_text(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

}  // namespace

bool ChannelFault::active_at(int64_t t_ns) const {
  if (t_ns < start_ns) return false;
  if (duration_ns > 0 && t_ns - start_ns >= duration_ns) return false;
  if (period_ns > 0) return static_cast<double>((t_ns - start_ns) % period_ns) < duty * static_cast<double>(period_ns);
  return true;
}

std::pair<int64_t, uint64_t> ChannelFault::last_activation_end() const {
  if (duration_ns <= 0) return {-1, 0};
  if (period_ns <= 0) return {start_ns + duration_ns, 1};
  // Offsets r in a period with r < duty · period: the first ceil(duty · period) nanoseconds.
  const auto on_ns = static_cast<int64_t>(std::ceil(duty * static_cast<double>(period_ns)));
  const int64_t last = (duration_ns - 1) / period_ns;
  return {std::min(start_ns + last * period_ns + on_ns, start_ns + duration_ns), static_cast<uint64_t>(last + 1)};
}

std::string flipped_bits_text(const std::vector<std::pair<uint64_t, uint8_t>>& masks, size_t limit) {
  std::string list;
  size_t listed = 0, total = 0;
  for (const auto& [byte, mask] : masks) {
    for (int b = 0; b < 8; ++b) {
      if (!(mask & (1u << b))) continue;
      ++total;
      if (listed == limit) continue;
      list += (listed ? ", " : "") + std::to_string(byte * 8 + static_cast<uint64_t>(b));
      ++listed;
    }
  }
  if (total == 0) return "";
  std::string text = (total == 1 ? "bit " : "bits ") + list;
  if (total > listed) text += " and " + std::to_string(total - listed) + " more";
  return text + " flipped";
}

RadioChannel::RadioChannel(LinkDirection direction, const LinkImpairments& impairments, uint64_t seed,
                           int64_t byte_period_ns)
    : direction_(direction),
      impairments_(impairments),
      pass_through_(!impairments.any()),
      bit_rng_(stream(seed, direction, ChannelStream::bit_errors)),
      ge_rng_(stream(seed, direction, ChannelStream::gilbert_elliott)),
      noise_rng_(stream(seed, direction, ChannelStream::false_bytes)),
      jitter_rng_(stream(seed, direction, ChannelStream::jitter)),
      byte_period_ns_(byte_period_ns) {
  if (byte_period_ns <= 0) throw std::invalid_argument("byte period: must be > 0 ns");
  check_probability(impairments.bit_error_rate, "bit_error_rate");
  const auto& ge = impairments.gilbert_elliott;
  check_probability(ge.p_good_to_bad, "gilbert_elliott.p_good_to_bad");
  check_probability(ge.p_bad_to_good, "gilbert_elliott.p_bad_to_good");
  check_probability(ge.ber_good, "gilbert_elliott.ber_good");
  check_probability(ge.ber_bad, "gilbert_elliott.ber_bad");
  if (ge.enabled && ge.p_bad_to_good <= 0) throw std::invalid_argument("gilbert_elliott.p_bad_to_good: must be > 0");
  if (!(impairments.false_bytes_per_s >= 0) || !std::isfinite(impairments.false_bytes_per_s)) {
    throw std::invalid_argument("false_bytes_per_s: must be >= 0");
  }
  if (impairments.latency_ns < 0) throw std::invalid_argument("latency_ms: must be >= 0");
  if (impairments.jitter_ns < 0) throw std::invalid_argument("jitter_ms: must be >= 0");
  for (size_t i = 0; i < impairments.fades.size(); ++i) {
    const Fade& f = impairments.fades[i];
    if (f.end_ns <= f.start_ns) throw std::invalid_argument("fades[" + std::to_string(i) + "]: must end after it starts");
    if (i > 0 && f.start_ns < impairments.fades[i - 1].end_ns) {
      throw std::invalid_argument("fades[" + std::to_string(i) + "]: must start after the previous fade ends");
    }
  }
  truth_.bytes_dropped_by_fade.assign(impairments.fades.size(), 0);
}

void RadioChannel::set_sinks(BlockSink blocks, IntactSink intact) {
  block_sink_ = std::move(blocks);
  intact_sink_ = std::move(intact);
}

void RadioChannel::set_sojourn_observer(std::function<void(bool, uint64_t)> observer) {
  sojourn_observer_ = std::move(observer);
}

uint8_t RadioChannel::flip_mask() {
  const auto& ge = impairments_.gilbert_elliott;
  const double ber = impairments_.bit_error_rate;
  uint8_t mask = 0;
  for (int bit = 0; bit < 8; ++bit) {
    bool error = false;
    if (ge.enabled) {
      const double leave = ge_bad_ ? ge.p_bad_to_good : ge.p_good_to_bad;
      if (ge_rng_.uniform() < leave) {
        if (sojourn_observer_) sojourn_observer_(ge_bad_, ge_sojourn_bits_);
        ge_sojourn_bits_ = 0;
        ge_bad_ = !ge_bad_;
        if (ge_bad_) ++truth_.ge_bursts;
      }
      ++ge_sojourn_bits_;
      if (ge_bad_) ++truth_.ge_bits_bad;
      const double p = ge_bad_ ? ge.ber_bad : ge.ber_good;
      error = p > 0 && ge_rng_.uniform() < p;
    }
    if (ber > 0 && bit_rng_.uniform() < ber) error = true;
    if (error) mask = static_cast<uint8_t>(mask | (1u << bit));
  }
  return mask;
}

int64_t RadioChannel::deliver_at(int64_t nominal_ns) {
  // The receiver gets the bytes in air order, one byte time each: a late burst pushes what follows.
  const int64_t t = std::max(nominal_ns, receiver_free_ns_);
  receiver_free_ns_ = t + byte_period_ns_;
  return t;
}

void RadioChannel::add_false_byte(int64_t t_ns) {
  AirByte b;
  b.sent = false;
  b.value_received = static_cast<uint8_t>(noise_rng_.next() >> 56);
  b.t_air_ns = t_ns;
  b.t_received_ns = deliver_at(t_ns + impairments_.latency_ns);
  air_.push_back(b);
}

void RadioChannel::draw_false_bytes(int64_t until_ns) {
  const double rate = impairments_.false_bytes_per_s;
  if (!(rate > 0)) return;
  auto gap_ns = [&] {
    const double u = noise_rng_.uniform();
    return std::max<int64_t>(1, std::llround(-hil::device::portable_log(1.0 - u) / rate * 1e9));
  };
  if (next_false_byte_ns_ < 0) next_false_byte_ns_ = gap_ns();
  while (next_false_byte_ns_ < until_ns) {
    // Only while the air is idle: an arrival during a sent byte is the squelch closed on a signal.
    if (air_free_ns_ == INT64_MIN || next_false_byte_ns_ >= air_free_ns_) add_false_byte(next_false_byte_ns_);
    next_false_byte_ns_ += gap_ns();
  }
}

void RadioChannel::send(const hil::v1::RadioChunk& chunk) {
  if (chunk.data().empty()) return;
  if (chunk.byte_period_ns() <= 0) throw std::invalid_argument("RadioChunk.byte_period_ns: must be > 0");
  byte_period_ns_ = chunk.byte_period_ns();
  if (pass_through_) passed_.push_back(chunk);
  const std::string& data = chunk.data();
  for (size_t i = 0; i < data.size(); ++i) {
    const int64_t t = chunk.t_first_byte_ns() + static_cast<int64_t>(i) * byte_period_ns_;
    AirByte b;
    b.value_sent = static_cast<uint8_t>(data[i]);
    b.t_air_ns = t;
    ++truth_.bytes_sent;
    truth_.bits_sent += 8;
    if (pass_through_) {
      b.value_received = b.value_sent;
      b.t_received_ns = t;
    } else {
      if (air_free_ns_ == INT64_MIN || t > air_free_ns_) {
        // The air was idle before this byte: noise may have opened the squelch, and a new burst starts.
        draw_false_bytes(t);
        burst_delay_ns_ = impairments_.latency_ns;
        if (impairments_.jitter_ns > 0) {
          burst_delay_ns_ += std::llround(jitter_rng_.uniform() * static_cast<double>(impairments_.jitter_ns));
        }
      }
      // Every data bit draws, lost or not, so that each stream is a function of the bit's index alone.
      const uint8_t mask = flip_mask();
      int fault_fade = 0;
      const uint8_t fault_flips = faults_.empty() ? 0 : fault_mask(t, fault_fade);
      const auto& fades = impairments_.fades;
      while (fade_cursor_ < fades.size() && fades[fade_cursor_].end_ns <= t) ++fade_cursor_;
      if (fade_cursor_ < fades.size() && fades[fade_cursor_].start_ns <= t) {
        b.fade = static_cast<int>(fade_cursor_) + 1;
      } else if (fault_fade != 0) {
        b.fade = fault_fade;
        ++fault_truth_[static_cast<size_t>(-fault_fade - 1)].bytes_dropped;
        note_fault_effect(static_cast<size_t>(-fault_fade - 1), t);
      } else {
        b.value_received = static_cast<uint8_t>(b.value_sent ^ (mask | fault_flips));
        b.t_received_ns = deliver_at(t + burst_delay_ns_);
        for (size_t k = 0; k < faults_.size() && fault_flips; ++k) {
          if (!fault_masks_[k]) continue;
          fault_truth_[k].bits_flipped += static_cast<uint64_t>(std::popcount(fault_masks_[k]));
          note_fault_effect(k, t);
        }
      }
    }
    air_free_ns_ = t + byte_period_ns_;
    sent_pos_.push_back(air_base_ + air_.size());
    air_.push_back(b);
    ++sent_count_;
  }
  frame(false);
}

void RadioChannel::release(int64_t before_ns, bool all,
                           google::protobuf::RepeatedPtrField<hil::v1::RadioChunk>& out) {
  if (pass_through_) {
    for (auto& chunk : passed_) *out.Add() = std::move(chunk);
    passed_.clear();
    released_ = air_base_ + air_.size();
    return;
  }
  hil::v1::RadioChunk* open = nullptr;
  while (released_ < air_base_ + air_.size()) {
    const AirByte& b = air_[released_ - air_base_];
    if (b.fade == 0) {
      if (!all && b.t_received_ns >= before_ns) break;
      if (open == nullptr || open->t_first_byte_ns() + static_cast<int64_t>(open->data().size()) * byte_period_ns_ !=
                                 b.t_received_ns) {
        open = out.Add();
        open->set_t_first_byte_ns(b.t_received_ns);
        open->set_byte_period_ns(byte_period_ns_);
      }
      open->mutable_data()->push_back(static_cast<char>(b.value_received));
    }
    ++released_;
  }
}

void RadioChannel::advance(int64_t t_ns, google::protobuf::RepeatedPtrField<hil::v1::RadioChunk>& out) {
  if (!pass_through_) draw_false_bytes(t_ns);
  release(t_ns, false, out);
  emit_ready_blocks(false);
}

void RadioChannel::finish(int64_t t_ns, bool deliver_rest,
                          google::protobuf::RepeatedPtrField<hil::v1::RadioChunk>& out) {
  if (!pass_through_) draw_false_bytes(t_ns);
  if (deliver_rest) {
    release(t_ns, true, out);
  } else {
    release(t_ns, false, out);
    for (uint64_t p = released_; p < air_base_ + air_.size(); ++p) air_[p - air_base_].in_flight = true;
    released_ = air_base_ + air_.size();
  }
  frame(true);
  emit_ready_blocks(true);
}

uint8_t RadioChannel::sent_value(uint64_t sent_index) const {
  return air_[sent_pos_[sent_index - sent_pos_base_] - air_base_].value_sent;
}

// The sender's framing, on the bytes as sent: a packet is a sync word, a header of the direction's
// format and a matching CRC-16; every other byte belongs to no packet (docs/radio-channel.md).
void RadioChannel::frame(bool end_of_stream) {
  const bool up = direction_ == LinkDirection::uplink;
  const uint8_t sync0 = up ? kRadioSyncByte0 : kCommandSyncByte0, sync1 = up ? kRadioSyncByte1 : kCommandSyncByte1;
  constexpr uint64_t kLooseBlockBytes = 256;  // bytes of no packet are written in blocks of at most this
  while (scan_ < sent_count_) {
    const uint64_t k = scan_, available = sent_count_ - k;
    bool packet = false, wait = false;
    uint64_t length = 0;
    if (sent_value(k) == sync0) {
      if (available < 4) {
        wait = !end_of_stream;
      } else if (sent_value(k + 1) == sync1) {
        const uint8_t version_type = sent_value(k + 2), n = sent_value(k + 3);
        const unsigned type = version_type & 0x0F;
        const bool header_ok = (version_type >> 4) == kRadioFormatVersion &&
                               (up ? (type >= 1 && type <= 3) : (type >= 8 && type <= 14 && n <= kCommandMaxPayloadBytes));
        length = (up ? kRadioHeaderBytes : 6) + n + kRadioCrcBytes;
        if (header_ok && available < length) {
          wait = !end_of_stream;
        } else if (header_ok) {
          std::vector<uint8_t> covered;
          for (uint64_t i = k + 2; i < k + length - 2; ++i) covered.push_back(sent_value(i));
          const uint16_t crc = static_cast<uint16_t>(sent_value(k + length - 2) | (sent_value(k + length - 1) << 8));
          packet = radio_crc16(covered) == crc;
        }
      }
    }
    if (wait) break;
    if (packet) {
      if (loose_first_ < k) decide(loose_first_, k, false);
      decide(k, k + length, true);
      scan_ = loose_first_ = k + length;
      continue;
    }
    ++scan_;
    if (scan_ - loose_first_ >= kLooseBlockBytes) {
      decide(loose_first_, scan_, false);
      loose_first_ = scan_;
    }
  }
  if (end_of_stream && loose_first_ < sent_count_) {
    decide(loose_first_, sent_count_, false);
    loose_first_ = scan_ = sent_count_;
  }
}

void RadioChannel::decide(uint64_t first_sent, uint64_t end_sent, bool packet) {
  Block block;
  block.packet = packet;
  block.first_pos = sent_pos_[first_sent - sent_pos_base_];
  block.end_pos = sent_pos_[end_sent - 1 - sent_pos_base_] + 1;
  decided_.push_back(block);
  while (sent_pos_base_ < end_sent) {
    sent_pos_.pop_front();
    ++sent_pos_base_;
  }
}

void RadioChannel::emit_ready_blocks(bool end_of_stream) {
  // A block is written once all its bytes have reached the receiver (or never will), so that its received
  // part and its comment are final.
  while (!decided_.empty() && (end_of_stream || released_ >= decided_.front().end_pos)) {
    emit_block(decided_.front());
    decided_.pop_front();
  }
  if (end_of_stream) emit_false_bytes(air_base_ + air_.size());
}

void RadioChannel::emit_false_bytes(uint64_t end_pos) {
  CaptureBlock noise;
  noise.received = true;
  noise.comment = "false bytes (noise while idle)";
  while (air_base_ < end_pos) {
    const AirByte& b = air_.front();
    if (!b.in_flight) {
      if (noise.bytes.empty()) noise.t_ns = b.t_received_ns;
      noise.bytes.push_back(b.value_received);
      ++truth_.false_bytes;
      ++received_offset_;
    }
    air_.pop_front();
    ++air_base_;
  }
  truth_.received_stream_bytes = received_offset_;
  if (!noise.bytes.empty() && block_sink_) block_sink_(noise);
}

void RadioChannel::emit_block(const Block& block) {
  emit_false_bytes(block.first_pos);  // the noise before it
  CaptureBlock sent;
  sent.t_ns = air_.front().t_air_ns;
  std::vector<CaptureBlock> received;
  std::vector<std::pair<uint64_t, uint8_t>> flips;
  std::vector<std::string> notes;
  uint64_t dropped = 0, in_flight = 0, corrupted = 0, false_inside = 0;
  // Runs of dropped or in-flight bytes, each noted with its block offsets.
  int run_fade = 0;
  bool run_in_flight = false;
  uint64_t run_first = 0, run_last = 0;
  bool in_run = false;
  auto close_run = [&] {
    if (!in_run) return;
    notes.push_back(range_text(run_first, run_last) +
                    (run_in_flight ? " still in flight at the end of the run" : " lost in " + fade_name(run_fade)));
    in_run = false;
  };
  const uint64_t offset_first = received_offset_;
  bool open_received = false;
  for (uint64_t p = block.first_pos; p < block.end_pos; ++p) {
    const AirByte& b = air_[p - air_base_];
    if (!b.sent) {
      // Noise inside the block (an idle gap between its bytes): a block of its own in the received stream.
      open_received = false;
      if (b.in_flight) continue;
      ++false_inside;
      ++truth_.false_bytes;
      CaptureBlock noise;
      noise.received = true;
      noise.t_ns = b.t_received_ns;
      noise.bytes.push_back(b.value_received);
      noise.comment = "false bytes (noise while idle)";
      received.push_back(noise);
      ++received_offset_;
      continue;
    }
    const uint64_t index = sent.bytes.size();
    sent.bytes.push_back(b.value_sent);
    const bool lost = b.fade != 0 || b.in_flight;
    if (lost) {
      if (in_run && (run_in_flight != b.in_flight || run_fade != b.fade)) close_run();
      if (!in_run) {
        in_run = true;
        run_first = index;
        run_fade = b.fade;
        run_in_flight = b.in_flight;
      }
      run_last = index;
      if (b.in_flight) {
        ++in_flight;
      } else {
        ++dropped;
        if (b.fade > 0) ++truth_.bytes_dropped_by_fade[static_cast<size_t>(b.fade - 1)];
      }
      continue;
    }
    close_run();
    const uint8_t mask = b.value_sent ^ b.value_received;
    if (mask) {
      flips.emplace_back(index, mask);
      ++corrupted;
      truth_.bits_flipped += static_cast<uint64_t>(std::popcount(mask));
    }
    if (!open_received) {
      received.emplace_back();
      received.back().received = true;
      received.back().t_ns = b.t_received_ns;
      open_received = true;
    }
    received.back().bytes.push_back(b.value_received);
    ++received_offset_;
  }
  close_run();
  const uint64_t n = sent.bytes.size();
  const uint64_t delivered = n - dropped - in_flight;
  truth_.bytes_delivered += delivered;
  truth_.bytes_dropped += dropped;
  truth_.bytes_in_flight += in_flight;
  truth_.bytes_corrupted += corrupted;
  // One note for a packet lost whole in one fade, or never received.
  if (delivered == 0 && notes.size() == 1) {
    notes[0] = in_flight ? "still in flight at the end of the run" : "lost whole in " + fade_name(run_fade);
  }
  if (const std::string f = flipped_bits_text(flips); !f.empty()) notes.insert(notes.begin(), f);
  std::string comment;
  for (const auto& note : notes) comment += (comment.empty() ? "" : "; ") + note;
  sent.comment = comment;
  for (auto& r : received) {
    if (r.comment.empty()) r.comment = comment + (false_inside && !comment.empty() ? "; " : "") +
                                       (false_inside ? "false bytes inside it" : "");
  }
  if (block.packet) {
    ++truth_.packets_sent;
    if (in_flight) {
      ++truth_.packets_in_flight;
    } else if (delivered == 0) {
      ++truth_.packets_lost_whole;
    } else if (dropped || corrupted || false_inside) {
      ++truth_.packets_corrupt;
    } else {
      ++truth_.packets_intact;
      // The receiver must accept it at this offset.
      if (intact_sink_) intact_sink_(offset_first, n);
    }
  } else {
    ++truth_.other_blocks;
    truth_.other_bytes += n;
  }
  truth_.received_stream_bytes = received_offset_;
  if (block_sink_) {
    block_sink_(sent);
    for (const auto& r : received) block_sink_(r);
  }
  while (air_base_ < block.end_pos) {
    air_.pop_front();
    ++air_base_;
  }
}

}  // namespace hil::harness

namespace hil::harness {

void RadioChannel::add_faults(const std::vector<ChannelFault>& faults) {
  if (truth_.bytes_sent > 0 || !air_.empty()) throw std::logic_error("RadioChannel::add_faults: after the first byte");
  for (const ChannelFault& f : faults) {
    const std::string name = "fault " + std::to_string(f.id);
    if (f.start_ns < 0 || f.duration_ns < 0 || f.period_ns < 0) throw std::invalid_argument(name + ": negative time");
    if (f.period_ns > 0 && !(f.duty > 0 && f.duty <= 1)) throw std::invalid_argument(name + ": duty must be in (0, 1]");
    if (f.kind == ChannelFault::Kind::bit_errors && !(f.bit_error_rate > 0 && f.bit_error_rate <= 1)) {
      throw std::invalid_argument(name + ": bit error rate must be in (0, 1]");
    }
    if (f.kind == ChannelFault::Kind::burst_errors) {
      check_probability(f.burst.p_good_to_bad, "p_good_to_bad");
      check_probability(f.burst.ber_bad, "ber_bad");
      if (!(f.burst.p_bad_to_good > 0 && f.burst.p_bad_to_good <= 1)) throw std::invalid_argument(name + ": p_bad_to_good must be in (0, 1]");
    }
    faults_.push_back(f);
    fault_rngs_.push_back(hil::device::Rng::for_stream(f.draw_seed, 0));
    fault_ge_bad_.push_back(false);
    fault_activation_.push_back(-1);
    ChannelFaultTruth truth;
    truth.id = f.id;
    fault_truth_.push_back(truth);
    fault_reported_.push_back(0);
    fault_masks_.push_back(0);
  }
  if (!faults_.empty()) pass_through_ = false;
}

uint8_t RadioChannel::fault_mask(int64_t t_ns, int& faded_by) {
  uint8_t all = 0;
  for (size_t k = 0; k < faults_.size(); ++k) {
    const ChannelFault& f = faults_[k];
    fault_masks_[k] = 0;
    if (!f.active_at(t_ns)) continue;
    fault_truth_[k].bits_in_window += 8;
    if (f.kind == ChannelFault::Kind::fade) {
      if (faded_by == 0) faded_by = -static_cast<int>(k) - 1;
      continue;
    }
    auto& rng = fault_rngs_[k];
    uint8_t mask = 0;
    if (f.kind == ChannelFault::Kind::bit_errors) {
      for (int bit = 0; bit < 8; ++bit) {
        if (rng.uniform() < f.bit_error_rate) mask = static_cast<uint8_t>(mask | (1u << bit));
      }
    } else {
      // Each activation starts in the good state.
      const int64_t activation = f.period_ns > 0 ? (t_ns - f.start_ns) / f.period_ns : 0;
      if (activation != fault_activation_[k]) {
        fault_activation_[k] = activation;
        fault_ge_bad_[k] = false;
      }
      for (int bit = 0; bit < 8; ++bit) {
        const bool bad = fault_ge_bad_[k];
        if (rng.uniform() < (bad ? f.burst.p_bad_to_good : f.burst.p_good_to_bad)) fault_ge_bad_[k] = !bad;
        if (fault_ge_bad_[k] && f.burst.ber_bad > 0 && rng.uniform() < f.burst.ber_bad) mask = static_cast<uint8_t>(mask | (1u << bit));
      }
    }
    fault_masks_[k] = mask;
    all = static_cast<uint8_t>(all | mask);
  }
  return all;
}

void RadioChannel::note_fault_effect(size_t k, int64_t t_ns) {
  auto& truth = fault_truth_[k];
  if (truth.first_effect_ns < 0) truth.first_effect_ns = t_ns;
  truth.last_effect_ns = t_ns;
}

std::string RadioChannel::fade_name(int fade) const {
  if (fade > 0) return "fade " + std::to_string(fade);
  return "fault " + std::to_string(faults_[static_cast<size_t>(-fade - 1)].id) + "'s fade";
}

void RadioChannel::take_fault_reports(int64_t t_ns, std::vector<hil::v1::FaultApplied>& out) {
  const size_t first = out.size();
  const std::string location = std::string(direction_name(direction_)) + " channel";
  for (size_t k = 0; k < faults_.size(); ++k) {
    const ChannelFault& f = faults_[k];
    std::string what;
    switch (f.kind) {
      case ChannelFault::Kind::bit_errors: what = "bit error rate " + number_text(f.bit_error_rate); break;
      case ChannelFault::Kind::burst_errors:
        what = "Gilbert-Elliott bursts (p_good_to_bad " + number_text(f.burst.p_good_to_bad) + ", p_bad_to_good " +
               number_text(f.burst.p_bad_to_good) + ", ber_bad " + number_text(f.burst.ber_bad) + ")";
        break;
      case ChannelFault::Kind::fade: what = "fade: every byte lost"; break;
    }
    what += std::string(" on the ") + direction_name(direction_);
    if (fault_reported_[k] == 0 && t_ns > f.start_ns) {
      hil::v1::FaultApplied a;
      a.set_id(f.id);
      a.set_t_ns(f.start_ns);
      a.set_location(location);
      a.set_what(what);
      out.push_back(a);
      fault_reported_[k] = 1;
    }
    const auto [end_ns, activations] = f.last_activation_end();
    if (fault_reported_[k] == 1 && end_ns >= 0 && t_ns >= end_ns) {
      const auto& truth = fault_truth_[k];
      hil::v1::FaultApplied e;
      e.set_id(f.id);
      e.set_t_ns(end_ns);
      e.set_ended(true);
      e.set_activations(static_cast<uint32_t>(activations));
      e.set_location(location);
      e.set_what(what + ": " + std::to_string(truth.bits_in_window) + " data bits sent while active, " +
                 std::to_string(truth.bits_flipped) + " flipped by it, " + std::to_string(truth.bytes_dropped) +
                 " bytes dropped by it");
      out.push_back(e);
      fault_reported_[k] = 2;
    }
  }
  std::stable_sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end(),
                   [](const auto& a, const auto& b) { return a.t_ns() < b.t_ns(); });
}

}  // namespace hil::harness
