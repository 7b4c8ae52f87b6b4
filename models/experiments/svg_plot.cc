#include "models/experiments/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace radsearch::experiments {
namespace {

constexpr const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e",
                                    "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};
constexpr int kColourCount = 8;

// "Nice" tick positions covering [lo, hi].
std::vector<double> Ticks(double lo, double hi, int target) {
  const double span = std::max(hi - lo, 1e-12);
  const double raw = span / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  }
  std::vector<double> t;
  for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * span; v += step) t.push_back(v);
  return t;
}

std::string Num(double v) {
  if (std::abs(v) >= 1000 || v == std::floor(v)) return absl::StrFormat("%.0f", v);
  return absl::StrFormat("%.3g", v);
}

}  // namespace

std::string XmlEscape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string RenderLinePlot(const LinePlot& plot) {
  constexpr double kW = 800, kH = 480, kLeft = 80, kRight = 190, kTop = 50, kBottom = 60;
  const double pw = kW - kLeft - kRight, ph = kH - kTop - kBottom;
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y1 = -x0;
  for (const Series& s : plot.series) {
    for (double x : s.x) {
      const double v = plot.log_x ? std::log10(x) : x;
      x0 = std::min(x0, v);
      x1 = std::max(x1, v);
    }
    for (double y : s.y) y1 = std::max(y1, y);
    for (double y : s.hi) y1 = std::max(y1, y);
  }
  if (!std::isfinite(x0)) x0 = 0, x1 = 1, y1 = 1;
  if (x1 <= x0) x1 = x0 + 1;
  double y0 = plot.y_min.value_or(0.0);
  y1 = plot.y_max.value_or(y1 <= y0 ? y0 + 1 : y1 * 1.05);
  auto px = [&](double x) {
    const double v = plot.log_x ? std::log10(x) : x;
    return kLeft + (v - x0) / (x1 - x0) * pw;
  };
  auto py = [&](double y) { return kTop + ph - (std::clamp(y, y0, y1) - y0) / (y1 - y0) * ph; };

  std::string svg = absl::StrFormat(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" "
      "width=\"%.0f\" height=\"%.0f\" viewBox=\"0 0 %.0f %.0f\" font-family=\"sans-serif\" "
      "font-size=\"13\">\n<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n",
      kW, kH, kW, kH);
  absl::StrAppendFormat(&svg, "<text x=\"%.0f\" y=\"28\" font-size=\"16\">%s</text>\n", kLeft,
                        XmlEscape(plot.title));
  // Axes, grid and ticks.
  for (double t : Ticks(y0, y1, 6)) {
    absl::StrAppendFormat(&svg,
                          "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#ddd\"/>"
                          "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"end\">%s</text>\n",
                          kLeft, py(t), kLeft + pw, py(t), kLeft - 6, py(t) + 4, Num(t));
  }
  std::vector<double> xt;
  if (plot.log_x) {
    for (int e = static_cast<int>(std::floor(x0)); e <= static_cast<int>(std::ceil(x1)); ++e) {
      for (double m : {1.0, 2.0, 5.0}) {
        const double v = m * std::pow(10.0, e);
        if (std::log10(v) >= x0 - 1e-9 && std::log10(v) <= x1 + 1e-9) xt.push_back(v);
      }
    }
  } else {
    xt = Ticks(x0, x1, 8);
  }
  for (double t : xt) {
    absl::StrAppendFormat(&svg,
                          "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#333\"/>"
                          "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">%s</text>\n",
                          px(t), kTop + ph, px(t), kTop + ph + 5, px(t), kTop + ph + 20, Num(t));
  }
  absl::StrAppendFormat(&svg,
                        "<rect x=\"%.0f\" y=\"%.0f\" width=\"%.0f\" height=\"%.0f\" fill=\"none\" "
                        "stroke=\"#333\"/>\n",
                        kLeft, kTop, pw, ph);
  absl::StrAppendFormat(&svg, "<text x=\"%.1f\" y=\"%.0f\" text-anchor=\"middle\">%s</text>\n",
                        kLeft + pw / 2, kH - 15, XmlEscape(plot.x_label));
  absl::StrAppendFormat(&svg,
                        "<text transform=\"translate(20 %.1f) rotate(-90)\" "
                        "text-anchor=\"middle\">%s</text>\n",
                        kTop + ph / 2, XmlEscape(plot.y_label));
  // Bands, then lines and markers, then the legend.
  for (size_t i = 0; i < plot.series.size(); ++i) {
    const Series& s = plot.series[i];
    const char* colour = kColours[i % kColourCount];
    if (s.lo.size() == s.x.size() && s.hi.size() == s.x.size() && !s.x.empty()) {
      std::string pts;
      for (size_t k = 0; k < s.x.size(); ++k)
        absl::StrAppendFormat(&pts, "%.1f,%.1f ", px(s.x[k]), py(s.hi[k]));
      for (size_t k = s.x.size(); k-- > 0;)
        absl::StrAppendFormat(&pts, "%.1f,%.1f ", px(s.x[k]), py(s.lo[k]));
      absl::StrAppendFormat(&svg,
                            "<polygon class=\"band\" data-series=\"%s\" points=\"%s\" fill=\"%s\" "
                            "fill-opacity=\"0.18\" stroke=\"none\"/>\n",
                            XmlEscape(s.name), pts, colour);
    }
    std::string pts;
    for (size_t k = 0; k < s.x.size() && k < s.y.size(); ++k)
      absl::StrAppendFormat(&pts, "%.1f,%.1f ", px(s.x[k]), py(s.y[k]));
    absl::StrAppendFormat(&svg,
                          "<polyline class=\"series\" data-series=\"%s\" points=\"%s\" "
                          "fill=\"none\" stroke=\"%s\" stroke-width=\"2\"/>\n",
                          XmlEscape(s.name), pts, colour);
    for (size_t k = 0; k < s.x.size() && k < s.y.size(); ++k) {
      absl::StrAppendFormat(&svg, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"3\" fill=\"%s\"/>\n",
                            px(s.x[k]), py(s.y[k]), colour);
    }
    const double ly = kTop + 10 + 22 * static_cast<double>(i);
    absl::StrAppendFormat(&svg,
                          "<line x1=\"%.0f\" y1=\"%.1f\" x2=\"%.0f\" y2=\"%.1f\" stroke=\"%s\" "
                          "stroke-width=\"3\"/><text x=\"%.0f\" y=\"%.1f\">%s</text>\n",
                          kLeft + pw + 15, ly, kLeft + pw + 40, ly, colour, kLeft + pw + 46, ly + 4,
                          XmlEscape(s.name));
  }
  svg += "</svg>\n";
  return svg;
}

