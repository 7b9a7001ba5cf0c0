#include "hil/faults/outcome.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "hil/report/file_io.hpp"
#include "hil/run/runner.hpp"

namespace hil::harness {
namespace {

constexpr size_t kCodes = 7;  // samples.csv: sequence, then the 7 codes

int64_t time_key(double t_s) { return std::llround(t_s * 1e6); }

double wrapped_deg(double d) {
  d = std::fmod(d + 180.0, 360.0);
  return (d < 0 ? d + 360.0 : d) - 180.0;
}

const nlohmann::json& at_path(const nlohmann::json& j, std::initializer_list<const char*> keys) {
  static const nlohmann::json none;
  const nlohmann::json* p = &j;
  for (const char* k : keys) {
    if (!p->is_object() || !p->contains(k)) return none;
    p = &(*p)[k];
  }
  return *p;
}

double number_at(const nlohmann::json& j, std::initializer_list<const char*> keys) {
  const auto& v = at_path(j, keys);
  return v.is_number() ? v.get<double>() : 0.0;
}

// The LSB of the first channel of `unit` (deg_s, m_s2) in summary.json's channels, in its display unit.
double channel_lsb(const nlohmann::json& summary, const std::string& prefix) {
  if (!summary.contains("channels") || !summary["channels"].is_array()) return 0;
  for (const auto& c : summary["channels"]) {
    if (c.value("name", "").rfind(prefix, 0) == 0 && c.contains("lsb")) return c["lsb"].get<double>();
  }
  return 0;
}

// The decoded samples compared by device time: a twin sample the faulty run lacks, one it has that the
// twin lacks, or one whose codes differ by more than the tolerance, deviates.
void compare_samples(const RunOutputs& faulty, const RunOutputs& twin, const OutcomeTolerance& tol, Outcome& o) {
  std::map<int64_t, const StreamRecord*> mine;
  for (const auto& r : faulty.samples.records) mine.emplace(time_key(r.t_s), &r);
  std::set<int64_t> theirs;
  auto deviation = [&](double t_s) {
    ++o.samples_deviating;
    if (!o.first_deviation_t_s || t_s < *o.first_deviation_t_s) o.first_deviation_t_s = t_s;
    if (!o.last_deviation_t_s || t_s > *o.last_deviation_t_s) o.last_deviation_t_s = t_s;
  };
  for (const auto& r : twin.samples.records) {
    const int64_t key = time_key(r.t_s);
    theirs.insert(key);
    ++o.samples_compared;
    const auto it = mine.find(key);
    if (it == mine.end()) {
      ++o.samples_missing;
      deviation(r.t_s);
      continue;
    }
    double worst = 0;
    for (size_t c = 1; c <= kCodes && c < r.values.size() && c < it->second->values.size(); ++c) {
      worst = std::max(worst, std::abs(r.values[c] - it->second->values[c]));
    }
    o.max_code_difference_lsb = std::max(o.max_code_difference_lsb, worst);
    if (worst > tol.code_lsb) deviation(r.t_s);
  }
  for (const auto& r : faulty.samples.records) {
    if (!theirs.count(time_key(r.t_s))) deviation(r.t_s);
  }
}

// The reconstruction compared at the times both runs have; the bounds are what a sustained error of the
// code tolerance on every gyro and accelerometer channel would do to it over the run.
void compare_pose(const RunOutputs& faulty, const RunOutputs& twin, const OutcomeTolerance& tol, Outcome& o) {
  const auto& tp = twin.pose.records;
  if (tp.empty()) return;
  const double span_s = tp.back().t_s - tp.front().t_s;
  o.pose_angle_bound_deg = tol.code_lsb * channel_lsb(twin.summary, "gyro") * span_s;
  o.pose_displacement_bound_m = tol.code_lsb * channel_lsb(twin.summary, "acc") * span_s * span_s / 2;
  std::map<int64_t, const StreamRecord*> mine;
  for (const auto& r : faulty.pose.records) mine.emplace(time_key(r.t_s), &r);
  // pose.csv: x_m, y_m, z_m, roll_deg, pitch_deg, yaw_deg, ...
  for (const auto& r : tp) {
    const auto it = mine.find(time_key(r.t_s));
    if (it == mine.end() || r.values.size() < 6 || it->second->values.size() < 6) continue;
    const auto& f = it->second->values;
    const double d = std::sqrt(std::pow(f[0] - r.values[0], 2) + std::pow(f[1] - r.values[1], 2) + std::pow(f[2] - r.values[2], 2));
    double a = 0;
    for (size_t k = 3; k < 6; ++k) a = std::max(a, std::abs(wrapped_deg(f[k] - r.values[k])));
    if (std::isnan(d) || std::isnan(a)) continue;
    o.pose_displacement_difference_m = std::max(o.pose_displacement_difference_m, d);
    o.pose_angle_difference_deg = std::max(o.pose_angle_difference_deg, a);
  }
}

// The first faulty sample after the first twin sample (at or after `from_s`) that the faulty run lacks:
// when the receiver can first see a packet missing. Empty when none is missing.
std::optional<double> first_loss_seen_t_s(const RunOutputs& faulty, const RunOutputs& twin, double from_s) {
  std::set<int64_t> mine;
  for (const auto& r : faulty.samples.records) mine.insert(time_key(r.t_s));
  for (const auto& r : twin.samples.records) {
    if (r.t_s < from_s || mine.count(time_key(r.t_s))) continue;
    for (const auto& f : faulty.samples.records) {
      if (f.t_s > r.t_s) return f.t_s;
    }
    return r.t_s;
  }
  return std::nullopt;
}

std::vector<Alarm> alarms_of(const RunOutputs& faulty, const RunOutputs& twin, double start_s, const Outcome& o) {
  std::vector<Alarm> alarms;
  // Fault flags and reboots: the receiver's records (summary.json status_stream) the twin does not have.
  auto events = [](const nlohmann::json& summary, const char* list, const char* time_key_name, const char* what_key) {
    std::set<std::pair<std::string, int64_t>> out;
    const auto& l = at_path(summary, {"status_stream", list});
    if (l.is_array()) {
      for (const auto& e : l) out.insert({e.value(what_key, std::string()), time_key(e.value(time_key_name, 0.0))});
    }
    return out;
  };
  for (const auto& [list, t_name, what, kind] :
       std::vector<std::tuple<const char*, const char*, const char*, const char*>>{
           {"fault_flags_raised", "t_s", "flag", "fault_flag"}, {"reboots", "first_status_t_s", "reset_cause", "reset"}}) {
    const auto twin_events = events(twin.summary, list, t_name, what);
    for (const auto& e : events(faulty.summary, list, t_name, what)) {
      const double t = static_cast<double>(e.second) * 1e-6;
      if (twin_events.count(e) || t < start_s) continue;
      alarms.push_back({kind, std::string(kind) == "reset" ? e.first + " reset" : e.first, t});
    }
  }
  // The receiver's counters above the twin's, timed by the first packet loss it could see.
  const auto counter_alarm = [&](const char* kind, double mine, double theirs, const std::string& name) {
    if (mine <= theirs) return;
    std::ostringstream what;
    what << static_cast<int64_t>(mine) << " " << name << " (twin " << static_cast<int64_t>(theirs) << ")";
    alarms.push_back({kind, what.str(), first_loss_seen_t_s(faulty, twin, start_s).value_or(start_s)});
  };
  counter_alarm("crc_rejects",
                number_at(faulty.summary, {"radio", "crc_rejected"}) + number_at(faulty.summary, {"radio", "header_rejected"}),
                number_at(twin.summary, {"radio", "crc_rejected"}) + number_at(twin.summary, {"radio", "header_rejected"}),
                "CRC or header rejects");
  counter_alarm("sequence_gaps", number_at(faulty.summary, {"radio", "sequence_gaps"}),
                number_at(twin.summary, {"radio", "sequence_gaps"}), "sequence gaps");
  // The end-to-end check fails at the status packet that closes an interval: the first one at or after
  // the first deviation (or the fault's start).
  const double e2e = number_at(faulty.summary, {"radio", "end_to_end", "intervals_failed"});
  const double e2e_twin = number_at(twin.summary, {"radio", "end_to_end", "intervals_failed"});
  if (e2e > e2e_twin) {
    const double from = std::max(start_s, o.first_deviation_t_s.value_or(start_s));
    double t = from;
    for (const auto& r : faulty.status.records) {
      if (r.t_s >= from) {
        t = r.t_s;
        break;
      }
    }
    std::ostringstream what;
    what << static_cast<int64_t>(e2e) << " end-to-end CRC-32 intervals failed (twin " << static_cast<int64_t>(e2e_twin) << ")";
    alarms.push_back({"end_to_end", what.str(), t});
  }
  std::sort(alarms.begin(), alarms.end(), [](const Alarm& a, const Alarm& b) { return a.t_s < b.t_s; });
  return alarms;
}

}  // namespace

RunOutputs read_run_outputs(const std::filesystem::path& run_dir) {
  const auto summary_file = run_dir / "summary.json";
  if (!std::filesystem::exists(summary_file)) throw std::runtime_error(summary_file.string() + ": no such file (not a run folder)");
  const auto summary = nlohmann::json::parse(read_file(summary_file), nullptr, false);
  if (summary.is_discarded() || !summary.is_object()) throw std::runtime_error(summary_file.string() + ": not JSON");
  return read_run_outputs_with_summary(run_dir, summary);
}

RunOutputs read_run_outputs_with_summary(const std::filesystem::path& run_dir, const nlohmann::json& summary) {
  RunOutputs out;
  out.summary = summary;
  for (Stream& s : read_run_streams(run_dir, {.radio = true, .packets = false, .truth = false, .pose = true})) {
    if (s.name == "status") out.status = std::move(s);
    if (s.name == "pose") out.pose = std::move(s);
  }
  out.samples.name = "samples";
  read_csv_stream(run_dir / "samples.csv", out.samples);
  return out;
}

Outcome classify_outcome(const RunOutputs& faulty, const RunOutputs& twin, double fault_start_s,
                         const OutcomeTolerance& tolerance) {
  Outcome o;
  compare_samples(faulty, twin, tolerance, o);
  compare_pose(faulty, twin, tolerance, o);
  const bool pose_out = o.pose_angle_difference_deg > o.pose_angle_bound_deg ||
                        o.pose_displacement_difference_m > o.pose_displacement_bound_m;
  o.within_tolerance = o.samples_deviating == 0 && !pose_out;
  const double end_s = twin.samples.records.empty() ? 0 : twin.samples.records.back().t_s;
  o.recovered = !o.last_deviation_t_s || *o.last_deviation_t_s < end_s - tolerance.recovery_window_s;
  const auto alarms = alarms_of(faulty, twin, fault_start_s, o);
  o.alarms = alarms.size();
  if (!alarms.empty()) {
    o.first_alarm = alarms.front();
    o.detection_latency_s = std::max(0.0, alarms.front().t_s - fault_start_s);
  }

  const std::string status = faulty.summary.value("status", "");
  const double last_sample_s = faulty.samples.records.empty() ? -1e300 : faulty.samples.records.back().t_s;
  if (status == "failed") {
    const std::string what = without_node_pid(
        at_path(faulty.summary, {"error", "what"}).is_string() ? faulty.summary["error"]["what"].get<std::string>() : "");
    const bool hung = what.find("did not answer") != std::string::npos;
    o.cls = hung ? "hang" : "crash";
    o.reason = (hung ? "a node stopped answering: " : "a node died: ") + what;
  } else if (!twin.samples.records.empty() && last_sample_s < end_s - tolerance.hang_silence_s) {
    o.cls = "hang";
    std::ostringstream r;
    r << "the firmware stopped sending: last sample at " << (faulty.samples.records.empty() ? 0.0 : last_sample_s)
      << " s, the twin's at " << end_s << " s";
    o.reason = r.str();
  } else if (o.first_alarm) {
    o.cls = o.recovered ? "detected_and_recovered" : "detected";
    o.reason = "alarm: " + o.first_alarm->what + (o.recovered ? "; the decoded stream was within tolerance at the end"
                                                                : "; the decoded stream was not within tolerance at the end");
  } else if (o.within_tolerance) {
    o.cls = "masked";
    o.reason = "no alarm; decoded samples and pose within tolerance of the twin";
  } else {
    o.cls = "sdc";
    std::ostringstream r;
    r << "no alarm, and " << (o.samples_deviating ? std::to_string(o.samples_deviating) + " decoded samples beyond tolerance"
                                                  : std::string("the pose beyond its bounds"));
    o.reason = r.str();
  }
  return o;
}

nlohmann::json outcome_json(const Outcome& o) {
  auto opt = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(); };
  nlohmann::json j = {{"class", o.cls},
                      {"detection_latency_s", opt(o.detection_latency_s)},
                      {"first_alarm", o.first_alarm ? nlohmann::json{{"kind", o.first_alarm->kind},
                                                                     {"what", o.first_alarm->what},
                                                                     {"t_s", o.first_alarm->t_s}}
                                                    : nlohmann::json()},
                      {"alarms", o.alarms},
                      {"reason", o.reason},
                      {"within_tolerance", o.within_tolerance},
                      {"recovered", o.recovered},
                      {"first_deviation_t_s", opt(o.first_deviation_t_s)},
                      {"last_deviation_t_s", opt(o.last_deviation_t_s)},
                      {"samples_compared", o.samples_compared},
                      {"samples_deviating", o.samples_deviating},
                      {"samples_missing", o.samples_missing},
                      {"max_code_difference_lsb", o.max_code_difference_lsb},
                      {"pose_angle_difference_deg", o.pose_angle_difference_deg},
                      {"pose_angle_bound_deg", o.pose_angle_bound_deg},
                      {"pose_displacement_difference_m", o.pose_displacement_difference_m},
                      {"pose_displacement_bound_m", o.pose_displacement_bound_m}};
  return j;
}

const std::vector<std::string>& outcome_classes() {
  static const std::vector<std::string> classes = {"masked", "detected", "detected_and_recovered", "sdc", "crash", "hang"};
  return classes;
}

}  // namespace hil::harness
