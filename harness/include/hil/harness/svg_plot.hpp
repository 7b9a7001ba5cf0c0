// Small SVG line plots for a run's folder: one panel per channel, a few series per panel. SVG because
// any browser shows it and it needs no plotting package.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "hil/harness/child_process.hpp"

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

// Text made safe for XML text and attributes (SVG, JUnit), and a number as a short axis label
// (4 significant digits).
std::string xml_escape(const std::string& text);
std::string svg_number(double x);

// Stacked panels sharing the horizontal axis (time unless x_unit says otherwise; PlotSeries::t_s holds
// the abscissa). Long series are thinned to about one point per pixel column.
void write_svg_plot(const std::filesystem::path& file, const std::string& title, const std::vector<PlotPanel>& panels,
                    const std::string& x_unit = "s");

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
inline constexpr ChildLimits kPngToolLimits{std::chrono::seconds(60), 1ull << 30};

}  // namespace hil::harness
