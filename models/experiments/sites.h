// `radsearch-lab reproduce --only sites`: every navigator on seeded real-site layouts
// (SiteFamily at 20, 32 and 64 a side), on RAD-A2C-like scenes and with strong sources,
// measured against the goals the navigators are held to.
#ifndef RADSEARCH_MODELS_EXPERIMENTS_SITES_H_
#define RADSEARCH_MODELS_EXPERIMENTS_SITES_H_

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace radsearch::experiments {

struct SitesOptions {
  std::uint64_t seed = 1;  // Seeds the layouts (none of them a tuning layout) and searches.
  // One layout per family and size up to 32 a side, a few searches: a smoke run.
  bool quick = false;
  int threads = 2;
  std::vector<int> sizes = {20, 32, 64};
  // Navigators (registry names); those that cannot search an area (a dqn model of another
  // size) show as n/a with the reason. `oracle` is the lower bound.
  std::vector<std::string> navigators = {"bayes",    "gradient", "uniform1", "uniform2",
                                         "uniform3", "dqn",      "oracle"};
  std::function<void(const std::string&)> progress;  // One line per finished configuration.
};

struct SitesReport {
  std::string markdown;                         // The report's section.
  std::map<std::string, std::string> files;     // sites.csv and the SVG plots, by name.
  std::vector<std::vector<std::string>> goals;  // Rows: goal, bound, measured, met.
};

absl::StatusOr<SitesReport> RunSites(const SitesOptions& options);

}  // namespace radsearch::experiments

#endif  // RADSEARCH_MODELS_EXPERIMENTS_SITES_H_
