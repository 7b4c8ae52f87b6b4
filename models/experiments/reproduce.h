// `radsearch-lab reproduce`: the paper's experiments for every navigator, written as CSV
// tables, SVG plots and a Markdown report that sets our figures beside the paper's.
#ifndef RADSEARCH_MODELS_EXPERIMENTS_REPRODUCE_H_
#define RADSEARCH_MODELS_EXPERIMENTS_REPRODUCE_H_

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "absl/status/status.h"

namespace radsearch::experiments {

struct ReproduceOptions {
  std::string out_dir;     // Created if missing; CSV, SVG and REPORT.md go here.
  std::string layout_dir;  // The shipped layouts (empty.txt, one-wall.txt, trap*.txt).
  std::string only;        // One of ExperimentNames(); empty = all.
  std::uint64_t seed = 1;  // Seeds every search (paired across navigators) and the bootstrap.
  bool quick = false;      // Fewer runs and a short fine-tune: a first look in ~1 minute.
  int threads = 2;
  // Navigators of every experiment (registry names); `oracle` is the lower bound.
  std::vector<std::string> navigators = {"dqn", "bayes", "gradient", "oracle"};
  std::string command;                               // Recorded in the report.
  std::function<void(const std::string&)> progress;  // One line per finished configuration.
};

// search, gs-tuning, trap1, trap2, estimate.
const std::vector<std::string>& ExperimentNames();

// Runs the experiments and writes DIR/<experiment>.csv, DIR/<experiment>*.svg and
// DIR/REPORT.md. INVALID_ARGUMENT for an unknown experiment name.
absl::Status Reproduce(const ReproduceOptions& options);

}  // namespace radsearch::experiments

#endif  // RADSEARCH_MODELS_EXPERIMENTS_REPRODUCE_H_
