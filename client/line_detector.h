// A detector whose measurements come in as lines of text: counts read off a real detector
// by its operator, or written by a robot's script.
#ifndef RADSEARCH_CLIENT_LINE_DETECTOR_H_
#define RADSEARCH_CLIENT_LINE_DETECTOR_H_

#include <functional>
#include <istream>
#include <optional>
#include <string>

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

  // Reads the lines of `replay` before those of `in`, without prompting: the measurements of a
  // survey that died, from its SurveyLog. Errors there name `name` and the line's number.
  void ReplayFirst(std::istream& replay, const std::string& name);
  // `record` sees each measurement read from `in` (not those replayed) once the planner has
  // answered it; an error it returns ends the search with that error.
  void RecordWith(std::function<absl::Status(const Measurement&)> record);
  // `started` sees the planner's start of the search (Detector::Started).
  void OnStarted(std::function<absl::Status(const v1::StartSearchResponse&)> started);

  absl::StatusOr<Measurement> First() override;
  absl::StatusOr<std::optional<Measurement>> Next(Move move) override;
  absl::Status Started(const v1::StartSearchResponse& started) override;
  absl::Status Answered(const Measurement& m) override;

 private:
  // The next measurement, taken at `expected` unless the line names its node.
  absl::StatusOr<std::optional<Measurement>> Read(Cell expected);
  // The next measurement of `in`, whose last line read was `line_number`; errors start with
  // `where` and the line's number.
  absl::StatusOr<std::optional<Measurement>> ReadFrom(std::istream& in, int& line_number,
                                                      const std::string& where, Cell expected);

  std::istream& in_;
  Cell at_;  // Where the last measurement was taken (the start before the first).
  double dwell_seconds_;
  std::function<void(Cell)> prompt_;
  int line_number_ = 0;
  std::istream* replay_ = nullptr;  // Until it is replayed in full.
  std::string replay_where_;
  int replay_line_ = 0;
  int replayed_ = 0;  // Measurements read from the replay.
  int answered_ = 0;
  std::function<absl::Status(const Measurement&)> record_;
  std::function<absl::Status(const v1::StartSearchResponse&)> started_;
};

// Parses one measurement line (see LineDetector) taken at `expected` unless it names its node;
// nullopt for a blank or '#' line. Errors say what was expected, not where.
absl::StatusOr<std::optional<Measurement>> ParseMeasurementLine(const std::string& line,
                                                                Cell expected,
                                                                double dwell_seconds);

}  // namespace radsearch::client

#endif  // RADSEARCH_CLIENT_LINE_DETECTOR_H_
