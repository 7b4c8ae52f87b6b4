#include "models/experiments/svg_plot.h"

#include <gtest/gtest.h>

#include <regex>

#include "models/sim/scenarios.h"

namespace radsearch::experiments {
namespace {

// A minimal well-formedness check: every tag is closed in order, attributes are quoted.
bool WellFormed(const std::string& xml, std::string* why) {
  std::vector<std::string> open;
  size_t i = xml.find("<svg");
  if (i == std::string::npos) {
    *why = "no <svg>";
    return false;
  }
  while ((i = xml.find('<', i)) != std::string::npos) {
    const size_t end = xml.find('>', i);
    if (end == std::string::npos) {
      *why = "unterminated tag";
      return false;
    }
    const std::string tag = xml.substr(i + 1, end - i - 1);
    if (tag[0] == '/') {
      if (open.empty() || open.back() != tag.substr(1)) {
        *why = "mismatched </" + tag.substr(1) + ">";
        return false;
      }
      open.pop_back();
    } else if (tag.back() != '/') {
      open.push_back(tag.substr(0, tag.find_first_of(" \n")));
    }
    i = end + 1;
  }
  if (!open.empty()) *why = "unclosed <" + open.back() + ">";
  return open.empty();
}

TEST(SvgPlotTest, LinePlotHasItsSeriesBandsAndLegend) {
  LinePlot p("Mean time & <failures>", "intensity (cps)", "moves", true);
  Series a("dqn");
  a.x = {50, 100, 200};
  a.y = {30, 20, 15};
  a.lo = {25, 18, 14};
  a.hi = {35, 22, 16};
  Series b("gradient \"GS\"");
  b.x = {50, 100, 200};
  b.y = {50, 45, 40};
  p.series = {a, b};
  const std::string svg = RenderLinePlot(p);
  std::string why;
  EXPECT_TRUE(WellFormed(svg, &why)) << why;
  EXPECT_NE(svg.find("Mean time &amp; &lt;failures&gt;"), std::string::npos);
  EXPECT_NE(svg.find("class=\"series\" data-series=\"dqn\""), std::string::npos);
  EXPECT_NE(svg.find("data-series=\"gradient &quot;GS&quot;\""), std::string::npos);
  EXPECT_NE(svg.find("class=\"band\" data-series=\"dqn\""), std::string::npos);
  EXPECT_EQ(svg.find("class=\"band\" data-series=\"gradient"), std::string::npos);
  const std::regex point("<circle ");
  EXPECT_EQ(
      std::distance(std::sregex_iterator(svg.begin(), svg.end(), point), std::sregex_iterator()),
      6);
  EXPECT_NE(svg.find(">intensity (cps)<"), std::string::npos);
}

TEST(SvgPlotTest, PathMapDrawsWallsPathAndSource) {
  PathMap m("trap", OneWallArea(), {{{0, 0}, 30, 1}, {{1, 0}, 60, 1}, {{1, 1}, 900, 1}},
            Point{1.2, 1.1});
  const std::string svg = RenderPathMap(m);
  std::string why;
  EXPECT_TRUE(WellFormed(svg, &why)) << why;
  const std::regex measurement("class=\"measurement\"");
  EXPECT_EQ(std::distance(std::sregex_iterator(svg.begin(), svg.end(), measurement),
                          std::sregex_iterator()),
            3);
  EXPECT_NE(svg.find("class=\"source\""), std::string::npos);
  EXPECT_NE(svg.find("#444"), std::string::npos);  // Wall squares.
  EXPECT_NE(svg.find("(1, 1): 900 counts"), std::string::npos);
}

TEST(SvgPlotTest, EmptyPlotsStillRender) {
  std::string why;
  EXPECT_TRUE(WellFormed(RenderLinePlot(LinePlot()), &why)) << why;
}

}  // namespace
}  // namespace radsearch::experiments
