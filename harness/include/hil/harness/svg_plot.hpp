// Small SVG line plots for a run's folder: one panel per channel, a few series per panel. SVG because
// any browser shows it and it needs no plotting package.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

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
void svg_to_png(const std::filesystem::path& tool, const std::filesystem::path& svg, const std::filesystem::path& png);

}  // namespace hil::harness