std::string RenderPathMap(const PathMap& map) {
  constexpr double kCell = 36, kMargin = 40;
  const Area& a = map.area;
  const double w = a.width() * kCell + 2 * kMargin + 90, h = a.height() * kCell + 2 * kMargin;
  auto cx = [&](double x) { return kMargin + (x + 0.5) * kCell; };
  auto cy = [&](double y) { return kMargin + (a.height() - 0.5 - y) * kCell; };
  std::string svg = absl::StrFormat(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" "
      "width=\"%.0f\" height=\"%.0f\" viewBox=\"0 0 %.0f %.0f\" font-family=\"sans-serif\" "
      "font-size=\"12\">\n<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n"
      "<text x=\"%.0f\" y=\"24\" font-size=\"14\">%s</text>\n",
      w, h, w, h, kMargin, XmlEscape(map.title));
  for (int y = 0; y < a.height(); ++y) {
    for (int x = 0; x < a.width(); ++x) {
      absl::StrAppendFormat(&svg,
                            "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.0f\" height=\"%.0f\" "
                            "fill=\"%s\" stroke=\"#ccc\"/>\n",
                            cx(x) - kCell / 2, cy(y) - kCell / 2, kCell, kCell,
                            a.IsWall({x, y}) ? "#444" : "#f8f8f8");
    }
  }
  // Counts on a log colour scale from blue (low) to red (high).
  double cmax = 1.0;
  for (const Measurement& m : map.path) cmax = std::max(cmax, m.counts / m.dwell_seconds);
  std::string pts;
  for (const Measurement& m : map.path) {
    absl::StrAppendFormat(&pts, "%.1f,%.1f ", cx(m.position.x), cy(m.position.y));
  }
  absl::StrAppendFormat(&svg,
                        "<polyline class=\"path\" points=\"%s\" fill=\"none\" stroke=\"#555\" "
                        "stroke-width=\"2\"/>\n",
                        pts);
  for (const Measurement& m : map.path) {
    const double rate = std::max(1.0, m.counts / m.dwell_seconds);
    const double t = std::log(rate) / std::log(std::max(cmax, 2.0));
    const int r = static_cast<int>(255 * t), b = static_cast<int>(255 * (1 - t));
    absl::StrAppendFormat(&svg,
                          "<circle class=\"measurement\" cx=\"%.1f\" cy=\"%.1f\" r=\"7\" "
                          "fill=\"rgb(%d,60,%d)\"><title>(%d, %d): %.0f counts</title></circle>\n",
                          cx(m.position.x), cy(m.position.y), r, b, m.position.x, m.position.y,
                          m.counts);
  }
  if (!map.path.empty()) {
    absl::StrAppendFormat(&svg,
                          "<rect x=\"%.1f\" y=\"%.1f\" width=\"12\" height=\"12\" fill=\"none\" "
                          "stroke=\"black\" stroke-width=\"2\"/>\n",
                          cx(map.path[0].position.x) - 6, cy(map.path[0].position.y) - 6);
  }
  if (map.source) {
    absl::StrAppendFormat(&svg,
                          "<text class=\"source\" x=\"%.1f\" y=\"%.1f\" font-size=\"22\" "
                          "text-anchor=\"middle\" fill=\"#d00\">&#9733;</text>\n",
                          cx(map.source->x), cy(map.source->y) + 8);
  }
  const double lx = kMargin + a.width() * kCell + 15;
  absl::StrAppendFormat(
      &svg,
      "<text x=\"%.0f\" y=\"%.0f\">&#9633; start</text>"
      "<text x=\"%.0f\" y=\"%.0f\" fill=\"#d00\">&#9733; source</text>"
      "<text x=\"%.0f\" y=\"%.0f\" fill=\"rgb(255,60,0)\">&#9679; high counts</text>"
      "<text x=\"%.0f\" y=\"%.0f\" fill=\"rgb(0,60,255)\">&#9679; low counts</text>\n",
      lx, kMargin + 10, lx, kMargin + 30, lx, kMargin + 50, lx, kMargin + 70);
  svg += "</svg>\n";
  return svg;
}

}  // namespace radsearch::experiments
