#include "client/survey_log.h"

#include <errno.h>
#include <fcntl.h>
#include <unistd.h>

#include <array>
#include <charconv>
#include <cstring>
#include <fstream>
#include <iterator>
#include <utility>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "client/line_detector.h"
#include "common/command_line.h"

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

constexpr char kHeaderStart[] = "# radsearch survey log: ";
constexpr char kPinStart[] = "# pinned by the planner: model ";
constexpr char kUncertaintyStart[] = "background uncertainty ";

// `text` as a number, or nullopt.
template <typename T>
std::optional<T> Number(absl::string_view text) {
  T v{};
  bool ok = false;
  if constexpr (std::is_floating_point_v<T>) {
    ok = absl::SimpleAtod(text, &v);
  } else {
    ok = absl::SimpleAtoi(text, &v);
  }
  return ok ? std::optional<T>(v) : std::nullopt;
}

// `text` less `prefix` and `suffix`, or nullopt where it lacks either.
std::optional<absl::string_view> Between(absl::string_view text, absl::string_view prefix,
                                         absl::string_view suffix = "") {
  if (!absl::ConsumePrefix(&text, prefix) || !absl::ConsumeSuffix(&text, suffix)) {
    return std::nullopt;
  }
  return text;
}

// "M version V": the model and version of the header's model field and of Pin's line.
std::string ModelVersionText(const std::string& model, int version) {
  return absl::StrCat(model, " version ", version);
}
std::optional<PinnedModel> ParseModelVersion(absl::string_view text) {
  const size_t at = text.rfind(" version ");
  if (at == absl::string_view::npos) return std::nullopt;
  std::optional<int> version = Number<int>(text.substr(at + 9));
  if (!version) return std::nullopt;
  return PinnedModel{std::string(text.substr(0, at)), *version};
}

// Drops a last line without its newline, which a crash cut short as it was written (the
// planner never saw it); true where there was one.
bool DropUnfinishedLine(std::string& text) {
  if (text.empty() || text.back() == '\n') return false;
  const size_t end = text.rfind('\n');
  text.erase(end == std::string::npos ? 0 : end + 1);
  return true;
}

// The header's fields, in the order SurveyLogHeader writes them; false where one is amiss.
bool ParseHeaderFields(std::vector<absl::string_view> f, SurveySettings& s) {
  s.background_uncertainty = 0.0;
  if (f.size() == 9) {
    std::optional<absl::string_view> u = Between(f[8], kUncertaintyStart);
    std::optional<double> value;
    if (!u || !(value = Number<double>(*u))) return false;
    s.background_uncertainty = *value;
    f.pop_back();
  }
  if (f.size() != 8) return false;
  std::optional<absl::string_view> v;
  if (!(v = Between(f[0], "area ")) || v->empty()) return false;
  s.area_hash = std::string(*v);
  if (!(v = Between(f[1], "start "))) return false;
  absl::StatusOr<Cell> start = ParseCell(std::string(*v));
  if (!start.ok()) return false;
  s.start = *start;
  if (!(v = Between(f[2], "policy "))) return false;
  s.policy = *v == "default" ? "" : std::string(*v);
  std::optional<PinnedModel> model;
  if (!(v = Between(f[3], "model ")) || !(model = ParseModelVersion(*v))) return false;
  s.model = model->model == "default" ? "" : model->model;
  s.model_version = model->version;
  std::optional<absl::string_view> seed = Between(f[4], "seed ");
  std::optional<absl::string_view> background = Between(f[5], "background ", " cps");
  std::optional<absl::string_view> max_steps = Between(f[6], "max steps ");
  std::optional<absl::string_view> range = Between(f[7], "intensity range ");
  if (!seed || !background || !max_steps || !range) return false;
  std::optional<std::uint64_t> seed_value = Number<std::uint64_t>(*seed);
  std::optional<double> background_value = Number<double>(*background);
  std::optional<int> max_steps_value = Number<int>(*max_steps);
  if (!seed_value || !background_value || !max_steps_value) return false;
  s.seed = *seed_value;
  s.background_cps = *background_value;
  s.max_steps = *max_steps_value;
  s.intensity_range.clear();
  if (*range == "default") return true;
  if (!(range = Between(*range, "", " cps"))) return false;
  // MIN-MAX, where either may have an exponent with a sign ("1e-05").
  for (size_t dash = 1; dash < range->size(); ++dash) {
    if ((*range)[dash] != '-' || (*range)[dash - 1] == 'e') continue;
    std::optional<double> lo = Number<double>(range->substr(0, dash));
    std::optional<double> hi = Number<double>(range->substr(dash + 1));
    if (!lo || !hi) return false;
    s.intensity_range = {*lo, *hi};
    return true;
  }
  return false;
}

}  // namespace

