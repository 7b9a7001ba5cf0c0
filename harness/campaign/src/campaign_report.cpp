#include "hil/campaign/campaign_report.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "campaign_files.hpp"
#include "report_parts.hpp"
#include "hil/report/csv.hpp"
#include "hil/report/junit.hpp"
#include "hil/report/plot.hpp"
#include "hil/report/statistics.hpp"
#include "hil/report/file_io.hpp"

namespace hil::harness {
namespace {

// Eq. 7 (section III.B): the residual orientation error after drift correction, deg with t in s.
constexpr double kEq7A = 0.02, kEq7B = 0.03, kEq7C = 0.0001;

nlohmann::json optional_json(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(); }
nlohmann::json ratio_json(double ours, const std::optional<double>& paper) {
  return paper && *paper > 0 ? nlohmann::json(ours / *paper) : nlohmann::json();
}

using hil::harness::format;  // report_parts.hpp's, beside the overload for a figure the paper may lack
std::string format(const std::optional<double>& x) { return x ? format(*x) : "–"; }

}  // namespace

std::string format(double x, int precision) {
  std::ostringstream s;
  s << std::setprecision(precision) << x;
  return s.str();
}

nlohmann::json timing_json(const ReportTiming& timing, bool device_rate) {
  nlohmann::json t = {{"wall_s", timing.wall_s},
                      {"trials_run", timing.trials_run},
                      {"jobs", timing.jobs},
                      {"trials_per_s", static_cast<double>(timing.trials_run) / timing.wall_s},
                      {"worker_peak_rss_kb", timing.worker_peak_rss_kb}};
  if (device_rate) t["device_s_per_wall_s_per_job"] = timing.device_s_run / timing.wall_s / std::max(1, timing.jobs);
  if (timing.prefix_reuse) {
    t["prefix_reuse"] = {{"trials_branched", timing.trials_branched}, {"shared_runs", timing.shared_prefix_runs}};
  }
  return t;
}

TrialCount sort_and_count_trials(std::vector<nlohmann::json>& results, const std::vector<size_t>& expected) {
  std::sort(results.begin(), results.end(),
            [](const auto& a, const auto& b) { return a.at("trial").template get<size_t>() < b.at("trial").template get<size_t>(); });
  std::set<size_t> present;
  for (const auto& r : results) present.insert(r.at("trial").get<size_t>());
  TrialCount count{present.size(), 0};
  for (size_t k : expected) count.missing += present.count(k) ? 0 : 1;
  return count;
}

void ReportPlots::add(const std::filesystem::path& svg, const std::function<void(const std::filesystem::path&)>& draw) {
  write_staged(svg, draw);
  svgs_.push_back(svg);
}

void ReportPlots::make_pngs() {
  for (const std::string& warning : pngs_beside(svgs_, parallel_)) std::cerr << "warning: " << warning << "\n";
  svgs_.clear();
}

namespace {

// The displacement candidates of a row's ok trials (run_trial's displacement_candidates_m): ME, Max and
// SD over the trials of each, and their ratios to the paper's displacement figures.
nlohmann::json candidate_statistics(const std::vector<nlohmann::json>& results, const CampaignRow& row) {
  std::map<std::string, std::vector<double>> values;
  for (const auto& r : results) {
    if (r.value("row", "") != row.name || r.value("status", "") != "ok" || !r.contains("displacement_candidates_m")) continue;
    for (const auto& [name, value] : r["displacement_candidates_m"].items()) values[name].push_back(value.get<double>());
  }
  nlohmann::json out = nlohmann::json::object();
  const auto& p = row.paper;
  for (const auto& [name, v] : values) {
    const Statistics s = statistics_of(v);
    out[name] = {{"me_displacement_m", s.me}, {"max_displacement_m", s.max}, {"sd_displacement_m", s.sd},
                 {"trials", s.n},
                 {"ratio", {{"me_displacement_m", ratio_json(s.me, p.me_displacement_m)},
                            {"max_displacement_m", ratio_json(s.max, p.max_displacement_m)},
                            {"sd_displacement_m", ratio_json(s.sd, p.sd_displacement_m)}}}};
  }
  return out;
}

// One table of every row's candidates beside its own figure and the paper's.
void write_candidates_table(std::ostream& md, const nlohmann::json& rows) {
  md << "## Displacement by candidate definition\n\n"
        "`as_defined` is |p_est − p_true| (the table above); the others are defined in "
        "docs/reproduction.md, \"Displacement\". Metres; ours/paper in brackets.\n\n"
        "| row | definition | ME disp | Max disp | SD disp |\n|---|---|---|---|---|\n";
  auto cell = [](const nlohmann::json& stats, const nlohmann::json& ratios, const char* key) {
    std::string text = format(stats[key].get<double>());
    if (!ratios.is_null() && !ratios[key].is_null()) text += " (" + format(ratios[key].get<double>(), 2) + ")";
    return text;
  };
  for (const auto& entry : rows) {
    if (!entry.contains("displacement_candidates")) continue;
    const std::string name = entry["name"];
    md << "| " << name << " | as_defined | " << cell(entry["ours"], entry["ratio"], "me_displacement_m") << " | "
       << cell(entry["ours"], entry["ratio"], "max_displacement_m") << " | "
       << cell(entry["ours"], entry["ratio"], "sd_displacement_m") << " |\n";
    for (const auto& [candidate, stats] : entry["displacement_candidates"].items()) {
      md << "| | " << candidate << " | " << cell(stats, stats["ratio"], "me_displacement_m") << " | "
         << cell(stats, stats["ratio"], "max_displacement_m") << " | " << cell(stats, stats["ratio"], "sd_displacement_m")
         << " |\n";
    }
  }
  md << "\n";
}

}  // namespace

Eigen::Vector3d fit_quadratic(const std::vector<double>& t, const std::vector<double>& y) {
  std::set<double> distinct(t.begin(), t.end());
  if (distinct.size() < 3 || t.size() != y.size()) throw std::invalid_argument("quadratic fit: fewer than 3 distinct times");
  Eigen::MatrixXd a(static_cast<Eigen::Index>(t.size()), 3);
  Eigen::VectorXd b(static_cast<Eigen::Index>(t.size()));
  for (size_t i = 0; i < t.size(); ++i) {
    a.row(static_cast<Eigen::Index>(i)) << 1.0, t[i], t[i] * t[i];
    b(static_cast<Eigen::Index>(i)) = y[i];
  }
  return a.colPivHouseholderQr().solve(b);
}

bool write_campaign_report(const CampaignSpec& spec, std::vector<nlohmann::json> results,
                           const std::vector<size_t>& expected, const std::filesystem::path& dir,
                           const ReportTiming& timing, bool interrupted) {
  if (spec.faults) return write_fault_campaign_report(spec, std::move(results), expected, dir, timing, interrupted);
  const TrialCount count = sort_and_count_trials(results, expected);
  const size_t missing = count.missing;
  // The PNGs converted side by side, as many at once as the campaign had workers.
  ReportPlots plots(std::max(1, timing.jobs));

  // trials.csv: every trial, in trial order.
  write_staged(dir / "trials.csv", [&](const std::filesystem::path& staged) {
    CsvWriter csv(staged,
                  {"trial", "row", "seed", "status", "angle_error_deg", "displacement_error_m", "angle_error_max_deg",
                   "angle_error_final_deg", "displacement_error_max_m", "displacement_error_final_m", "packets_sent",
                   "packets_received", "crc_rejected", "sequence_gaps"});
    for (const auto& r : results) {
      csv.add(static_cast<int64_t>(r.at("trial").get<size_t>()));
      csv.add(r.value("row", ""));
      csv.add(std::to_string(r.value("seed", uint64_t{0})));
      csv.add(r.value("status", ""));
      for (const char* key : {"angle_error_deg", "displacement_error_m", "angle_error_max_deg", "angle_error_final_deg",
                              "displacement_error_max_m", "displacement_error_final_m"}) {
        if (r.contains(key)) csv.add(r[key].get<double>());
        else csv.add(std::string());
      }
      const auto radio = r.value("radio", nlohmann::json::object());
      for (const char* key : {"packets_sent", "packets_received", "crc_rejected", "sequence_gaps"}) {
        csv.add(static_cast<int64_t>(radio.value(key, 0)));
      }
      csv.end_row();
    }
    csv.close();
  });

  nlohmann::json rows = nlohmann::json::array();
  std::ostringstream md;
  md << "# " << spec.title << "\n\n"
     << "Campaign `" << spec.name << "`, seed " << spec.seed << ", " << spec.trials << " trials per row"
     << " (per-trial seeds: splitmix64 of the campaign seed and the trial index). Errors per trial: the "
     << (spec.error_statistic == "max" ? "maximum over the interval" : "value at the end of the interval")
     << " of the geodesic orientation error and of the displacement error (docs/campaigns.md). ME = mean, "
        "Max = maximum, SD = standard deviation over the trials.\n\n";
  if (missing > 0) md << "**" << missing << " of " << expected.size() << " trials have no result yet.**\n\n";
  if (interrupted) md << "**The campaign was interrupted; `--resume` continues it.**\n\n";
  md << "| row | | ME angle (deg) | Max angle (deg) | SD angle (deg) | ME disp (m) | Max disp (m) | SD disp (m) | trials |\n"
     << "|---|---|---|---|---|---|---|---|---|\n";
  std::map<std::string, double> statistic_values;  // "row/statistic" for the pass criteria
  size_t failed_trials = 0;
  for (const auto& row : spec.rows) {
    std::vector<double> angle, displacement;
    std::map<double, std::vector<double>> series;  // t → angle errors of the ok trials
    size_t failed = 0;
    for (const auto& r : results) {
      if (r.value("row", "") != row.name) continue;
      if (r.value("status", "") != "ok") {
        ++failed;
        continue;
      }
      angle.push_back(r.at("angle_error_deg").get<double>());
      displacement.push_back(r.at("displacement_error_m").get<double>());
      if (r.contains("series")) {
        const auto& t = r["series"]["t_s"];
        const auto& e = r["series"]["angle_error_deg"];
        for (size_t i = 0; i < t.size() && i < e.size(); ++i) series[t[i].get<double>()].push_back(e[i].get<double>());
      }
    }
    failed_trials += failed;
    const Statistics a = statistics_of(angle), d = statistics_of(displacement);
    const auto& p = row.paper;
    for (auto [key, value] : std::initializer_list<std::pair<const char*, double>>{
             {"me_angle_deg", a.me}, {"max_angle_deg", a.max}, {"sd_angle_deg", a.sd},
             {"me_displacement_m", d.me}, {"max_displacement_m", d.max}, {"sd_displacement_m", d.sd}}) {
      statistic_values[row.name + "/" + key] = value;
    }
    nlohmann::json entry = {
        {"name", row.name},
        {"scenario", row.scenario_file.filename().string()},
        {"duration_s", row.scenario.duration_s},
        {"trials_ok", a.n},
        {"trials_failed", failed},
        {"ours", {{"me_angle_deg", a.me}, {"max_angle_deg", a.max}, {"sd_angle_deg", a.sd},
                  {"me_displacement_m", d.me}, {"max_displacement_m", d.max}, {"sd_displacement_m", d.sd}}},
        {"paper", {{"me_angle_deg", optional_json(p.me_angle_deg)}, {"max_angle_deg", optional_json(p.max_angle_deg)},
                   {"sd_angle_deg", optional_json(p.sd_angle_deg)}, {"me_displacement_m", optional_json(p.me_displacement_m)},
                   {"max_displacement_m", optional_json(p.max_displacement_m)},
                   {"sd_displacement_m", optional_json(p.sd_displacement_m)}}},
        {"ratio", {{"me_angle_deg", ratio_json(a.me, p.me_angle_deg)}, {"max_angle_deg", ratio_json(a.max, p.max_angle_deg)},
                   {"sd_angle_deg", ratio_json(a.sd, p.sd_angle_deg)},
                   {"me_displacement_m", ratio_json(d.me, p.me_displacement_m)},
                   {"max_displacement_m", ratio_json(d.max, p.max_displacement_m)},
                   {"sd_displacement_m", ratio_json(d.sd, p.sd_displacement_m)}}}};
    if (spec.displacement_candidates) entry["displacement_candidates"] = candidate_statistics(results, row);
    md << "| " << row.name << " | ours | " << format(a.me) << " | " << format(a.max) << " | " << format(a.sd) << " | "
       << format(d.me) << " | " << format(d.max) << " | " << format(d.sd) << " | " << a.n
       << (failed ? " (+" + std::to_string(failed) + " failed)" : "") << " |\n";
    md << "| | paper | " << format(p.me_angle_deg) << " | " << format(p.max_angle_deg) << " | " << format(p.sd_angle_deg)
       << " | " << format(p.me_displacement_m) << " | " << format(p.max_displacement_m) << " | "
       << format(p.sd_displacement_m) << " | |\n";
    auto ratio = [](double ours, const std::optional<double>& paper) {
      return paper && *paper > 0 ? format(ours / *paper, 2) : std::string("–");
    };
    md << "| | ours/paper | " << ratio(a.me, p.me_angle_deg) << " | " << ratio(a.max, p.max_angle_deg) << " | "
       << ratio(a.sd, p.sd_angle_deg) << " | " << ratio(d.me, p.me_displacement_m) << " | "
       << ratio(d.max, p.max_displacement_m) << " | " << ratio(d.sd, p.sd_displacement_m) << " | |\n";

    // The growth of the mean orientation error over time, against eq. 7's form.
    std::vector<double> t, mean, sd_band_hi, sd_band_lo;
    for (const auto& [time, values] : series) {
      if (time <= 0) continue;
      const Statistics s = statistics_of(values);
      t.push_back(time);
      mean.push_back(s.me);
      sd_band_hi.push_back(s.me + s.sd);
      sd_band_lo.push_back(s.me - s.sd);
    }
    if (t.size() >= 3) {
      const Eigen::Vector3d c = fit_quadratic(t, mean);
      entry["growth"] = {{"t_s", t},
                         {"mean_angle_error_deg", mean},
                         {"fit", {{"a_deg", c[0]}, {"b_deg_per_s", c[1]}, {"c_deg_per_s2", c[2]}}},
                         {"paper_eq7", {{"a_deg", kEq7A}, {"b_deg_per_s", kEq7B}, {"c_deg_per_s2", kEq7C}}}};
      std::vector<double> eq7(t.size()), fitted(t.size());
      for (size_t i = 0; i < t.size(); ++i) {
        eq7[i] = kEq7A + kEq7B * t[i] + kEq7C * t[i] * t[i];
        fitted[i] = c[0] + c[1] * t[i] + c[2] * t[i] * t[i];
      }
      plots.add(dir / ("growth_" + row.name + ".svg"), [&](const std::filesystem::path& svg) {
        write_svg_plot(svg, spec.name + " / " + row.name + ": orientation error over time",
                       {{"angle error [deg]",
                         {{"mean + SD", "#bbbbbb", t, sd_band_hi},
                          {"mean − SD", "#bbbbbb", t, sd_band_lo},
                          {"eq. 7 (paper)", "#c0392b", t, eq7},
                          {"fit a + bt + ct²", "#27ae60", t, fitted},
                          {"mean over trials", "#1f5fbf", t, mean}}}});
      });
    }
    if (!angle.empty()) {
      plots.add(dir / ("angle_errors_" + row.name + ".svg"), [&](const std::filesystem::path& svg) {
        write_svg_plot(svg, spec.name + " / " + row.name + ": distribution of the angle error over trials",
                       {{"trials per bin", {histogram_series(angle, "angle error", "#1f5fbf")}}}, "deg");
      });
      plots.add(dir / ("displacement_errors_" + row.name + ".svg"), [&](const std::filesystem::path& svg) {
        write_svg_plot(svg, spec.name + " / " + row.name + ": distribution of the displacement error over trials",
                       {{"trials per bin", {histogram_series(displacement, "displacement error", "#1f5fbf")}}}, "m");
      });
    }
    rows.push_back(entry);
  }
  md << "\n";
  plots.make_pngs();
  if (spec.displacement_candidates) write_candidates_table(md, rows);
  for (const auto& entry : rows) {
    const std::string name = entry["name"];
    md << "## " << name << "\n\n";
    if (entry.contains("growth")) {
      const auto& f = entry["growth"]["fit"];
      md << "Mean orientation error over time fitted with eq. 7's form: Δθ(t) = " << format(f["a_deg"].get<double>())
         << " + " << format(f["b_deg_per_s"].get<double>()) << "·t + " << format(f["c_deg_per_s2"].get<double>())
         << "·t² deg (paper: 0.02 + 0.03·t + 0.0001·t²).\n\n"
         << "![growth](growth_" << name << ".svg)\n\n";
    }
    md << "![angle errors](angle_errors_" << name << ".svg) ![displacement errors](displacement_errors_" << name
       << ".svg)\n\n";
  }

  // Pass criteria → JUnit for CI.
  bool passed = missing == 0 && failed_trials == 0 && !interrupted;
  nlohmann::json criteria = nlohmann::json::array();
  if (!spec.pass.empty()) {
    JunitSuite suite{"campaign " + spec.name, {}};
    const bool complete = missing == 0 && failed_trials == 0 && !interrupted;
    suite.cases.push_back({"campaign." + spec.name, "every trial ran", std::nullopt});
    if (!complete) {
      suite.cases.back().failure = std::to_string(missing) + " missing, " + std::to_string(failed_trials) + " failed";
    }
    for (const auto& c : spec.pass) {
      const double value = statistic_values[c.row + "/" + c.statistic];
      const bool ok = value < c.below;
      passed = passed && ok;
      criteria.push_back({{"row", c.row}, {"statistic", c.statistic}, {"below", c.below}, {"value", value}, {"passed", ok}});
      suite.cases.push_back({"campaign." + spec.name + "." + c.row, c.statistic + " below " + format(c.below), std::nullopt});
      if (!ok) suite.cases.back().failure = c.statistic + " = " + format(value, 6);
    }
    write_file_atomically(dir / "junit.xml", junit_xml(suite));
    md << "## Pass criteria\n\n| row | statistic | below | ours | |\n|---|---|---|---|---|\n";
    for (const auto& c : criteria) {
      md << "| " << c["row"].get<std::string>() << " | " << c["statistic"].get<std::string>() << " | "
         << format(c["below"].get<double>()) << " | " << format(c["value"].get<double>()) << " | "
         << (c["passed"].get<bool>() ? "pass" : "**FAIL**") << " |\n";
    }
    md << "\n";
  }

  nlohmann::json summary = {
      {"campaign", spec.name},
      {"title", spec.title},
      {"spec_fingerprint", spec.fingerprint},
      {"seed", spec.seed},
      {"random", {{"trial_seeds", "splitmix64(campaign seed + 0x9E3779B97F4A7C15·(trial + 1))"},
                  {"within_a_trial", "the run's own streams (summary.json of hil run: random)"}}},
      {"trials_per_row", spec.trials},
      {"trials_expected", expected.size()},
      {"trials_with_result", count.with_result},
      {"trials_missing", missing},
      {"trials_failed", failed_trials},
      {"duplicates_dropped", timing.duplicates_dropped},
      {"error_statistic", spec.error_statistic},
      {"transport", spec.transport},
      {"node_timeout_s", spec.node_timeout_s},
      {"interrupted", interrupted},
      {"rows", rows},
      {"passed", passed}};
  if (!criteria.empty()) summary["pass"] = criteria;
  if (timing.wall_s > 0) summary["timing"] = timing_json(timing, true);
  write_file_atomically(dir / "summary.json", summary.dump(2) + "\n");
  write_file_atomically(dir / "report.md", md.str());
  return passed;
}

std::string read_campaign_table(const std::filesystem::path& dir) {
  std::ifstream in(dir / "summary.json");
  const auto s = nlohmann::json::parse(in, nullptr, false);
  if (s.is_discarded()) return "(no summary.json in " + dir.string() + ")\n";
  if (s.contains("outcomes")) return fault_campaign_table(s);
  std::ostringstream out;
  out << s.value("title", "") << "\n"
      << s.value("trials_with_result", 0) << " of " << s.value("trials_expected", 0) << " trials, "
      << s.value("trials_failed", 0) << " failed";
  if (s.contains("timing")) {
    out << ", " << format(s["timing"]["wall_s"].get<double>()) << " s wall, "
        << format(s["timing"]["trials_per_s"].get<double>()) << " trials/s";
  }
  out << "\n\n" << std::left << std::setw(26) << "row" << std::setw(11) << "" << std::right << std::setw(10) << "ME deg"
      << std::setw(10) << "Max deg" << std::setw(10) << "SD deg" << std::setw(11) << "ME m" << std::setw(11) << "Max m"
      << std::setw(11) << "SD m" << "\n";
  const char* keys[6] = {"me_angle_deg", "max_angle_deg", "sd_angle_deg", "me_displacement_m", "max_displacement_m",
                         "sd_displacement_m"};
  for (const auto& row : s["rows"]) {
    for (const char* which : {"ours", "paper", "ratio"}) {
      out << std::left << std::setw(26) << (std::string(which) == "ours" ? row.value("name", "") : "") << std::setw(11)
          << (std::string(which) == "ratio" ? "ours/paper" : which) << std::right;
      for (int k = 0; k < 6; ++k) {
        const auto& v = row[which][keys[k]];
        out << std::setw(k < 3 ? 10 : 11) << (v.is_number() ? format(v.get<double>()) : std::string("-"));
      }
      out << "\n";
    }
  }
  if (s.contains("pass")) out << "pass criteria: " << (s.value("passed", false) ? "all held" : "NOT all held") << "\n";
  return out.str();
}

}  // namespace hil::harness
