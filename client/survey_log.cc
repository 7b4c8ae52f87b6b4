#include "client/survey_log.h"

#include <errno.h>
#include <fcntl.h>
#include <unistd.h>

#include <array>
#include <charconv>
#include <cstring>
#include <fstream>
#include <iterator>

#include "absl/strings/str_cat.h"

namespace radsearch::client {

namespace {

std::string Shortest(double v) {
  std::array<char, 64> buf;
  const std::to_chars_result r = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return std::string(buf.data(), r.ptr);
}

// NOT_FOUND, PERMISSION_DENIED, ... as errno says.
absl::Status ErrnoError(const std::string& what, const std::string& path) {
  const int error = errno;
  return absl::Status(absl::ErrnoToStatusCode(error),
                      absl::StrCat("cannot ", what, " ", path, ": ", strerror(error)));
}

}  // namespace

std::string FormatMeasurementLine(const Measurement& m) {
  return absl::StrCat(m.position.x, ",", m.position.y, " ", Shortest(m.counts), " ",
                      Shortest(m.dwell_seconds));
}

absl::StatusOr<std::unique_ptr<SurveyLog>> SurveyLog::Open(const std::string& path,
                                                           const std::string& header) {
  std::string text;
  if (std::ifstream in(path); in) {
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const int fd = open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) return ErrnoError("open the survey log", path);
  std::unique_ptr<SurveyLog> log(new SurveyLog(path, fd));
  if (text.find('\n') == std::string::npos && header.rfind(text, 0) == 0) {
    // A new log, or one whose header a crash cut short (no measurement was logged).
    if (ftruncate(fd, 0) != 0) return ErrnoError("rewrite", path);
    if (absl::Status s = log->Write(header + "\n"); !s.ok()) return s;
    text = header + "\n";
  } else if (const std::string first = text.substr(0, text.find('\n')); first != header) {
    return absl::FailedPreconditionError(
        absl::StrCat(path, " is the log of another survey: its first line is '", first,
                     "', this survey's would be '", header, "'; give another log file"));
  } else if (text.back() != '\n') {
    // A line cut short by a crash mid-write: the planner never saw it, so it is dropped.
    text.erase(text.rfind('\n') + 1);
    if (ftruncate(fd, static_cast<off_t>(text.size())) != 0) {
      return ErrnoError("drop the unfinished last line of", path);
    }
  }
  for (char c : text) log->logged_ += c == '\n';
  --log->logged_;  // The header.
  log->replay_.str(text);
  return log;
}

SurveyLog::~SurveyLog() { close(fd_); }

absl::Status SurveyLog::Write(const std::string& text) {
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = write(fd_, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return ErrnoError("write to the survey log", path_);
    done += static_cast<size_t>(n);
  }
  if (fsync(fd_) != 0) return ErrnoError("sync the survey log", path_);
  return absl::OkStatus();
}

absl::Status SurveyLog::Append(const Measurement& m) {
  return Write(FormatMeasurementLine(m) + "\n");
}

}  // namespace radsearch::client
