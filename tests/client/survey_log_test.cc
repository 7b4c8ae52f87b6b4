#include "client/survey_log.h"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <string>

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

}  // namespace
}  // namespace radsearch::client
