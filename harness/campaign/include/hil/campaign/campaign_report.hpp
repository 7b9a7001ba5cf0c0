// The report of a campaign's results (docs/campaigns.md): per row the paper's statistics of the
// per-trial errors (ME = mean, Max = maximum, SD = sample standard deviation over the trials) beside the
// paper's values and the ratio ours/paper; the growth of the mean orientation error over time fitted
// with eq. 7's form a + b·t + c·t²; summary.json, trials.csv, report.md with SVG/PNG plots, junit.xml.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include <nlohmann/json.hpp>

#include "hil/campaign/campaign.hpp"

namespace hil::harness {

struct ReportTiming {
  double wall_s = 0;  // 0: not measured (a merge)
  size_t trials_run = 0;
  double device_s_run = 0;  // the device time of those trials (not of trials a resume found done)
  int jobs = 1;
  long worker_peak_rss_kb = 0;  // the largest worker's peak resident set (getrusage of the children)
  size_t duplicates_dropped = 0;  // result lines of a trial already recorded (two campaigns in a folder)
  bool prefix_reuse = false;      // --prefix-reuse: trials ran as branches of shared runs
  size_t trials_branched = 0, shared_prefix_runs = 0;
};

// Writes the report of `results` (any order) for the trials `expected`. Returns whether every pass
// criterion held (true when there are none) and every expected trial ran to "ok". Each file is staged and
// renamed into place; throws std::runtime_error naming the first file that cannot be written.
bool write_campaign_report(const CampaignSpec& spec, std::vector<nlohmann::json> results,
                           const std::vector<size_t>& expected, const std::filesystem::path& dir,
                           const ReportTiming& timing, bool interrupted);

// The report of a fault campaign (docs/fault-injection.md, "Campaigns"), written by write_campaign_report
// for a spec with faults: the outcome matrix kind × class, diagnostic coverage per kind with 95 % Wilson
// intervals, the detection latency per kind, every SDC and hang trial with its reproduction command, the
// pass criteria on kinds.
bool write_fault_campaign_report(const CampaignSpec& spec, std::vector<nlohmann::json> results,
                                 const std::vector<size_t>& expected, const std::filesystem::path& dir,
                                 const ReportTiming& timing, bool interrupted);

// A fault campaign's summary.json as text: the outcome matrix and the coverage per kind.
std::string fault_campaign_table(const nlohmann::json& summary);

// The tables of a campaign folder's summary.json as text (what `hil campaign` prints).
std::string read_campaign_table(const std::filesystem::path& dir);

// Least-squares a + b·t + c·t² through (t, y); throws std::invalid_argument for fewer than 3 distinct t.
Eigen::Vector3d fit_quadratic(const std::vector<double>& t, const std::vector<double>& y);

}  // namespace hil::harness
