// `radsearch bench`: many concurrent simulated detectors searching through one planner,
// with the Observe latency and throughput they see.
#ifndef RADSEARCH_CLIENT_LOAD_GENERATOR_H_
#define RADSEARCH_CLIENT_LOAD_GENERATOR_H_

#include <grpcpp/grpcpp.h>

#include <cstdint>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "models/sim/area.h"

namespace radsearch::client {

// After a failed call a session waits this long before it starts its next search, so that a
// planner that is down or restarting is not called in a tight loop.
inline constexpr double kRetryPauseSeconds = 0.1;

struct LoadOptions {
  int sessions = 64;      // Concurrent searches, each with one call in flight at a time.
  double seconds = 10.0;  // Measuring time (after a warm-up).
  double warmup_seconds = 1.0;
  Area area = Area::Empty(10, 10);
  Cell start;
  double intensity_cps = 1000.0;
  std::string policy;  // Empty: the planner's default.
  std::uint64_t seed = 1;
  // Seconds each session waits between an answer and its next measurement, as a detector
  // dwells (0: at once, a closed loop that measures the planner's throughput).
  double dwell_seconds = 0.0;
};

struct LoadReport {
  std::int64_t observations = 0;  // Observe calls completed in the measuring time.
  std::int64_t searches = 0;      // Searches completed (EndSearch) in it.
  std::int64_t errors = 0;        // Failed calls of any kind.
  double seconds = 0.0;
  double observations_per_second = 0.0;
  double p50_us = 0.0;  // Observe latency percentiles, microseconds.
  double p90_us = 0.0;
  double p99_us = 0.0;
  double max_us = 0.0;
  std::string first_error;  // "CODE: message" of the first failed call.
};

// Runs `options.sessions` independent search loops (StartSearch, Observe until the
// planner ends the search, EndSearch, next search) on the callback API, so that a few
// threads keep every session busy; a failed call counts as an error, and the session starts
// a new search kRetryPauseSeconds later. Fails when the first StartSearch fails.
absl::StatusOr<LoadReport> RunLoad(const std::shared_ptr<grpc::Channel>& channel,
                                   const LoadOptions& options);

}  // namespace radsearch::client

#endif  // RADSEARCH_CLIENT_LOAD_GENERATOR_H_
