// The one plotting module of the harness: small SVG plots (any browser shows them, no plotting package
// needed) and their PNG copies. Two layouts share one drawing core: stacked time-series panels on a common
// time axis (a run's channels, a campaign's error growth and histograms) and x-y panels with linear or
// logarithmic axes (Bode, static transfer, Allan deviation).
#pragma once

#include <algorithm>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "hil/report/child_process.hpp"


namespace hil::harness {

struct PlotSeries {
  std::string label;
  std::string colour;           // SVG colour
  std::vector<double> t_s, value;
};

struct PlotPanel {
  std::string title;            // e.g. "gyro_z [deg/s]"
  std::vector<PlotSeries> series;
};

// A series of any length thinned, as it arrives point by point, to a bounded number of points that keeps
// its shape on a screen: the time axis is cut into buckets of equal width, and each bucket keeps the
// lowest and the highest of its points (in their time order), so that a one-sample spike stays visible.
// The width doubles (neighbouring buckets merge) whenever the series outgrows 2·buckets of them, so the
// span need not be known in advance; memory stays O(buckets). Non-finite values are left out.
class SeriesDecimator {
 public:
  // Half the plots' 810-pixel plot area: between 405 and 810 buckets after the doublings, so at most two
  // points (a bucket's lowest and highest) per pixel column, which is all a screen or the PNG can show.
  static constexpr size_t kScreenBuckets = 405;
  explicit SeriesDecimator(size_t buckets = kScreenBuckets) : buckets_(std::max<size_t>(buckets, 1)) {}
  // A point; t is expected not to decrease (an earlier t joins the first bucket).
  void add(double t, double value);
  size_t points_seen() const { return seen_; }
  // The kept points in time order: at most 4·buckets + 2 (the first and the
  // last point are kept too), and every point when there were no more than that.
  PlotSeries series(const std::string& label, const std::string& colour) const;

 private:
  struct Bucket {
    double t_lo = 0, v_lo = 0, t_hi = 0, v_hi = 0;
    bool used = false;
  };
  void add_to_grid(double t, double value);
  void merge_pairs();
  size_t buckets_;
  size_t seen_ = 0;
  double first_t_ = 0, first_v_ = 0, last_t_ = 0, last_v_ = 0;
  double t0_ = 0, width_ = 0;           // width 0: still holding the points themselves
  std::vector<double> raw_t_, raw_v_;   // the first 4·buckets points, kept whole
  std::vector<Bucket> grid_;
};

// Text made safe for XML text and attributes (SVG, JUnit), and a number as a short axis label
// (4 significant digits).
std::string xml_escape(const std::string& text);
std::string svg_number(double x);

// Stacked panels sharing the horizontal axis (time unless x_unit says otherwise; PlotSeries::t_s holds
// the abscissa). A series of more than 4000 points is thinned to the lowest and highest point of each
// pixel column (SeriesDecimator), so that its spikes stay visible.
void write_svg_plot(const std::filesystem::path& file, const std::string& title, const std::vector<PlotPanel>& panels,
                    const std::string& x_unit = "s");

// X-y panels, each with its own axes, linear or logarithmic (points ≤ 0 are left out of a log axis).
struct XySeries {
  std::string label, colour;
  std::vector<double> x, y;
  bool markers = false;  // dots instead of a line
  bool dashed = false;
};

struct XyPanel {
  std::string title, x_label;
  bool log_x = false, log_y = false;
  std::vector<XySeries> series;
};

void write_xy_svg(const std::filesystem::path& file, const std::string& title, const std::vector<XyPanel>& panels);

// A histogram of `values` as a step line (counts per bin against the value), √n bins within [5, 40].
PlotSeries histogram_series(const std::vector<double>& values, const std::string& label, const std::string& colour);

// PNG copies of the plots, by rsvg-convert (Debian's librsvg2-bin).
std::optional<std::filesystem::path> find_on_path(const std::string& program);
// The tool's path; throws std::runtime_error naming the package when it is missing.
std::filesystem::path require_rsvg_convert();
// Converts `svg` to `png` with `tool` within kPngToolLimits; throws ChildError naming the tool and the file
// when it cannot (it ran out of time or memory, or failed).
void svg_to_png(const std::filesystem::path& tool, const std::filesystem::path& svg, const std::filesystem::path& png);
// svg_to_png, with a failure returned as a warning's text instead of thrown: a plot that cannot be made
// never fails or hangs the command that wanted it.
std::optional<std::string> svg_to_png_or_warning(const std::filesystem::path& tool, const std::filesystem::path& svg,
                                                 const std::filesystem::path& png);

// Bounds of one SVG-to-PNG conversion: a few hundred milliseconds and tens of MB for the plots the
// harness draws; a pathological SVG (a megabyte-long title) would otherwise run for minutes at gigabytes.
inline const ChildLimits kPngToolLimits{std::chrono::seconds(60), 1ull << 30};
// The PNG beside `svg` (same name, .png) when rsvg-convert is installed; the warning's text when it could
// not be made, nothing otherwise.
std::optional<std::string> png_beside(const std::filesystem::path& svg);
// The PNGs beside `svgs`, made by up to `parallel` rsvg-convert processes at once, each within
// kPngToolLimits and written under its staging name, renamed when whole. One warning per PNG that could
// not be made (none written), in the order of `svgs`; nothing when rsvg-convert is not installed.
std::vector<std::string> pngs_beside(const std::vector<std::filesystem::path>& svgs, int parallel);

}  // namespace hil::harness
