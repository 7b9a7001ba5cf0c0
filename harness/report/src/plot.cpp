#include "hil/report/plot.hpp"
#include "hil/report/file_io.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <list>
#include <sstream>
#include <stdexcept>
#include <thread>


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

namespace {

// The document's head: size, white background, the title at the top left.
void open_svg(std::ostringstream& svg, double width, double height, double left, const std::string& title) {
  svg << "<svg xmlns='http://www.w3.org/2000/svg' width='" << width << "' height='" << height
      << "' font-family='sans-serif' font-size='12'>\n<rect width='100%' height='100%' fill='white'/>\n"
      << "<text x='" << left << "' y='22' font-size='15'>" << xml_escape(title) << "</text>\n";
}

}  // namespace

void SeriesDecimator::add(double t, double value) {
  if (!std::isfinite(t) || !std::isfinite(value)) return;
  if (seen_ == 0) first_t_ = t, first_v_ = value;
  last_t_ = t, last_v_ = value;
  ++seen_;
  if (width_ == 0) {
    raw_t_.push_back(t);
    raw_v_.push_back(value);
    if (raw_t_.size() <= 4 * buckets_) return;
    // Too many to keep whole: from now on, buckets over the span seen so far.
    t0_ = raw_t_.front();
    width_ = (raw_t_.back() - t0_) / static_cast<double>(buckets_);
    if (!(width_ > 0)) width_ = std::max(std::abs(t0_), 1.0) * 1e-12;
    std::vector<double> ts, vs;
    ts.swap(raw_t_);
    vs.swap(raw_v_);
    for (size_t i = 0; i < ts.size(); ++i) add_to_grid(ts[i], vs[i]);
    return;
  }
  add_to_grid(t, value);
}

void SeriesDecimator::add_to_grid(double t, double value) {
  const double offset = (t - t0_) / width_;
  double index = offset > 0 ? std::floor(offset) : 0.0;
  while (index >= static_cast<double>(2 * buckets_)) {
    merge_pairs();
    index = std::floor((t - t0_) / width_);
  }
  const auto i = static_cast<size_t>(index);
  if (grid_.size() <= i) grid_.resize(i + 1);
  Bucket& b = grid_[i];
  if (!b.used) {
    b = {t, value, t, value, true};
    return;
  }
  // Ties keep the earlier point.
  if (value < b.v_lo) b.t_lo = t, b.v_lo = value;
  if (value > b.v_hi) b.t_hi = t, b.v_hi = value;
}

void SeriesDecimator::merge_pairs() {
  std::vector<Bucket> merged((grid_.size() + 1) / 2);
  for (size_t i = 0; i < grid_.size(); ++i) {
    const Bucket& b = grid_[i];
    if (!b.used) continue;
    Bucket& m = merged[i / 2];
    if (!m.used) {
      m = b;
      continue;
    }
    if (b.v_lo < m.v_lo) m.t_lo = b.t_lo, m.v_lo = b.v_lo;
    if (b.v_hi > m.v_hi) m.t_hi = b.t_hi, m.v_hi = b.v_hi;
  }
  grid_.swap(merged);
  width_ *= 2;
}

PlotSeries SeriesDecimator::series(const std::string& label, const std::string& colour) const {
  PlotSeries s{label, colour, {}, {}};
  if (width_ == 0) {
    s.t_s = raw_t_;
    s.value = raw_v_;
    return s;
  }
  // The series' own ends too, so that the plot spans what it spanned.
  s.t_s.push_back(first_t_);
  s.value.push_back(first_v_);
  for (const Bucket& b : grid_) {
    if (!b.used) continue;
    const bool low_first = b.t_lo <= b.t_hi;
    s.t_s.push_back(low_first ? b.t_lo : b.t_hi);
    s.value.push_back(low_first ? b.v_lo : b.v_hi);
    if (b.t_lo == b.t_hi && b.v_lo == b.v_hi) continue;  // one point
    s.t_s.push_back(low_first ? b.t_hi : b.t_lo);
    s.value.push_back(low_first ? b.v_hi : b.v_lo);
  }
  s.t_s.push_back(last_t_);
  s.value.push_back(last_v_);
  return s;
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
  open_svg(svg, kWidth, height, kLeft, title);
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
      // A long series: the lowest and highest point of each of about a thousand columns.
      constexpr size_t kMaxPointsDrawn = 4002;
      const PlotSeries* drawn = &s;
      PlotSeries thinned;
      if (s.t_s.size() > kMaxPointsDrawn) {
        SeriesDecimator decimator(1000);
        for (size_t i = 0; i < s.t_s.size(); ++i) decimator.add(s.t_s[i], s.value[i]);
        thinned = decimator.series(s.label, s.colour);
        drawn = &thinned;
      }
      svg << "<polyline fill='none' stroke='" << s.colour << "' stroke-width='1.2' points='";
      for (size_t i = 0; i < drawn->t_s.size(); ++i) {
        svg << std::fixed << std::setprecision(1) << x_of(drawn->t_s[i]) << ',' << y_of(drawn->value[i]) << ' ';
      }
      svg << std::defaultfloat << std::setprecision(6) << "'/>\n";
    }
  }
  svg << "</svg>\n";
  write_file(file, svg.str());
}

