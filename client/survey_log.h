// A survey's measurements kept on disk as they are taken, so that a survey whose client died
// (a flat battery, a closed terminal) can go on where it stopped: started again with the same
// log, it replays the measurements to a new planner session, which then gives the answer the
// lost one would have given.
#ifndef RADSEARCH_CLIENT_SURVEY_LOG_H_
#define RADSEARCH_CLIENT_SURVEY_LOG_H_

#include <cstdint>
#include <istream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "models/sim/area.h"
#include "models/sim/geometry.h"
#include "models/sim/search_state.h"

namespace radsearch::client {

// "X,Y COUNTS DWELL", a line LineDetector reads back as the same measurement (the numbers in
// their shortest form that parses back to the same double).
std::string FormatMeasurementLine(const Measurement& m);

// What a survey's answers depend on, as the first line of its log records them.
struct SurveySettings {
  std::string area_hash;  // Area::Hash() of the area searched.
  Cell start;
  std::string policy;  // Empty: the planner's default.
  std::string model;   // Empty: the planner's choice.
  int model_version = 0;
  std::uint64_t seed = 1;
  double background_cps = 25.0;
  int max_steps = 100;
  std::vector<double> intensity_range;  // MIN, MAX cps; empty: the policy's default.
  double background_uncertainty = 0.0;  // 0: the background is known.
};

// "# radsearch survey log: area HASH, start X,Y, policy P, model M version V, seed S,
// background B cps, max steps N, intensity range MIN-MAX cps[, background uncertainty U]",
// with "default" for a policy, model or range left to the planner, and the last field only
// where the background is uncertain (so a log of a known background reads as before);
// numbers to 6 significant digits.
std::string SurveyLogHeader(const SurveySettings& s);
// The settings in a line SurveyLogHeader wrote; INVALID_ARGUMENT for any other line.
absl::StatusOr<SurveySettings> ParseSurveyLogHeader(const std::string& line);

// The model version the planner pinned a survey to (SurveyLog::Pin).
struct PinnedModel {
  std::string model;
  int version = 0;
};

// A survey's walk read back whole, for an estimate after it: a log SurveyLog wrote, or any
// lines of `X,Y COUNTS [DWELL]` (blank and '#' lines skipped, but for a log's header and pin
// line), each naming the node it was taken at, in the order of the walk.
struct SurveyRecord {
  explicit SurveyRecord(const Area& area) : walk(area) {}
  std::optional<SurveySettings> settings;  // From a log's header.
  // From a log's pin line: the survey ran a model (policy dqn).
  std::optional<PinnedModel> pinned;
  SearchState walk;  // The measurements.
  // A log whose last line a crash cut short: that line was dropped (as SurveyLog::Open drops
  // it).
  bool dropped_unfinished_line = false;
};

// Reads `in` as a walk on `area`; errors name `name` and the line. Refused
// (INVALID_ARGUMENT): a line that is no measurement or does not name its node, a node that
// is not free or not next to the one before (SearchState::Observe); FAILED_PRECONDITION: the
// log of a survey of another area.
absl::StatusOr<SurveyRecord> ReadSurvey(std::istream& in, const std::string& name, const Area& area,
                                        double dwell_seconds);

// The file: its first line `header`, which says what survey it is, then one measurement per
// line as FormatMeasurementLine writes it, and the '#' line of Pin once the planner has pinned
// the survey's model version.
class SurveyLog {
 public:
  // Opens the log at `path`, creating it with `header` (a '#' line, which LineDetector skips)
  // where it is missing or empty. A file that holds a log already must start with `header`
  // (FAILED_PRECONDITION otherwise, quoting both first lines).
  static absl::StatusOr<std::unique_ptr<SurveyLog>> Open(const std::string& path,
                                                         const std::string& header);
  ~SurveyLog();
  SurveyLog(const SurveyLog&) = delete;
  SurveyLog& operator=(const SurveyLog&) = delete;

  // The file as Open found it, header first, for LineDetector::ReplayFirst.
  std::istream& replay() { return replay_; }
  // The measurements logged before Open (0 for a new log).
  int logged() const { return logged_; }
  const std::string& path() const { return path_; }

  // Appends `m` and returns once it is on disk (fsync).
  absl::Status Append(const Measurement& m);

  // The model version the log pins its survey to, once Pin has written one.
  const std::optional<PinnedModel>& pinned() const { return pinned_; }
  // Writes the model version the planner pinned the survey to (synced, as Append), so that
  // the survey started again resumes on that version whatever has been published since. A
  // no-op where the log pins one already or `model` is empty (a policy without a model).
  absl::Status Pin(const std::string& model, int version);

 private:
  SurveyLog(std::string path, int fd) : path_(std::move(path)), fd_(fd) {}
  absl::Status Write(const std::string& text);

  std::string path_;
  int fd_;
  std::istringstream replay_;
  int logged_ = 0;
  std::optional<PinnedModel> pinned_;
};

}  // namespace radsearch::client

#endif  // RADSEARCH_CLIENT_SURVEY_LOG_H_
