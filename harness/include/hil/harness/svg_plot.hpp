// Small SVG line plots for a run's folder: one panel per channel, a few series per panel. SVG because
// any browser shows it and it needs no plotting package.
#pragma once

#include <filesystem>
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

// Text made safe for SVG (&, <, >), and a number as a short axis label (4 significant digits).
std::string svg_escape(const std::string& text);
std::string svg_number(double x);

// Stacked panels sharing the time axis. Long series are thinned to about one point per pixel column.
void write_svg_plot(const std::filesystem::path& file, const std::string& title, const std::vector<PlotPanel>& panels);

}  // namespace hil::harness