void write_xy_svg(const std::filesystem::path& file, const std::string& title, const std::vector<XyPanel>& panels) {
  constexpr double kWidth = 900, kPanelHeight = 220, kLeft = 80, kRight = 20, kTop = 40, kGap = 92;
  const double plot_w = kWidth - kLeft - kRight;
  const double height = kTop + static_cast<double>(panels.size()) * (kPanelHeight + kGap);
  std::ostringstream svg;
  open_svg(svg, kWidth, height, kLeft, title);
  for (size_t p = 0; p < panels.size(); ++p) {
    const auto& panel = panels[p];
    const double y_top = kTop + static_cast<double>(p) * (kPanelHeight + kGap) + 15;
    const auto usable = [&](double x, double y) {
      return std::isfinite(x) && std::isfinite(y) && (!panel.log_x || x > 0) && (!panel.log_y || y > 0);
    };
    double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
    for (const auto& s : panel.series) {
      for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
        if (!usable(s.x[i], s.y[i])) continue;
        const double xv = panel.log_x ? std::log10(s.x[i]) : s.x[i];
        const double yv = panel.log_y ? std::log10(s.y[i]) : s.y[i];
        x0 = std::min(x0, xv), x1 = std::max(x1, xv), y0 = std::min(y0, yv), y1 = std::max(y1, yv);
      }
    }
    if (!(x1 > x0)) x0 = std::isfinite(x0) ? x0 - 1 : 0, x1 = x0 + 2;
    if (!(y1 > y0)) y0 = std::isfinite(y0) ? y0 - 1 : 0, y1 = y0 + 2;
    const double pad = 0.05 * (y1 - y0);
    y0 -= pad, y1 += pad;
    const auto px = [&](double x) { return kLeft + ((panel.log_x ? std::log10(x) : x) - x0) / (x1 - x0) * plot_w; };
    const auto py = [&](double y) { return y_top + (y1 - (panel.log_y ? std::log10(y) : y)) / (y1 - y0) * kPanelHeight; };
    svg << "<rect x='" << kLeft << "' y='" << y_top << "' width='" << plot_w << "' height='" << kPanelHeight
        << "' fill='none' stroke='#888'/>\n";
    svg << "<text x='" << kLeft << "' y='" << y_top - 6 << "'>" << xml_escape(panel.title) << "</text>\n";
    // Ticks: decades on a log axis, five divisions on a linear one.
    const auto ticks = [](double lo, double hi, bool log) {
      std::vector<double> t;
      if (log) {
        for (double e = std::ceil(lo); e <= hi + 1e-9; e += 1) t.push_back(e);
        if (t.size() < 2) t = {lo, hi};
      } else {
        // A 1-2-5 step giving four to ten divisions.
        const double raw = (hi - lo) / 5, decade = std::pow(10.0, std::floor(std::log10(raw)));
        const double step = raw / decade < 1.5 ? decade : raw / decade < 3.5 ? 2 * decade : raw / decade < 7.5 ? 5 * decade : 10 * decade;
        for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step) t.push_back(std::abs(v) < 1e-9 * step ? 0.0 : v);
      }
      return t;
    };
    for (double tx : ticks(x0, x1, panel.log_x)) {
      const double x = kLeft + (tx - x0) / (x1 - x0) * plot_w;
      svg << "<line x1='" << x << "' y1='" << y_top << "' x2='" << x << "' y2='" << y_top + kPanelHeight
          << "' stroke='#eee'/>\n<text x='" << x << "' y='" << y_top + kPanelHeight + 14 << "' text-anchor='middle'>"
          << svg_number(panel.log_x ? std::pow(10.0, tx) : tx) << "</text>\n";
    }
    for (double ty : ticks(y0, y1, panel.log_y)) {
      const double y = y_top + (y1 - ty) / (y1 - y0) * kPanelHeight;
      svg << "<line x1='" << kLeft << "' y1='" << y << "' x2='" << kLeft + plot_w << "' y2='" << y
          << "' stroke='#eee'/>\n<text x='" << kLeft - 6 << "' y='" << y + 4 << "' text-anchor='end'>"
          << svg_number(panel.log_y ? std::pow(10.0, ty) : ty) << "</text>\n";
    }
    svg << "<text x='" << kLeft + plot_w << "' y='" << y_top + kPanelHeight + 30 << "' text-anchor='end'>"
        << xml_escape(panel.x_label) << "</text>\n";
    double legend_x = kLeft + 8, legend_y = y_top + kPanelHeight + 44;
    for (const auto& s : panel.series) {
      svg << "<text x='" << legend_x << "' y='" << legend_y << "' fill='" << s.colour << "'>" << xml_escape(s.label) << "</text>\n";
      legend_x += 7.0 * static_cast<double>(s.label.size()) + 18;
      if (legend_x > kWidth - 200) legend_x = kLeft + 8, legend_y += 15;
      if (s.markers) {
        for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
          if (!usable(s.x[i], s.y[i])) continue;
          svg << "<circle cx='" << std::fixed << std::setprecision(1) << px(s.x[i]) << "' cy='" << py(s.y[i])
              << "' r='2.2' fill='" << s.colour << "'/>" << std::defaultfloat << std::setprecision(6);
        }
        svg << "\n";
      } else {
        svg << "<polyline fill='none' stroke='" << s.colour << "' stroke-width='1.2'"
            << (s.dashed ? " stroke-dasharray='5,3'" : "") << " points='";
        for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
          if (!usable(s.x[i], s.y[i])) continue;
          svg << std::fixed << std::setprecision(1) << px(s.x[i]) << ',' << py(s.y[i]) << ' ';
        }
        svg << std::defaultfloat << std::setprecision(6) << "'/>\n";
      }
    }
  }
  svg << "</svg>\n";
  write_file(file, svg.str());
}

