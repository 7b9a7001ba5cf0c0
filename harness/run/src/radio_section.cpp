#include "hil/run/radio_section.hpp"

#include <cmath>

namespace hil::harness {
namespace {

int64_t ms_to_ns(double ms) { return static_cast<int64_t>(std::llround(ms * 1e6)); }

// One direction's fields over `link` (the defaults so far): a field given replaces the default.
void read_link(Fields f, LinkImpairments& link) {
  link.bit_error_rate = f.number("bit_error_rate", 0, 1, link.bit_error_rate);
  if (f.has("gilbert_elliott")) {
    const YAML::Node at = f.raw("gilbert_elliott");
    auto& ge = link.gilbert_elliott;
    if (at.IsNull() || (at.IsScalar() && at.Scalar() == "off")) {
      ge = GilbertElliott{};
    } else {
      Fields g(at, f.name("gilbert_elliott"), f.file());
      ge.enabled = true;
      ge.p_good_to_bad = g.number("p_good_to_bad", 0, 1);
      ge.p_bad_to_good = g.number("p_bad_to_good", 1e-12, 1);
      ge.ber_good = g.number("ber_good", 0, 1, 0.0);
      ge.ber_bad = g.number("ber_bad", 0, 1);
      g.finish();
    }
  }
  if (f.has("fades")) {
    const YAML::Node at = f.raw("fades");
    if (!at.IsSequence()) f.fail(at, f.name("fades"), "must be a list of {start_s, end_s}");
    link.fades.clear();
    for (size_t i = 0; i < at.size(); ++i) {
      const std::string path = f.name("fades") + "[" + std::to_string(i) + "]";
      Fields w(at[i], path, f.file());
      const double start_s = w.number("start_s", 0, 1e7), end_s = w.number("end_s", 0, 1e7);
      w.finish();
      Fade fade{static_cast<int64_t>(std::llround(start_s * 1e9)), static_cast<int64_t>(std::llround(end_s * 1e9))};
      if (fade.end_ns <= fade.start_ns) w.fail(at[i], path + ".end_s", "must be after start_s");
      if (!link.fades.empty() && fade.start_ns < link.fades.back().end_ns) {
        w.fail(at[i], path + ".start_s", "must not be before the previous fade's end_s (fades in time order, not overlapping)");
      }
      link.fades.push_back(fade);
    }
  }
  link.false_bytes_per_s = f.number("false_bytes_per_s", 0, 1e6, link.false_bytes_per_s);
  link.latency_ns = ms_to_ns(f.number("latency_ms", 0, 1e5, static_cast<double>(link.latency_ns) * 1e-6));
  link.jitter_ns = ms_to_ns(f.number("jitter_ms", 0, 1e5, static_cast<double>(link.jitter_ns) * 1e-6));
  f.finish();
}

void read_directions(Fields f, RadioChannelConfig& config) {
  if (f.has("uplink")) read_link(f.child("uplink"), config.uplink);
  if (f.has("downlink")) read_link(f.child("downlink"), config.downlink);
  f.finish();
}

}  // namespace

void read_radio_section(Fields& top, Scenario& s) {
  RadioChannelConfig config;
  // The profile's defaults: its `radio.channel`, which load_profile leaves to this reader.
  Fields profile(parse_file(s.profile_file), "", s.profile_file);
  if (profile.has("radio")) {
    const YAML::Node radio = profile.raw("radio");
    if (radio.IsMap() && radio["channel"]) read_directions(Fields(radio["channel"], "radio.channel", s.profile_file), config);
  }
  if (top.has("radio")) read_directions(top.child("radio"), config);
  s.radio_channel = config;
}

}  // namespace hil::harness
