// The report of a fault campaign (docs/fault-injection.md, "Campaigns").
#include <algorithm>
#include <iomanip>
#include <map>
#include <set>
#include <sstream>

#include "report_parts.hpp"
#include "hil/campaign/campaign_report.hpp"
#include "hil/faults/outcome.hpp"
#include "hil/report/csv.hpp"
#include "hil/report/file_io.hpp"
#include "hil/report/junit.hpp"
#include "hil/report/plot.hpp"
#include "hil/report/statistics.hpp"

namespace hil::harness {
namespace {

bool is_detected(const std::string& cls) { return cls == "detected" || cls == "detected_and_recovered"; }

bool kind_matches(const std::string& pattern, const std::string& kind) {
  if (pattern.ends_with("*")) return kind.rfind(pattern.substr(0, pattern.size() - 1), 0) == 0;
  return kind == pattern;
}

// The campaign's kinds in the spec's order.
std::vector<std::string> kinds_of(const CampaignSpec& spec) {
  std::vector<std::string> kinds;
  for (const auto& e : spec.faults->entries) {
    if (std::find(kinds.begin(), kinds.end(), e.kind) == kinds.end()) kinds.push_back(e.kind);
  }
  return kinds;
}

struct KindTally {
  std::map<std::string, size_t> by_class;
  size_t trials = 0;
  std::vector<double> latencies_s;
  size_t detected() const {
    return (by_class.count("detected") ? by_class.at("detected") : 0) +
           (by_class.count("detected_and_recovered") ? by_class.at("detected_and_recovered") : 0);
  }
  size_t count(const std::string& c) const { return by_class.count(c) ? by_class.at(c) : 0; }
};

std::string cls_of(const nlohmann::json& r) { return r.value("outcome", nlohmann::json::object()).value("class", ""); }

void write_trials_csv(const std::filesystem::path& dir, const std::vector<nlohmann::json>& results) {
  write_staged(dir / "trials.csv", [&](const std::filesystem::path& staged) {
    CsvWriter csv(staged, {"trial", "row", "seed", "seed_index", "fault_kind", "class", "detection_latency_s",
                           "first_alarm", "run_status", "status", "packets_sent", "packets_received", "crc_rejected",
                           "sequence_gaps"});
    for (const auto& r : results) {
      const auto o = r.value("outcome", nlohmann::json::object());
      csv.add(static_cast<int64_t>(r.at("trial").get<size_t>()));
      csv.add(r.value("row", ""));
      csv.add(std::to_string(r.value("seed", uint64_t{0})));
      csv.add(static_cast<int64_t>(r.value("seed_index", 0)));
      csv.add(r.value("fault_kind", ""));
      csv.add(o.value("class", ""));
      if (o.contains("detection_latency_s") && o["detection_latency_s"].is_number()) csv.add(o["detection_latency_s"].get<double>());
      else csv.add(std::string());
      csv.add(o.contains("first_alarm") && o["first_alarm"].is_object() ? o["first_alarm"].value("kind", "") : std::string());
      csv.add(r.value("run_status", ""));
      csv.add(r.value("status", ""));
      const auto radio = r.value("radio", nlohmann::json::object());
      for (const char* key : {"packets_sent", "packets_received", "crc_rejected", "sequence_gaps"}) {
        csv.add(static_cast<int64_t>(radio.value(key, 0)));
      }
      csv.end_row();
    }
    csv.close();
  });
}

nlohmann::json trial_entry(const nlohmann::json& r) {
  return {{"trial", r.at("trial")}, {"row", r.value("row", "")}, {"seed", r.value("seed", uint64_t{0})},
          {"fault", r.value("fault", "")}, {"reason", r.value("outcome", nlohmann::json::object()).value("reason", "")},
          {"reproduce", r.value("reproduce", "")}};
}

}  // namespace

bool write_fault_campaign_report(const CampaignSpec& spec, std::vector<nlohmann::json> results,
                                 const std::vector<size_t>& expected, const std::filesystem::path& dir,
                                 const ReportTiming& timing, bool interrupted) {
  const TrialCount count = sort_and_count_trials(results, expected);
  const size_t missing = count.missing;
  size_t failed = 0;
  write_trials_csv(dir, results);

  const auto kinds = kinds_of(spec);
  const auto& classes = outcome_classes();
  std::map<std::string, KindTally> tally;
  nlohmann::json sdc_trials = nlohmann::json::array(), hang_trials = nlohmann::json::array(),
                 failed_trials = nlohmann::json::array();
  for (const auto& r : results) {
    if (r.value("status", "") != "ok" || cls_of(r).empty()) {
      ++failed;
      failed_trials.push_back({{"trial", r.at("trial")}, {"error", r.value("error", "")}, {"fault", r.value("fault", "")}});
      continue;
    }
    KindTally& t = tally[r.value("fault_kind", "")];
    ++t.trials;
    const std::string cls = cls_of(r);
    ++t.by_class[cls];
    const auto& latency = r["outcome"]["detection_latency_s"];
    if (is_detected(cls) && latency.is_number()) t.latencies_s.push_back(latency.get<double>());
    if (cls == "sdc") sdc_trials.push_back(trial_entry(r));
    if (cls == "hang") hang_trials.push_back(trial_entry(r));
  }

  // The outcome matrix, the coverage and the latencies per kind.
  nlohmann::json outcomes = nlohmann::json::object(), coverage = nlohmann::json::object(),
                 latency = nlohmann::json::object();
  std::ostringstream md;
  md << "# " << spec.title << "\n\n"
     << "Fault campaign `" << spec.name << "`, seed " << spec.seed << ": " << spec.trials << " trials per row on "
     << spec.faults->seeds << " seed" << (spec.faults->seeds == 1 ? "" : "s") << " per row, "
     << (spec.faults->exhaustive ? "every combination of the exhaustive list" : "each trial's fault drawn from its seed")
     << ". Each trial is classified against its seed's golden twin (the same scenario and seed without faults, run "
        "once); the classes and their criteria are those of docs/fault-injection.md (\"Outcomes\").\n\n";
  if (missing > 0) md << "**" << missing << " of " << expected.size() << " trials have no result yet.**\n\n";
  if (interrupted) md << "**The campaign was interrupted; `--resume` continues it.**\n\n";
  md << "## Outcomes\n\n| kind | trials |";
  for (const auto& c : classes) md << " " << c << " |";
  md << "\n|---|---|";
  for (size_t i = 0; i < classes.size(); ++i) md << "---|";
  md << "\n";
  for (const auto& kind : kinds) {
    const KindTally& t = tally[kind];
    nlohmann::json counts = nlohmann::json::object(), shares = nlohmann::json::object();
    md << "| " << kind << " | " << t.trials << " |";
    for (const auto& c : classes) {
      const size_t n = t.count(c);
      counts[c] = n;
      shares[c] = t.trials ? static_cast<double>(n) / static_cast<double>(t.trials) : 0.0;
      md << " " << n << (t.trials ? " (" + format(100.0 * static_cast<double>(n) / static_cast<double>(t.trials), 3) + " %)" : "") << " |";
    }
    md << "\n";
    outcomes[kind] = {{"trials", t.trials}, {"counts", counts}, {"shares", shares}};
    const Proportion p = wilson_interval(t.detected(), t.detected() + t.count("sdc"));
    coverage[kind] = {{"detected", t.detected()}, {"sdc", t.count("sdc")},
                      {"coverage", p.trials ? nlohmann::json(p.share) : nlohmann::json()},
                      {"wilson95_low", p.trials ? nlohmann::json(p.low) : nlohmann::json()},
                      {"wilson95_high", p.trials ? nlohmann::json(p.high) : nlohmann::json()}};
    const Statistics l = statistics_of(t.latencies_s);
    latency[kind] = {{"n", l.n}, {"mean_s", l.n ? nlohmann::json(l.me) : nlohmann::json()},
                     {"max_s", l.n ? nlohmann::json(l.max) : nlohmann::json()},
                     {"sd_s", l.n > 1 ? nlohmann::json(l.sd) : nlohmann::json()}};
  }
  md << "\n## Diagnostic coverage\n\nCoverage = detected / (detected + SDC), detected counting the detected and "
        "the detected-and-recovered trials; the interval is Wilson's 95 % score interval.\n\n"
     << "| kind | detected | SDC | coverage | 95 % interval |\n|---|---|---|---|---|\n";
  for (const auto& kind : kinds) {
    const auto& c = coverage[kind];
    md << "| " << kind << " | " << c["detected"].get<size_t>() << " | " << c["sdc"].get<size_t>() << " | "
       << (c["coverage"].is_number() ? format(c["coverage"].get<double>()) : "–") << " | "
       << (c["coverage"].is_number() ? "[" + format(c["wilson95_low"].get<double>()) + ", " + format(c["wilson95_high"].get<double>()) + "]" : "–")
       << " |\n";
  }
  md << "\n## Detection latency\n\nFrom the fault's start to the first alarm, over the detected trials.\n\n"
     << "| kind | detected | mean (s) | max (s) | SD (s) |\n|---|---|---|---|---|\n";
  std::vector<PlotPanel> panels;
  for (const auto& kind : kinds) {
    const auto& l = latency[kind];
    auto cell = [&](const char* key) { return l[key].is_number() ? format(l[key].get<double>()) : std::string("–"); };
    md << "| " << kind << " | " << l["n"].get<size_t>() << " | " << cell("mean_s") << " | " << cell("max_s") << " | "
       << cell("sd_s") << " |\n";
    if (!tally[kind].latencies_s.empty()) {
      panels.push_back({kind + ": trials per bin", {histogram_series(tally[kind].latencies_s, kind, "#1f5fbf")}});
    }
  }
  if (!panels.empty()) {
    ReportPlots plots(std::max(1, timing.jobs));
    plots.add(dir / "detection_latency.svg", [&](const std::filesystem::path& svg) {
      write_svg_plot(svg, spec.name + ": detection latency per fault kind", panels, "s");
    });
    plots.make_pngs();
    md << "\n![detection latency](detection_latency.svg)\n";
  }
  for (const auto& [title, list] : {std::pair<const char*, const nlohmann::json*>{"Silent data corruption", &sdc_trials},
                                    {"Hangs", &hang_trials}}) {
    md << "\n## " << title << " (" << list->size() << ")\n\n";
    if (list->empty()) md << "None.\n";
    for (const auto& t : *list) {
      md << "- trial " << t["trial"].get<size_t>() << " (" << t["row"].get<std::string>() << "): " << t["reason"].get<std::string>()
         << "\n  `" << t["reproduce"].get<std::string>() << "`\n";
    }
  }
  if (!failed_trials.empty()) {
    md << "\n## Trials without an outcome (" << failed_trials.size() << ")\n\n";
    for (const auto& t : failed_trials) md << "- trial " << t["trial"].get<size_t>() << ": " << t["error"].get<std::string>() << "\n";
  }

  // Pass criteria → JUnit.
  const bool complete = missing == 0 && failed == 0 && !interrupted;
  bool passed = complete;
  nlohmann::json criteria = nlohmann::json::array();
  if (!spec.pass.empty()) {
    JunitSuite suite{"campaign " + spec.name, {}};
    suite.cases.push_back({"campaign." + spec.name, "every trial has an outcome", std::nullopt});
    if (!complete) suite.cases.back().failure = std::to_string(missing) + " missing, " + std::to_string(failed) + " without an outcome";
    md << "\n## Pass criteria\n\n| kinds | criterion | ours | |\n|---|---|---|---|\n";
    for (const auto& c : spec.pass) {
      size_t detected = 0, sdc = 0;
      for (const auto& [kind, t] : tally) {
        if (!kind_matches(c.kinds, kind)) continue;
        detected += t.detected();
        sdc += t.count("sdc");
      }
      nlohmann::json entry = {{"kinds", c.kinds}, {"sdc", sdc}, {"detected", detected}};
      bool ok = true;
      std::string name, value;
      if (c.sdc_at_most) {
        ok = static_cast<double>(sdc) <= *c.sdc_at_most;
        name = "SDC at most " + format(*c.sdc_at_most, 10);
        value = std::to_string(sdc) + " SDC";
        entry["sdc_at_most"] = *c.sdc_at_most;
      } else {
        const Proportion p = wilson_interval(detected, detected + sdc);
        ok = p.trials > 0 && p.share >= *c.coverage_at_least;
        name = "coverage at least " + format(*c.coverage_at_least);
        value = p.trials ? "coverage " + format(p.share, 4) + " [" + format(p.low) + ", " + format(p.high) + "] of " +
                               std::to_string(p.trials)
                         : "no detected or SDC trial: coverage undefined";
        entry["coverage_at_least"] = *c.coverage_at_least;
        entry["coverage"] = p.trials ? nlohmann::json(p.share) : nlohmann::json();
      }
      entry["passed"] = ok;
      passed = passed && ok;
      criteria.push_back(entry);
      suite.cases.push_back({"campaign." + spec.name + "." + c.kinds, name, std::nullopt});
      if (!ok) suite.cases.back().failure = value;
      md << "| " << c.kinds << " | " << name << " | " << value << " | " << (ok ? "pass" : "**FAIL**") << " |\n";
    }
    write_file_atomically(dir / "junit.xml", junit_xml(suite));
  }

  nlohmann::json summary = {
      {"campaign", spec.name},
      {"title", spec.title},
      {"spec_fingerprint", spec.fingerprint},
      {"seed", spec.seed},
      {"random", {{"trial_seeds", "splitmix64(campaign seed + 0x9E3779B97F4A7C15·(row·trials + (j mod seeds) + 1)) for trial j of a row"},
                  {"fault_draws", "xoshiro256** for_stream(campaign seed, 0x4644524157000000 + trial)"},
                  {"within_a_trial", "the run's own streams (summary.json of hil run: random)"}}},
      {"fault_space", spec.faults->exhaustive ? "exhaustive" : "draw"},
      {"seeds_per_row", spec.faults->seeds},
      {"trials_per_row", spec.trials},
      {"trials_expected", expected.size()},
      {"trials_with_result", count.with_result},
      {"trials_missing", missing},
      {"trials_failed", failed},
      {"duplicates_dropped", timing.duplicates_dropped},
      {"transport", spec.transport},
      {"node_timeout_s", spec.node_timeout_s},
      {"interrupted", interrupted},
      {"classes", classes},
      {"outcomes", outcomes},
      {"coverage", coverage},
      {"detection_latency", latency},
      {"sdc_trials", sdc_trials},
      {"hang_trials", hang_trials},
      {"failed_trials", failed_trials},
      {"passed", passed}};
  if (!criteria.empty()) summary["pass"] = criteria;
  if (timing.wall_s > 0) summary["timing"] = timing_json(timing, false);
  write_file_atomically(dir / "summary.json", summary.dump(2) + "\n");
  write_file_atomically(dir / "report.md", md.str());
  return passed;
}

std::string fault_campaign_table(const nlohmann::json& s) {
  std::ostringstream out;
  out << s.value("title", "") << "\n"
      << s.value("trials_with_result", 0) << " of " << s.value("trials_expected", 0) << " trials, "
      << s.value("trials_failed", 0) << " without an outcome";
  if (s.contains("timing")) {
    out << ", " << format(s["timing"]["wall_s"].get<double>()) << " s wall, "
        << format(s["timing"]["trials_per_s"].get<double>()) << " trials/s";
  }
  out << "\n\n" << std::left << std::setw(28) << "kind" << std::right;
  const auto classes = s.value("classes", std::vector<std::string>{});
  for (const auto& c : classes) out << std::setw(c.size() + 2) << c;
  out << std::setw(12) << "coverage" << "\n";
  for (const auto& [kind, o] : s["outcomes"].items()) {
    out << std::left << std::setw(28) << kind << std::right;
    for (const auto& c : classes) out << std::setw(c.size() + 2) << o["counts"].value(c, 0);
    const auto& cov = s["coverage"][kind]["coverage"];
    out << std::setw(12) << (cov.is_number() ? format(cov.get<double>()) : std::string("-")) << "\n";
  }
  out << s["sdc_trials"].size() << " SDC, " << s["hang_trials"].size() << " hang trials (report.md lists them with "
      << "their reproduction commands)\n";
  if (s.contains("pass")) out << "pass criteria: " << (s.value("passed", false) ? "all held" : "NOT all held") << "\n";
  return out.str();
}

}  // namespace hil::harness
