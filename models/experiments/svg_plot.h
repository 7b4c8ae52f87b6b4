// Small, dependency-free SVG figures for the experiment report: line plots with
// confidence bands, and search paths drawn on an area map.
#ifndef RADSEARCH_MODELS_EXPERIMENTS_SVG_PLOT_H_
#define RADSEARCH_MODELS_EXPERIMENTS_SVG_PLOT_H_

#include <optional>
#include <string>
#include <vector>

#include "models/sim/area.h"
#include "models/sim/search_state.h"

namespace radsearch::experiments {

struct Series {
  Series() = default;
  explicit Series(std::string legend) : name(std::move(legend)) {}
  std::string name;  // Legend label.
  std::vector<double> x, y;
  std::vector<double> lo, hi;  // Optional band (same length as y), e.g. a 95 % interval.
};

struct LinePlot {
  LinePlot() = default;
  LinePlot(std::string t, std::string xl, std::string yl, bool logx = false,
           std::optional<double> ymin = std::nullopt, std::optional<double> ymax = std::nullopt)
      : title(std::move(t)),
        x_label(std::move(xl)),
        y_label(std::move(yl)),
        log_x(logx),
        y_min(ymin),
        y_max(ymax) {}
  std::string title;
  std::string x_label;
  std::string y_label;
  bool log_x = false;
  std::optional<double> y_min, y_max;  // Default: from the data (y from 0).
  std::vector<Series> series;
};

// A complete SVG document (800 x 480): axes with ticks and labels, one coloured line with
// markers per series, its band as a translucent area, and a legend.
std::string RenderLinePlot(const LinePlot& plot);

struct PathMap {
  PathMap() = default;
  PathMap(std::string t, Area a, std::vector<Measurement> p, std::optional<Point> s)
      : title(std::move(t)), area(std::move(a)), path(std::move(p)), source(s) {}
  std::string title;
  Area area = Area::Empty(10, 10);
  std::vector<Measurement> path;  // Drawn as a line; nodes coloured by their counts.
  std::optional<Point> source;
};

// An SVG of the area (walls dark), the path, visited nodes coloured by the counts measured
// there (log scale, as the paper's figures), the start and the source.
std::string RenderPathMap(const PathMap& map);

// Escapes &, <, >, " for SVG text and attributes.
std::string XmlEscape(const std::string& text);

}  // namespace radsearch::experiments

#endif  // RADSEARCH_MODELS_EXPERIMENTS_SVG_PLOT_H_
