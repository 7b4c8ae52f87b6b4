#include "client/survey_log.h"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"
#include "client/line_detector.h"
#include "tests/support/scratch_dir.h"

namespace radsearch::client {
namespace {

constexpr char kHeader[] = "# radsearch survey log: test";

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::string Replayed(SurveyLog& log) {
  return std::string(std::istreambuf_iterator<char>(log.replay()), {});
}

TEST(SurveyLogTest, AMeasurementLineParsesBackToTheSameMeasurement) {
  for (const Measurement& m : {Measurement{{3, 4}, 27.0, 1.0}, Measurement{{0, 9}, 0.1, 0.3},
                               Measurement{{12, 0}, 123456789.0, 2.5}}) {
    const std::string line = FormatMeasurementLine(m);
    absl::StatusOr<std::optional<Measurement>> back = ParseMeasurementLine(line, {0, 0}, 7.0);
    ASSERT_TRUE(back.ok() && back->has_value()) << line << ": " << back.status();
    EXPECT_EQ((*back)->position, m.position) << line;
    EXPECT_EQ((*back)->counts, m.counts) << line;
    EXPECT_EQ((*back)->dwell_seconds, m.dwell_seconds) << line;
  }
  EXPECT_EQ(FormatMeasurementLine({{3, 4}, 27.0, 1.0}), "3,4 27 1");
}

TEST(SurveyLogTest, ALogIsWrittenAsItGoesAndReplayedWhenOpenedAgain) {
  testing::ScratchDir dir;
  const std::string path = dir.str() + "/walk.log";
  {
    absl::StatusOr<std::unique_ptr<SurveyLog>> log = SurveyLog::Open(path, kHeader);
    ASSERT_TRUE(log.ok()) << log.status();
    EXPECT_EQ((*log)->logged(), 0);
    EXPECT_EQ(Replayed(**log), std::string(kHeader) + "\n");
    ASSERT_TRUE((*log)->Append({{0, 0}, 25.0, 1.0}).ok());
    // On disk at once, not when the log closes.
    EXPECT_EQ(ReadFile(path), std::string(kHeader) + "\n0,0 25 1\n");
    ASSERT_TRUE((*log)->Append({{0, 1}, 27.0, 0.5}).ok());
  }
  absl::StatusOr<std::unique_ptr<SurveyLog>> again = SurveyLog::Open(path, kHeader);
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_EQ((*again)->logged(), 2);
  EXPECT_EQ(Replayed(**again), std::string(kHeader) + "\n0,0 25 1\n0,1 27 0.5\n");
  ASSERT_TRUE((*again)->Append({{1, 1}, 31.0, 1.0}).ok());
  EXPECT_EQ(ReadFile(path), std::string(kHeader) + "\n0,0 25 1\n0,1 27 0.5\n1,1 31 1\n");
}

TEST(SurveyLogTest, ALogOfAnotherSurveyIsRefused) {
  testing::ScratchDir dir;
  const std::string path = dir.str() + "/walk.log";
  std::ofstream(path) << "# radsearch survey log: another\n0,0 25 1\n";
  absl::StatusOr<std::unique_ptr<SurveyLog>> log = SurveyLog::Open(path, kHeader);
  ASSERT_TRUE(absl::IsFailedPrecondition(log.status())) << log.status();
  EXPECT_NE(log.status().message().find("'# radsearch survey log: another'"), std::string::npos)
      << log.status();
  EXPECT_EQ(ReadFile(path), "# radsearch survey log: another\n0,0 25 1\n");  // Left as it was.
  EXPECT_TRUE(absl::IsNotFound(SurveyLog::Open(dir.str() + "/no/such/dir", kHeader).status()));
}

TEST(SurveyLogTest, ALineCutShortByACrashIsDropped) {
  testing::ScratchDir dir;
  const std::string path = dir.str() + "/walk.log";
  std::ofstream(path) << kHeader << "\n0,0 25 1\n0,1 2";
  absl::StatusOr<std::unique_ptr<SurveyLog>> log = SurveyLog::Open(path, kHeader);
  ASSERT_TRUE(log.ok()) << log.status();
  EXPECT_EQ(Replayed(**log), std::string(kHeader) + "\n0,0 25 1\n");
  ASSERT_TRUE((*log)->Append({{0, 1}, 27.0, 1.0}).ok());
  EXPECT_EQ(ReadFile(path), std::string(kHeader) + "\n0,0 25 1\n0,1 27 1\n");
  // So is a header cut short.
  const std::string cut = dir.str() + "/cut.log";
  std::ofstream(cut) << "# radsearch surv";
  log = SurveyLog::Open(cut, kHeader);
  ASSERT_TRUE(log.ok()) << log.status();
  EXPECT_EQ((*log)->logged(), 0);
  EXPECT_EQ(ReadFile(cut), std::string(kHeader) + "\n");
}

// The model version the planner chose is kept once, and read back when the log opens again.
TEST(SurveyLogTest, ALogKeepsTheModelVersionItsSurveyIsPinnedTo) {
  testing::ScratchDir dir;
  const std::string path = dir.str() + "/walk.log";
  {
    absl::StatusOr<std::unique_ptr<SurveyLog>> log = SurveyLog::Open(path, kHeader);
    ASSERT_TRUE(log.ok()) << log.status();
    EXPECT_FALSE((*log)->pinned().has_value());
    ASSERT_TRUE((*log)->Pin("", 0).ok());  // A policy without a model: nothing to pin.
    EXPECT_FALSE((*log)->pinned().has_value());
    ASSERT_TRUE((*log)->Pin("dqn-10x10", 2).ok());
    ASSERT_TRUE((*log)->Append({{0, 0}, 25.0, 1.0}).ok());
    ASSERT_TRUE((*log)->Pin("dqn-10x10", 3).ok());  // Pinned already: left as it was.
  }
  const std::string text =
      std::string(kHeader) + "\n# pinned by the planner: model dqn-10x10 version 2\n0,0 25 1\n";
  EXPECT_EQ(ReadFile(path), text);
  absl::StatusOr<std::unique_ptr<SurveyLog>> again = SurveyLog::Open(path, kHeader);
  ASSERT_TRUE(again.ok()) << again.status();
  ASSERT_TRUE((*again)->pinned().has_value());
  EXPECT_EQ((*again)->pinned()->model, "dqn-10x10");
  EXPECT_EQ((*again)->pinned()->version, 2);
  EXPECT_EQ((*again)->logged(), 1);
  EXPECT_EQ(Replayed(**again), text);  // LineDetector skips the '#' line.
  std::ofstream(path, std::ios::app) << "# pinned by the planner: model dqn-10x10 version x\n";
  EXPECT_TRUE(absl::IsDataLoss(SurveyLog::Open(path, kHeader).status()));
}

// The header the first logs were written with parses, and what it parses to writes it again.
TEST(SurveyLogTest, AHeaderHoldsTheSurveysSettings) {
  const std::string told =
      "# radsearch survey log: area 3f2a, start 0,1, policy bayes, model default version 0, "
      "seed 7, background 25.5 cps, max steps 60, intensity range 450-550 cps";
  absl::StatusOr<SurveySettings> s = ParseSurveyLogHeader(told);
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(s->area_hash, "3f2a");
  EXPECT_EQ(s->start, (Cell{0, 1}));
  EXPECT_EQ(s->policy, "bayes");
  EXPECT_EQ(s->model, "");
  EXPECT_EQ(s->model_version, 0);
  EXPECT_EQ(s->seed, 7u);
  EXPECT_EQ(s->background_cps, 25.5);
  EXPECT_EQ(s->max_steps, 60);
  EXPECT_EQ(s->intensity_range, (std::vector<double>{450.0, 550.0}));
  EXPECT_EQ(s->background_uncertainty, 0.0);
  EXPECT_EQ(SurveyLogHeader(*s), told);
  // An uncertain background adds a last field; a known one leaves the header as it was.
  s->background_uncertainty = 0.2;
  const std::string uncertain = SurveyLogHeader(*s);
  EXPECT_EQ(uncertain, told + ", background uncertainty 0.2");
  EXPECT_EQ(ParseSurveyLogHeader(uncertain)->background_uncertainty, 0.2);

  SurveySettings untold;
  untold.area_hash = "9c";
  untold.model = "dqn-10x10";
  untold.model_version = 2;
  untold.intensity_range = {1e-05, 2e+06};
  const std::string line = SurveyLogHeader(untold);
  EXPECT_EQ(line,
            "# radsearch survey log: area 9c, start 0,0, policy default, model dqn-10x10 version "
            "2, seed 1, background 25 cps, max steps 100, intensity range 1e-05-2e+06 cps");
  s = ParseSurveyLogHeader(line);
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(s->policy, "");
  EXPECT_EQ(s->model, "dqn-10x10");
  EXPECT_EQ(s->model_version, 2);
  EXPECT_EQ(s->intensity_range, untold.intensity_range);
  untold.intensity_range.clear();
  EXPECT_TRUE(ParseSurveyLogHeader(SurveyLogHeader(untold))->intensity_range.empty());

  for (const std::string& bad :
       {std::string("# radsearch survey log: test"), std::string("0,0 25 1"),
        told.substr(0, told.size() - 4), absl::StrReplaceAll(told, {{"seed 7", "seed x"}}),
        absl::StrReplaceAll(told, {{", max steps 60", ""}}), told + ", background uncertainty x",
        told + ", seed 8"}) {
    EXPECT_TRUE(absl::IsInvalidArgument(ParseSurveyLogHeader(bad).status())) << bad;
  }
}

class ReadSurveyTest : public ::testing::Test {
 protected:
  absl::StatusOr<SurveyRecord> Read(const std::string& text, const Area& area) {
    std::istringstream in(text);
    return ReadSurvey(in, "walk.log", area, 1.0);
  }
  // The status message of reading `text` on the empty area, which must fail with `code`.
  std::string Refusal(const std::string& text, absl::StatusCode code) {
    const absl::StatusOr<SurveyRecord> r = Read(text, area_);
    EXPECT_EQ(r.status().code(), code) << text << ": " << r.status();
    return std::string(r.status().message());
  }
  const Area area_ = Area::Empty(10, 10);
  const std::string header_ = [this] {
    SurveySettings s;
    s.area_hash = area_.Hash();
    s.background_cps = 30.0;
    return SurveyLogHeader(s);
  }();
};

TEST_F(ReadSurveyTest, ALogReadsBackAsItsSettingsAndItsWalk) {
  const absl::StatusOr<SurveyRecord> r = Read(header_ + "\n0,0 25 1\n# a note\n\n0,1 27\n", area_);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_TRUE(r->settings.has_value());
  EXPECT_EQ(r->settings->background_cps, 30.0);
  ASSERT_EQ(r->walk.history().size(), 2u);
  EXPECT_EQ(r->walk.history()[1].position, (Cell{0, 1}));
  EXPECT_EQ(r->walk.history()[1].counts, 27.0);
  EXPECT_EQ(r->walk.history()[1].dwell_seconds, 1.0);
  EXPECT_FALSE(r->dropped_unfinished_line);
  EXPECT_FALSE(r->pinned.has_value());
  // The model version the planner pinned the survey to: it ran a model.
  const absl::StatusOr<SurveyRecord> pinned =
      Read(header_ + "\n0,0 25 1\n# pinned by the planner: model dqn-10x10 version 2\n", area_);
  ASSERT_TRUE(pinned.ok()) << pinned.status();
  ASSERT_TRUE(pinned->pinned.has_value());
  EXPECT_EQ(pinned->pinned->model, "dqn-10x10");
  EXPECT_EQ(pinned->pinned->version, 2);
  // A line cut short by a crash is dropped, as SurveyLog::Open drops it.
  const absl::StatusOr<SurveyRecord> cut = Read(header_ + "\n0,0 25 1\n0,1 2", area_);
  ASSERT_TRUE(cut.ok()) << cut.status();
  EXPECT_EQ(cut->walk.history().size(), 1u);
  EXPECT_TRUE(cut->dropped_unfinished_line);
  // Lines without a header are a walk too, the last one whole without its newline.
  const absl::StatusOr<SurveyRecord> plain = Read("0,0 25 1\n1,0 26 2", area_);
  ASSERT_TRUE(plain.ok()) << plain.status();
  EXPECT_FALSE(plain->settings.has_value());
  ASSERT_EQ(plain->walk.history().size(), 2u);
  EXPECT_EQ(plain->walk.history()[1].dwell_seconds, 2.0);
}

TEST_F(ReadSurveyTest, WhatIsNoWalkOnTheAreaIsRefusedNamingTheLine) {
  const std::pair<const char*, const char*> cases[] = {
      {"0,0 25\n25\n", "walk.log line 2: '25' does not say where it was taken"},
      {"0,0 25\n0,2 25\n",
       "walk.log line 2: position (0, 2) is not reachable in one move from (0, 0)"},
      {"-1,-1 25\n", "walk.log line 1: position (-1, -1) lies off the 10 x 10 area"},
      {"0,0 lots\n", "walk.log line 1: COUNTS must be a number >= 0, got 'lots'"},
      {"# radsearch survey log: area\n0,0 25\n",
       "walk.log line 1: '# radsearch survey log: area' is not a survey log's header"},
      {"0,0 25\n# pinned by the planner: model dqn-10x10 version x\n",
       "walk.log line 2: '# pinned by the planner: model dqn-10x10 version x' is no model "
       "version"}};
  for (const auto& [text, error] : cases) {
    EXPECT_NE(Refusal(text, absl::StatusCode::kInvalidArgument).find(error), std::string::npos)
        << text;
  }
  // The log of a survey of another area.
  const Area walled = *Area::FromWalls(10, 10, {{5, 5}});
  const absl::StatusOr<SurveyRecord> other = Read(header_ + "\n0,0 25 1\n", walled);
  EXPECT_TRUE(absl::IsFailedPrecondition(other.status())) << other.status();
  EXPECT_NE(other.status().message().find(absl::StrCat("walk.log is the log of a survey of area ",
                                                       area_.Hash(), ", not of the area given (",
                                                       walled.Hash(), ")")),
            std::string::npos)
      << other.status();
}

}  // namespace
}  // namespace radsearch::client
