#include "client/line_detector.h"

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "common/command_line.h"

namespace radsearch::client {

namespace {

constexpr char kExpected[] = "expected COUNTS [DWELL] or X,Y COUNTS [DWELL]";

// A finite number at least `min` (above it when `strict`), else an error naming `what`.
absl::StatusOr<double> ParseNumber(const std::string& text, const char* what, double min,
                                   bool strict) {
  double v = 0.0;
  if (!absl::SimpleAtod(text, &v) || !std::isfinite(v) || v < min || (strict && v == min)) {
    return absl::InvalidArgumentError(absl::StrCat(what, " must be a number ",
                                                   strict ? "> " : ">= ", min, ", got '", text,
                                                   "' (", kExpected, ")"));
  }
  return v;
}

}  // namespace

absl::StatusOr<std::optional<Measurement>> ParseMeasurementLine(const std::string& line,
                                                                Cell expected,
                                                                double dwell_seconds) {
  const std::string text(absl::StripAsciiWhitespace(line));
  if (text.empty() || text[0] == '#') return std::optional<Measurement>();
  std::vector<std::string> words = absl::StrSplit(text, absl::ByAnyChar(" \t"), absl::SkipEmpty());
  Measurement m{expected, 0.0, dwell_seconds};
  size_t next = 0;
  if (words[0].find(',') != std::string::npos) {
    absl::StatusOr<Cell> node = ParseCell(words[0]);
    if (!node.ok()) {
      return absl::InvalidArgumentError(
          absl::StrCat(node.status().message(), " (", kExpected, ")"));
    }
    m.position = *node;
    next = 1;
  }
  const size_t left = words.size() - next;
  if (left < 1 || left > 2) {
    return absl::InvalidArgumentError(absl::StrCat("'", text, "': ", kExpected));
  }
  absl::StatusOr<double> counts = ParseNumber(words[next], "COUNTS", 0.0, false);
  if (!counts.ok()) return counts.status();
  m.counts = *counts;
  if (left == 2) {
    absl::StatusOr<double> dwell = ParseNumber(words[next + 1], "DWELL", 0.0, true);
    if (!dwell.ok()) return dwell.status();
    m.dwell_seconds = *dwell;
  }
  return std::optional<Measurement>(m);
}

LineDetector::LineDetector(std::istream& in, Cell start, double dwell_seconds,
                           std::function<void(Cell)> prompt)
    : in_(in), at_(start), dwell_seconds_(dwell_seconds), prompt_(std::move(prompt)) {}

absl::StatusOr<Measurement> LineDetector::First() {
  absl::StatusOr<std::optional<Measurement>> m = Read(at_);
  if (!m.ok()) return m.status();
  if (!m->has_value()) {
    return absl::InvalidArgumentError("no measurement: the input ended before the first line");
  }
  return **m;
}

absl::StatusOr<std::optional<Measurement>> LineDetector::Next(Move move) {
  return Read(Neighbor(at_, move));
}

void LineDetector::ReplayFirst(std::istream& replay, const std::string& name) {
  replay_ = &replay;
  replay_where_ = absl::StrCat(name, " line ");
}

void LineDetector::RecordWith(std::function<absl::Status(const Measurement&)> record) {
  record_ = std::move(record);
}

absl::StatusOr<std::optional<Measurement>> LineDetector::Read(Cell expected) {
  if (replay_ != nullptr) {
    absl::StatusOr<std::optional<Measurement>> m =
        ReadFrom(*replay_, replay_line_, replay_where_, expected);
    if (!m.ok()) return m;
    if (m->has_value()) {
      ++replayed_;
      return m;
    }
    replay_ = nullptr;  // Replayed in full: the input goes on from here.
  }
  if (prompt_) prompt_(expected);
  return ReadFrom(in_, line_number_, "line ", expected);
}

void LineDetector::OnStarted(std::function<absl::Status(const v1::StartSearchResponse&)> started) {
  started_ = std::move(started);
}

absl::Status LineDetector::Started(const v1::StartSearchResponse& started) {
  return started_ ? started_(started) : absl::OkStatus();
}

absl::Status LineDetector::Answered(const Measurement& m) {
  // The answers come in the order of the measurements, the replayed ones first.
  const bool replayed = answered_++ < replayed_;
  return replayed || !record_ ? absl::OkStatus() : record_(m);
}

absl::StatusOr<std::optional<Measurement>> LineDetector::ReadFrom(std::istream& in,
                                                                  int& line_number,
                                                                  const std::string& where,
                                                                  Cell expected) {
  std::string line;
  while (std::getline(in, line)) {
    ++line_number;
    absl::StatusOr<std::optional<Measurement>> m =
        ParseMeasurementLine(line, expected, dwell_seconds_);
    if (!m.ok()) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, line_number, ": ", m.status().message()));
    }
    if (m->has_value()) {
      at_ = (*m)->position;
      return m;
    }
  }
  return std::optional<Measurement>();
}

}  // namespace radsearch::client
