// Grouped bar charts as SVG (see svg_chart.h).
#include "probekit/io/svg_chart.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace probekit::io {
namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

// Tick label: short, exact for decades and round numbers.
std::string tick_label(double v) {
  char buf[32];
  if (v != 0.0 && (std::fabs(v) < 1e-3 || std::fabs(v) >= 1e5)) {
    std::snprintf(buf, sizeof buf, "%.0e", v);
  } else {
    std::snprintf(buf, sizeof buf, "%g", v);
  }
  return buf;
}

// A "nice" step (1, 2 or 5 times a power of ten) for about `ticks` intervals up to max.
double nice_step(double max, int ticks) {
  const double raw = max / ticks;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * p >= raw) return m * p;
  }
  return 10 * p;
}

// Where everything goes: the plot area and each series' legend entry.
struct ChartLayout {
  double w = 0, h = 0;
  double left = 78, right = 96, top = 46, bottom = 0;
  double plot_w = 0, plot_h = 0;
  std::vector<std::pair<double, int>> legend;  // x and row of each series' entry
  int legend_rows = 0;
};

ChartLayout chart_layout(const BarChart& chart) {
  ChartLayout l;
  l.w = chart.width;
  l.h = chart.height;
  // Legend entries flow left to right and wrap onto more rows when they do not fit.
  double lx = l.left;
  int row = 0;
  for (const BarSeries& s : chart.series) {
    const double entry = 28 + 7.0 * static_cast<double>(s.name.size());
    if (lx + entry > l.w - 8 && lx > l.left) {
      lx = l.left;
      ++row;
    }
    l.legend.emplace_back(lx, row);
    lx += entry;
  }
  l.legend_rows = l.legend.empty() ? 0 : l.legend.back().second + 1;
  // Room for category labels rotated 35 degrees (up to ~20 characters), the legend and the note.
  l.bottom = 118 + 18.0 * l.legend_rows + (chart.note.empty() ? 0 : 18);
  l.plot_w = l.w - l.left - l.right;
  l.plot_h = l.h - l.top - l.bottom;
  return l;
}

// The y mapping and the ticks.
struct YAxis {
  bool log_scale = false;
  double y_min = 0, y_max = 1;
  std::vector<double> ticks;
  double top = 0, plot_h = 0;

  double y_of(double v) const {
    const double t = log_scale ? (std::log10(v) - y_min) / (y_max - y_min) : v / y_max;
    return top + plot_h * (1 - std::clamp(t, 0.0, 1.0));
  }
};

YAxis y_axis(const BarChart& chart, const ChartLayout& l) {
  double lo = std::numeric_limits<double>::infinity(), hi = 0;
  for (const BarSeries& s : chart.series) {
    for (double v : s.values) {
      if (std::isfinite(v) && v > 0) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    }
  }
  if (!(hi > 0)) {
    lo = 1;
    hi = 1;
  }
  YAxis a;
  a.log_scale = chart.log_scale;
  a.top = l.top;
  a.plot_h = l.plot_h;
  if (chart.log_scale) {
    a.y_min = std::floor(std::log10(lo));
    a.y_max = std::ceil(std::log10(hi));
    if (a.y_max <= a.y_min) a.y_max = a.y_min + 1;
    for (double d = a.y_min; d <= a.y_max + 1e-9; d += 1) a.ticks.push_back(std::pow(10.0, d));
  } else {
    const double step = nice_step(hi, 5);
    a.y_max = std::ceil(hi / step) * step;
    for (double t = 0; t <= a.y_max + step * 1e-9; t += step) a.ticks.push_back(t);
  }
  return a;
}

