#include "hil/regression/streams.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace hil::harness {
namespace {

std::string value_text(double x) {
  std::ostringstream s;
  s << std::setprecision(17) << x;
  return s.str();
}

bool same(double a, double b, double tolerance) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return a == b || std::abs(a - b) <= tolerance;
}

}  // namespace

std::vector<StreamDiff> diff_streams(const std::vector<Stream>& a, const std::vector<Stream>& b,
                                     const std::map<std::string, double>& tolerances) {
  std::vector<StreamDiff> diffs;
  for (const Stream& sa : a) {
    const auto it = std::find_if(b.begin(), b.end(), [&](const Stream& s) { return s.name == sa.name; });
    if (it == b.end()) continue;
    const Stream& sb = *it;
    const auto tol = tolerances.find(sa.name);
    const double tolerance = tol == tolerances.end() ? 0.0 : tol->second;
    StreamDiff d;
    d.stream = sa.name;
    d.records_a = sa.records.size();
    d.records_b = sb.records.size();
    // Records by index; in the packet streams a packet that one run lacks (a lost or dropped packet) is
    // one differing record, and the two streams are realigned on the next by device time.
    size_t i = 0, j = 0;
    auto note = [&](const StreamDiff::First& f) {
      ++d.records_differing;
      if (!d.first) d.first = f;
    };
    while (i < d.records_a && j < d.records_b) {
      const StreamRecord &ra = sa.records[i], &rb = sb.records[j];
      if (ra.sequence != rb.sequence && ra.t_s != rb.t_s) {
        const bool a_only = ra.t_s < rb.t_s;
        const StreamRecord& extra = a_only ? ra : rb;
        note({a_only ? i : j, extra.t_s, extra.sequence, "(missing)", a_only ? "present" : "(missing)", a_only ? "(missing)" : "present"});
        (a_only ? i : j) += 1;
        continue;
      }
      // The first field that differs, then the time, then the sequence: a field says more than a time.
      std::optional<StreamDiff::First> first;
      const size_t m = std::max(ra.values.size(), rb.values.size());
      for (size_t k = 0; k < m; ++k) {
        if (k >= ra.values.size() || k >= rb.values.size()) {
          if (!first) first = StreamDiff::First{i, ra.t_s, ra.sequence, "length", std::to_string(ra.values.size()),
                                                std::to_string(rb.values.size())};
          break;
        }
        const double x = ra.values[k], y = rb.values[k];
        const std::string field = sa.field_name(k);
        if (!std::isnan(x) && !std::isnan(y)) {
          auto& worst = d.max_abs_difference[field];
          worst = std::max(worst, std::abs(x - y));
        }
        if (!first && !same(x, y, tolerance)) first = StreamDiff::First{i, ra.t_s, ra.sequence, field, value_text(x), value_text(y)};
      }
      if (!first && !same(ra.t_s, rb.t_s, tolerance)) {
        first = StreamDiff::First{i, ra.t_s, ra.sequence, "t_s", value_text(ra.t_s), value_text(rb.t_s)};
      }
      if (!first && ra.sequence != rb.sequence) {
        first = StreamDiff::First{i, ra.t_s, ra.sequence, "sequence", std::to_string(ra.sequence), std::to_string(rb.sequence)};
      }
      if (first) note(*first);
      ++i;
      ++j;
    }
    for (; i < d.records_a; ++i) note({i, sa.records[i].t_s, sa.records[i].sequence, "(missing)", "present", "(stream ended)"});
    for (; j < d.records_b; ++j) note({j, sb.records[j].t_s, sb.records[j].sequence, "(missing)", "(stream ended)", "present"});
    for (auto f = d.max_abs_difference.begin(); f != d.max_abs_difference.end();) {
      f = f->second == 0 ? d.max_abs_difference.erase(f) : std::next(f);
    }
    diffs.push_back(std::move(d));
  }
  return diffs;
}

std::string format_diff(const std::vector<StreamDiff>& diffs) {
  std::ostringstream out;
  const StreamDiff* earliest = nullptr;
  // The pose is computed from the radio stream: it names the first divergence only when nothing it is
  // computed from differs.
  for (const bool derived : {false, true}) {
    for (const auto& d : diffs) {
      if ((d.stream == "pose") != derived) continue;
      if (d.first && (!earliest || d.first->t_s < earliest->first->t_s)) earliest = &d;
    }
    if (earliest) break;
  }
  // A packet's bytes differ where its decoded fields do: name the field (a channel's code, a status
  // counter) rather than the byte.
  for (const auto& d : diffs) {
    if (earliest && earliest->stream == "radio" && &d != earliest && d.first && d.first->sequence >= 0 &&
        d.first->sequence == earliest->first->sequence) {
      earliest = &d;
      break;
    }
  }
  if (!earliest) {
    out << "no divergence: every stream is the same";
    size_t total = 0;
    for (const auto& d : diffs) total += d.records_a;
    out << " (" << total << " records)\n";
    return out.str();
  }
  const auto& f = *earliest->first;
  out << "first divergence: stream " << earliest->stream << ", record " << f.index << ", t = " << std::setprecision(9)
      << f.t_s << " s";
  if (f.sequence >= 0) out << ", packet sequence " << f.sequence;
  out << ", " << f.field << ": " << f.value_a << " (A) vs " << f.value_b << " (B)\n";
  for (const auto& d : diffs) {
    out << "  " << std::left << std::setw(7) << d.stream << std::right << " ";
    if (!d.differs()) {
      out << "same (" << d.records_a << " records)\n";
      continue;
    }
    out << d.records_differing << " of " << std::max(d.records_a, d.records_b) << " records differ (A " << d.records_a
        << ", B " << d.records_b << "); first at t = " << std::setprecision(9) << d.first->t_s << " s";
    if (d.first->sequence >= 0) out << ", sequence " << d.first->sequence;
    out << ", " << d.first->field << ": " << d.first->value_a << " vs " << d.first->value_b;
    if (!d.max_abs_difference.empty()) {
      // The fields that moved most, at most four.
      std::vector<std::pair<std::string, double>> worst(d.max_abs_difference.begin(), d.max_abs_difference.end());
      std::sort(worst.begin(), worst.end(), [](const auto& x, const auto& y) { return x.second > y.second; });
      out << "; largest differences:";
      for (size_t i = 0; i < worst.size() && i < 4; ++i) out << " " << worst[i].first << " " << std::setprecision(6) << worst[i].second;
    }
    out << "\n";
  }
  return out.str();
}

std::string first_divergence_text(const std::vector<StreamDiff>& diffs) {
  const std::string report = format_diff(diffs);
  return report.substr(0, report.find('\n'));
}

nlohmann::json diff_json(const std::vector<StreamDiff>& diffs) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& d : diffs) {
    nlohmann::json s = {{"records_a", d.records_a}, {"records_b", d.records_b}, {"records_differing", d.records_differing},
                        {"max_abs_difference", d.max_abs_difference}};
    if (d.first) {
      s["first"] = {{"record", d.first->index}, {"t_s", d.first->t_s}, {"sequence", d.first->sequence},
                    {"field", d.first->field}, {"a", d.first->value_a}, {"b", d.first->value_b}};
    }
    out[d.stream] = s;
  }
  return out;
}

}  // namespace hil::harness
