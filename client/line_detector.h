// A detector whose measurements come in as lines of text: counts read off a real detector
// by its operator, or written by a robot's script.
#ifndef RADSEARCH_CLIENT_LINE_DETECTOR_H_
#define RADSEARCH_CLIENT_LINE_DETECTOR_H_

#include <functional>
#include <istream>
#include <optional>

#include "absl/status/statusor.h"
#include "client/planner_client.h"
#include "models/sim/geometry.h"
#include "models/sim/search_state.h"

namespace radsearch::client {

// One measurement per line of `in`:
//   COUNTS [DWELL]       taken where the planner said to go (at the start node first)
//   X,Y COUNTS [DWELL]   taken at node X,Y instead (a move that failed: the node it left)
// COUNTS are the counts registered, DWELL the seconds they took (the default dwell if left
// out). Blank lines and lines that start with '#' are skipped; the end of the input ends the
// search. A line that is none of these is INVALID_ARGUMENT naming its number and what was
// expected; where the detector stands, the planner checks.
class LineDetector final : public Detector {
 public:
  // `prompt` (optional) is called with the node the next line is expected from, before it is
  // read.
  LineDetector(std::istream& in, Cell start, double dwell_seconds,
               std::function<void(Cell)> prompt = {});

  absl::StatusOr<Measurement> First() override;
  absl::StatusOr<std::optional<Measurement>> Next(Move move) override;

 private:
  // The next measurement, taken at `expected` unless the line names its node.
  absl::StatusOr<std::optional<Measurement>> Read(Cell expected);

  std::istream& in_;
  Cell at_;  // Where the last measurement was taken (the start before the first).
  double dwell_seconds_;
  std::function<void(Cell)> prompt_;
  int line_number_ = 0;
};

// Parses one measurement line (see LineDetector) taken at `expected` unless it names its node;
// nullopt for a blank or '#' line. Errors say what was expected, not where.
absl::StatusOr<std::optional<Measurement>> ParseMeasurementLine(const std::string& line,
                                                                Cell expected,
                                                                double dwell_seconds);

}  // namespace radsearch::client

#endif  // RADSEARCH_CLIENT_LINE_DETECTOR_H_