// The background, the title, the grid and both axes.
std::string svg_frame(const BarChart& chart, const ChartLayout& l, const YAxis& axis) {
  const double left = l.left, top = l.top, plot_w = l.plot_w, plot_h = l.plot_h;
  std::string svg;
  svg += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + num(l.w) + "\" height=\"" + num(l.h) +
         "\" viewBox=\"0 0 " + num(l.w) + " " + num(l.h) + "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  svg += "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
  svg += "<text x=\"" + num(l.w / 2) + "\" y=\"22\" text-anchor=\"middle\" font-size=\"15\" font-weight=\"bold\">" +
         xml_escape(chart.title) + "</text>\n";
  for (double t : axis.ticks) {
    const double y = axis.y_of(t);
    svg += "<line x1=\"" + num(left) + "\" y1=\"" + num(y) + "\" x2=\"" + num(left + plot_w) + "\" y2=\"" + num(y) +
           "\" stroke=\"#dddddd\"/>\n";
    svg +=
        "<text x=\"" + num(left - 6) + "\" y=\"" + num(y + 4) + "\" text-anchor=\"end\">" + tick_label(t) + "</text>\n";
  }
  svg += "<line x1=\"" + num(left) + "\" y1=\"" + num(top) + "\" x2=\"" + num(left) + "\" y2=\"" + num(top + plot_h) +
         "\" stroke=\"#000000\"/>\n";
  svg += "<line x1=\"" + num(left) + "\" y1=\"" + num(top + plot_h) + "\" x2=\"" + num(left + plot_w) + "\" y2=\"" +
         num(top + plot_h) + "\" stroke=\"#000000\"/>\n";
  svg += "<text transform=\"translate(16," + num(top + plot_h / 2) + ") rotate(-90)\" text-anchor=\"middle\">" +
         xml_escape(chart.y_label) + "</text>\n";
  return svg;
}

// One group of bars per category, with the category's label below it.
std::string svg_bars(const BarChart& chart, const ChartLayout& l, const YAxis& axis) {
  const std::size_t n_cat = std::max<std::size_t>(chart.categories.size(), 1);
  const std::size_t n_ser = std::max<std::size_t>(chart.series.size(), 1);
  const double group = l.plot_w / static_cast<double>(n_cat);
  const double bar = group * 0.8 / static_cast<double>(n_ser);
  const double base = l.top + l.plot_h;
  std::string svg;
  for (std::size_t c = 0; c < chart.categories.size(); ++c) {
    const double x0 = l.left + group * static_cast<double>(c) + group * 0.1;
    for (std::size_t s = 0; s < chart.series.size(); ++s) {
      const BarSeries& series = chart.series[s];
      if (c >= series.values.size()) continue;
      const double v = series.values[c];
      if (!(std::isfinite(v) && v > 0)) continue;
      const double y = axis.y_of(v);
      svg += "<rect x=\"" + num(x0 + bar * static_cast<double>(s)) + "\" y=\"" + num(y) + "\" width=\"" +
             num(bar * 0.92) + "\" height=\"" + num(base - y) + "\" fill=\"" + xml_escape(series.color) + "\"><title>" +
             xml_escape(chart.categories[c] + ", " + series.name + ": " + tick_label(v)) + "</title></rect>\n";
    }
    const double cx = l.left + group * (static_cast<double>(c) + 0.5);
    svg += "<text transform=\"translate(" + num(cx) + "," + num(base + 12) + ") rotate(35)\" text-anchor=\"start\">" +
           xml_escape(chart.categories[c]) + "</text>\n";
  }
  return svg;
}

// The legend along the bottom, then the note.
std::string svg_legend(const BarChart& chart, const ChartLayout& l) {
  std::string svg;
  const double legend_top = l.h - 18.0 * l.legend_rows - (chart.note.empty() ? 0 : 18) + 4;
  for (std::size_t i = 0; i < chart.series.size(); ++i) {
    const BarSeries& s = chart.series[i];
    const double lx = l.legend[i].first, ly = legend_top + 18.0 * l.legend[i].second;
    svg += "<rect x=\"" + num(lx) + "\" y=\"" + num(ly - 10) + "\" width=\"12\" height=\"12\" fill=\"" +
           xml_escape(s.color) + "\"/>\n";
    svg += "<text x=\"" + num(lx + 16) + "\" y=\"" + num(ly) + "\">" + xml_escape(s.name) + "</text>\n";
  }
  if (!chart.note.empty()) {
    svg += "<text x=\"" + num(l.left) + "\" y=\"" + num(l.h - 8) + "\" font-size=\"11\" fill=\"#555555\">" +
           xml_escape(chart.note) + "</text>\n";
  }
  return svg;
}

}  // namespace

std::string xml_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string render_bar_chart_svg(const BarChart& chart) {
  const ChartLayout layout = chart_layout(chart);
  const YAxis axis = y_axis(chart, layout);
  return svg_frame(chart, layout, axis) + svg_bars(chart, layout, axis) + svg_legend(chart, layout) + "</svg>\n";
}

}  // namespace probekit::io