PlotSeries histogram_series(const std::vector<double>& values, const std::string& label, const std::string& colour) {
  PlotSeries s{label, colour, {}, {}};
  if (values.empty()) return s;
  const double lo = *std::min_element(values.begin(), values.end());
  double hi = *std::max_element(values.begin(), values.end());
  if (!(hi > lo)) hi = lo + 1e-12;
  const int bins = std::clamp(static_cast<int>(std::sqrt(static_cast<double>(values.size()))), 5, 40);
  std::vector<double> counts(static_cast<size_t>(bins), 0.0);
  for (double v : values) counts[static_cast<size_t>(std::min(bins - 1, static_cast<int>((v - lo) / (hi - lo) * bins)))] += 1;
  const double w = (hi - lo) / bins;
  for (int b = 0; b < bins; ++b) {
    s.t_s.push_back(lo + b * w);
    s.value.push_back(counts[static_cast<size_t>(b)]);
    s.t_s.push_back(lo + (b + 1) * w);
    s.value.push_back(counts[static_cast<size_t>(b)]);
  }
  return s;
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

namespace {

std::vector<std::string> png_argv(const std::filesystem::path& tool, const std::filesystem::path& svg,
                                  const std::filesystem::path& png) {
  return {tool.string(), "--format=png", "--background-color=white", "-o", png.string(), svg.string()};
}

// A conversion's name in its errors: the file's own name, since a run's folder is still under its
// temporary name while its plots are made.
std::string conversion_what(const std::filesystem::path& tool, const std::filesystem::path& svg) {
  return tool.filename().string() + " converting " + svg.filename().string() + " to PNG";
}

}  // namespace

void svg_to_png(const std::filesystem::path& tool, const std::filesystem::path& svg, const std::filesystem::path& png) {
  const std::string what = conversion_what(tool, svg);
  run_tool(png_argv(tool, svg, png), kPngToolLimits, what);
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

std::vector<std::string> pngs_beside(const std::vector<std::filesystem::path>& svgs, int parallel) {
  const auto tool = find_on_path("rsvg-convert");
  if (!tool) return {};
  struct Conversion {
    size_t index = 0;
    std::filesystem::path png;
    std::optional<ToolRun> run;
    std::string error;  // the tool could not even start
  };
  std::vector<std::optional<std::string>> warnings(svgs.size());
  std::list<Conversion> running;  // a ToolRun is not movable once started
  size_t next = 0;
  // Renames a finished conversion's PNG into place, or keeps its warning.
  auto finish = [&](Conversion& c) {
    try {
      write_staged(c.png, [&](const std::filesystem::path& staged) {
        if (!c.error.empty()) throw ChildError(c.error);
        c.run->check();
        if (!std::filesystem::exists(staged)) throw ChildError(conversion_what(*tool, svgs[c.index]) + ": " + staged.string() + " was not written");
      });
    } catch (const std::exception& e) {
      warnings[c.index] = e.what();
    }
  };
  while (next < svgs.size() || !running.empty()) {
    while (next < svgs.size() && static_cast<int>(running.size()) < std::max(parallel, 1)) {
      Conversion& c = running.emplace_back();
      c.index = next;
      c.png = std::filesystem::path(svgs[next]).replace_extension(".png");
      try {
        c.run.emplace(png_argv(*tool, svgs[next], staging_name(c.png)), kPngToolLimits, conversion_what(*tool, svgs[next]));
      } catch (const ChildError& e) {
        c.error = e.what();
      }
      ++next;
    }
    bool any = false;
    for (auto c = running.begin(); c != running.end();) {
      if (c->run && !c->run->finished()) {
        ++c;
        continue;
      }
      finish(*c);
      c = running.erase(c);
      any = true;
    }
    if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  std::vector<std::string> out;
  for (auto& w : warnings) {
    if (w) out.push_back(std::move(*w));
  }
  return out;
}

std::optional<std::string> png_beside(const std::filesystem::path& svg) {
  const auto tool = find_on_path("rsvg-convert");
  if (!tool) return std::nullopt;
  auto png = svg;
  png.replace_extension(".png");
  return svg_to_png_or_warning(*tool, svg, png);
}

}  // namespace hil::harness
