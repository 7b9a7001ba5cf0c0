// What both campaign reports (the paper's tables, fault campaigns) are written with (private to hil_campaign).
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace hil::harness {

// A report's plots: each SVG drawn by `draw` at once, staged and renamed; their PNG copies (when
// rsvg-convert is installed) made together by make_pngs(), up to `parallel` conversions at a time. The
// tables are the report: a PNG that cannot be made is said on stderr, not fatal.
class ReportPlots {
 public:
  explicit ReportPlots(int parallel) : parallel_(parallel) {}
  void add(const std::filesystem::path& svg, const std::function<void(const std::filesystem::path&)>& draw);
  void make_pngs();

 private:
  int parallel_;
  std::vector<std::filesystem::path> svgs_;
};

// A number as the report's tables print it: `precision` significant digits.
std::string format(double x, int precision = 3);

// Sorts `results` by trial and counts them against the trials the report expects.
struct TrialCount {
  std::size_t with_result = 0;  // distinct trials with a result
  std::size_t missing = 0;      // expected trials without one
};
TrialCount sort_and_count_trials(std::vector<nlohmann::json>& results, const std::vector<std::size_t>& expected);

struct ReportTiming;  // hil/campaign/campaign_report.hpp
// summary.json's "timing" block; null for a report without timing (a merge). `device_rate` adds the
// device seconds per wall second per job (the paper's tables).
nlohmann::json timing_json(const ReportTiming& timing, bool device_rate);

}  // namespace hil::harness