std::string SurveyLogHeader(const SurveySettings& s) {
  const std::string range =
      s.intensity_range.size() == 2
          ? absl::StrCat(s.intensity_range[0], "-", s.intensity_range[1], " cps")
          : "default";
  return absl::StrCat(kHeaderStart, "area ", s.area_hash, ", start ", s.start.x, ",", s.start.y,
                      ", policy ", s.policy.empty() ? "default" : s.policy, ", model ",
                      ModelVersionText(s.model.empty() ? "default" : s.model, s.model_version),
                      ", seed ", s.seed, ", background ", s.background_cps, " cps, max steps ",
                      s.max_steps, ", intensity range ", range,
                      s.background_uncertainty > 0.0
                          ? absl::StrCat(", ", kUncertaintyStart, s.background_uncertainty)
                          : "");
}

absl::StatusOr<SurveySettings> ParseSurveyLogHeader(const std::string& line) {
  SurveySettings s;
  std::optional<absl::string_view> fields = Between(line, kHeaderStart);
  if (!fields || !ParseHeaderFields(absl::StrSplit(*fields, ", "), s)) {
    return absl::InvalidArgumentError(absl::StrCat("'", line, "' is not a survey log's header"));
  }
  return s;
}

absl::StatusOr<SurveyRecord> ReadSurvey(std::istream& in, const std::string& name, const Area& area,
                                        double dwell_seconds) {
  // Where no planner said where to go, a line must name its node.
  static constexpr Cell kUnnamed{-1, -1};
  SurveyRecord record(area);
  std::string text(std::istreambuf_iterator<char>(in), {});
  // A log's last line may be cut short; another file's ends where it ends.
  if (absl::StartsWith(text, kHeaderStart))
    record.dropped_unfinished_line = DropUnfinishedLine(text);
  std::istringstream lines(text);
  std::string line;
  for (int number = 1; std::getline(lines, line); ++number) {
    auto where = [&name, number] { return absl::StrCat(name, " line ", number, ": "); };
    if (number == 1 && absl::StartsWith(line, kHeaderStart)) {
      absl::StatusOr<SurveySettings> settings = ParseSurveyLogHeader(line);
      if (!settings.ok())
        return absl::InvalidArgumentError(absl::StrCat(where(), settings.status().message()));
      if (settings->area_hash != area.Hash()) {
        return absl::FailedPreconditionError(
            absl::StrCat(name, " is the log of a survey of area ", settings->area_hash,
                         ", not of the area given (", area.Hash(), "); give its layout"));
      }
      record.settings = *std::move(settings);
      continue;
    }
    if (std::optional<absl::string_view> pin = Between(line, kPinStart)) {
      record.pinned = ParseModelVersion(*pin);
      if (!record.pinned) {
        return absl::InvalidArgumentError(
            absl::StrCat(where(), "'", line, "' is no model version"));
      }
      continue;
    }
    absl::StatusOr<std::optional<Measurement>> m =
        ParseMeasurementLine(line, kUnnamed, dwell_seconds);
    if (!m.ok()) return absl::InvalidArgumentError(absl::StrCat(where(), m.status().message()));
    if (!m->has_value()) continue;
    if ((*m)->position == kUnnamed && line.find(',') == std::string::npos) {
      return absl::InvalidArgumentError(
          absl::StrCat(where(), "'", line,
                       "' does not say where it was taken: give every line as X,Y COUNTS [DWELL]"));
    }
    if (absl::Status s = record.walk.Observe(**m); !s.ok()) {
      return absl::InvalidArgumentError(absl::StrCat(where(), s.message()));
    }
  }
  return record;
}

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
  } else if (DropUnfinishedLine(text)) {
    if (ftruncate(fd, static_cast<off_t>(text.size())) != 0) {
      return ErrnoError("drop the unfinished last line of", path);
    }
  }
  for (absl::string_view line : absl::StrSplit(text, '\n', absl::SkipEmpty())) {
    if (std::optional<absl::string_view> pin = Between(line, kPinStart)) {
      log->pinned_ = ParseModelVersion(*pin);
      if (!log->pinned_) {
        return absl::DataLossError(absl::StrCat(path, ": '", line, "' is no model version"));
      }
    } else if (line[0] != '#') {
      ++log->logged_;
    }
  }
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

absl::Status SurveyLog::Pin(const std::string& model, int version) {
  if (pinned_ || model.empty()) return absl::OkStatus();
  if (absl::Status s = Write(absl::StrCat(kPinStart, ModelVersionText(model, version), "\n"));
      !s.ok()) {
    return s;
  }
  pinned_ = PinnedModel{model, version};
  return absl::OkStatus();
}

}  // namespace radsearch::client
