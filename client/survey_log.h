// A survey's measurements kept on disk as they are taken, so that a survey whose client died
// (a flat battery, a closed terminal) can go on where it stopped: started again with the same
// log, it replays the measurements to a new planner session, which then gives the answer the
// lost one would have given.
#ifndef RADSEARCH_CLIENT_SURVEY_LOG_H_
#define RADSEARCH_CLIENT_SURVEY_LOG_H_

#include <memory>
#include <sstream>
#include <string>

#include "absl/status/statusor.h"
#include "models/sim/search_state.h"

namespace radsearch::client {

// "X,Y COUNTS DWELL", a line LineDetector reads back as the same measurement (the numbers in
// their shortest form that parses back to the same double).
std::string FormatMeasurementLine(const Measurement& m);

// The file: its first line `header`, which says what survey it is, then one measurement per
// line as FormatMeasurementLine writes it.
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

 private:
  SurveyLog(std::string path, int fd) : path_(std::move(path)), fd_(fd) {}
  absl::Status Write(const std::string& text);

  std::string path_;
  int fd_;
  std::istringstream replay_;
  int logged_ = 0;
};

}  // namespace radsearch::client

#endif  // RADSEARCH_CLIENT_SURVEY_LOG_H_
