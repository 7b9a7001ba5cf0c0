#include "hil/harness/svg_plot.hpp"
#include "file_io.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>


namespace hil::harness {

namespace {

constexpr double kWidth = 900, kPanelHeight = 150, kLeft = 70, kRight = 20, kTop = 40, kGap = 45;

}  // namespace

std::string xml_escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else if (c == '"') out += "&quot;";
    else if (c == '\'') out += "&apos;";
    else out += c;
  }
  return out;
}

std::string svg_number(double x) {
  std::ostringstream s;
  s << std::setprecision(4) << x;
  return s.str();
}

void write_svg_plot(const std::filesystem::path& file, const std::string& title, const std::vector<PlotPanel>& panels,
                    const std::string& x_unit) {
  double t0 = std::numeric_limits<double>::infinity(), t1 = -t0;
  for (const auto& panel : panels) {
    for (const auto& s : panel.series) {
      if (s.t_s.empty()) continue;
      t0 = std::min(t0, s.t_s.front());
      t1 = std::max(t1, s.t_s.back());
    }
  }
  if (!(t1 > t0)) t1 = t0 + 1;
  const double plot_w = kWidth - kLeft - kRight;
  const double height = kTop + static_cast<double>(panels.size()) * (kPanelHeight + kGap);
  std::ostringstream svg;
  svg << "<svg xmlns='http://www.w3.org/2000/svg' width='" << kWidth << "' height='" << height
      << "' font-family='sans-serif' font-size='12'>\n<rect width='100%' height='100%' fill='white'/>\n"
      << "<text x='" << kLeft << "' y='22' font-size='15'>" << xml_escape(title) << "</text>\n";
  for (size_t p = 0; p < panels.size(); ++p) {
    const auto& panel = panels[p];
    const double y_top = kTop + static_cast<double>(p) * (kPanelHeight + kGap) + 15;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const auto& s : panel.series) {
      for (double v : s.value) {
        if (!std::isfinite(v)) continue;
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    }
    if (!(hi > lo)) {
      const double mid = std::isfinite(lo) ? lo : 0.0;
      lo = mid - 1;
      hi = mid + 1;
    }
    const double pad = 0.05 * (hi - lo);
    lo -= pad;
    hi += pad;
    auto x_of = [&](double t) { return kLeft + (t - t0) / (t1 - t0) * plot_w; };
    auto y_of = [&](double v) { return y_top + (hi - v) / (hi - lo) * kPanelHeight; };
    svg << "<rect x='" << kLeft << "' y='" << y_top << "' width='" << plot_w << "' height='" << kPanelHeight
        << "' fill='none' stroke='#888'/>\n";
    svg << "<text x='" << kLeft << "' y='" << y_top - 4 << "'>" << xml_escape(panel.title) << "</text>\n";
    svg << "<text x='" << kLeft - 6 << "' y='" << y_top + 10 << "' text-anchor='end'>" << svg_number(hi) << "</text>\n";
    svg << "<text x='" << kLeft - 6 << "' y='" << y_top + kPanelHeight << "' text-anchor='end'>" << svg_number(lo)
        << "</text>\n";
    svg << "<text x='" << kLeft << "' y='" << y_top + kPanelHeight + 14 << "'>" << svg_number(t0) << " " << xml_escape(x_unit) << "</text>\n";
    svg << "<text x='" << kLeft + plot_w << "' y='" << y_top + kPanelHeight + 14 << "' text-anchor='end'>"
        << svg_number(t1) << " " << xml_escape(x_unit) << "</text>\n";
    double legend_x = kLeft + plot_w;
    for (auto it = panel.series.rbegin(); it != panel.series.rend(); ++it) {
      svg << "<text x='" << legend_x << "' y='" << y_top - 4 << "' text-anchor='end' fill='" << it->colour << "'>"
          << xml_escape(it->label) << "</text>\n";
      legend_x -= 6.6 * static_cast<double>(it->label.size()) + 20;
    }
    for (const auto& s : panel.series) {
      if (s.t_s.size() != s.value.size()) throw std::invalid_argument("plot series " + s.label + ": t and value differ in length");
      const size_t stride = std::max<size_t>(1, s.t_s.size() / 2000);
      svg << "<polyline fill='none' stroke='" << s.colour << "' stroke-width='1.2' points='";
      for (size_t i = 0; i < s.t_s.size(); i += stride) {
        svg << std::fixed << std::setprecision(1) << x_of(s.t_s[i]) << ',' << y_of(s.value[i]) << ' ';
      }
      svg << std::defaultfloat << std::setprecision(6) << "'/>\n";
    }
  }
  svg << "</svg>\n";
  write_file(file, svg.str());
}

std::optional<std::filesystem::path> find_on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return std::nullopt;
  std::stringstream dirs(path);
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) continue;
    const auto candidate = std::filesystem::path(dir) / program;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return std::nullopt;
}

std::filesystem::path require_rsvg_convert() {
  const auto tool = find_on_path("rsvg-convert");
  if (!tool) {
    throw std::runtime_error("rsvg-convert not found on PATH: it converts the plots to PNG; install the Debian package "
                             "librsvg2-bin (apt-get install librsvg2-bin)");
  }
  return *tool;
}

void svg_to_png(const std::filesystem::path& tool, const std::filesystem::path& svg, const std::filesystem::path& png) {
  // The file's own name: a run's folder is still under its temporary name while its plots are made.
  const std::string what = tool.filename().string() + " converting " + svg.filename().string() + " to PNG";
  run_tool({tool.string(), "--format=png", "--background-color=white", "-o", png.string(), svg.string()}, kPngToolLimits,
           what);
  if (!std::filesystem::exists(png)) throw ChildError(what + ": " + png.string() + " was not written");
}

std::optional<std::string> svg_to_png_or_warning(const std::filesystem::path& tool, const std::filesystem::path& svg,
                                                 const std::filesystem::path& png) {
  try {
    svg_to_png(tool, svg, png);
    return std::nullopt;
  } catch (const ChildError& e) {
    std::error_code ignored;
    std::filesystem::remove(png, ignored);  // no half-written picture
    return std::string(e.what());
  }
}

}  // namespace hil::harness
