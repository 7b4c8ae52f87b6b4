#include "client/line_detector.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <sstream>
#include <vector>

#include "models/sim/scenarios.h"
#include "server/planner/planner_server.h"
#include "tests/support/loopback.h"
#include "tests/support/test_store.h"

namespace radsearch::client {
namespace {

TEST(ParseMeasurementLineTest, CountsDwellAndNode) {
  absl::StatusOr<std::optional<Measurement>> m = ParseMeasurementLine("  31 ", {2, 3}, 1.5);
  ASSERT_TRUE(m.ok() && m->has_value()) << m.status();
  EXPECT_EQ((*m)->position, (Cell{2, 3}));
  EXPECT_EQ((*m)->counts, 31.0);
  EXPECT_EQ((*m)->dwell_seconds, 1.5);

  m = ParseMeasurementLine("62\t2", {2, 3}, 1.0);
  ASSERT_TRUE(m.ok() && m->has_value()) << m.status();
  EXPECT_EQ((*m)->counts, 62.0);
  EXPECT_EQ((*m)->dwell_seconds, 2.0);

  m = ParseMeasurementLine("4,5 0 0.5", {2, 3}, 1.0);
  ASSERT_TRUE(m.ok() && m->has_value()) << m.status();
  EXPECT_EQ((*m)->position, (Cell{4, 5}));
  EXPECT_EQ((*m)->counts, 0.0);
  EXPECT_EQ((*m)->dwell_seconds, 0.5);
}

TEST(ParseMeasurementLineTest, BlankAndCommentLinesAreSkipped) {
  for (const char* line : {"", "   ", "# at the door", "#"}) {
    absl::StatusOr<std::optional<Measurement>> m = ParseMeasurementLine(line, {0, 0}, 1.0);
    ASSERT_TRUE(m.ok()) << line;
    EXPECT_FALSE(m->has_value()) << line;
  }
}

TEST(ParseMeasurementLineTest, ABadLineSaysWhatWasExpected) {
  for (const char* line :
       {"abc", "-3", "nan", "12 0", "12 -1", "12 1 3", "1,2", "1,2 3 4 5", "x,y 3", "1.5,2 3"}) {
    absl::StatusOr<std::optional<Measurement>> m = ParseMeasurementLine(line, {0, 0}, 1.0);
    ASSERT_FALSE(m.ok()) << line;
    EXPECT_TRUE(absl::IsInvalidArgument(m.status())) << line;
    EXPECT_NE(m.status().message().find("COUNTS [DWELL]"), std::string_view::npos)
        << line << ": " << m.status();
  }
}

TEST(LineDetectorTest, EachLineIsTakenWhereThePlannerSaidToGo) {
  std::istringstream in("25\n\n# moved up\n27 2\n1,1 30\n");
  std::vector<Cell> prompts;
  LineDetector d(in, {1, 1}, 1.0, [&prompts](Cell c) { prompts.push_back(c); });
  absl::StatusOr<Measurement> first = d.First();
  ASSERT_TRUE(first.ok()) << first.status();
  EXPECT_EQ(first->position, (Cell{1, 1}));
  absl::StatusOr<std::optional<Measurement>> up = d.Next(Move::kUp);
  ASSERT_TRUE(up.ok() && up->has_value());
  EXPECT_EQ((*up)->position, Neighbor({1, 1}, Move::kUp));
  EXPECT_EQ((*up)->dwell_seconds, 2.0);
  // A move that failed: the line names the node the detector stayed on.
  absl::StatusOr<std::optional<Measurement>> stayed = d.Next(Move::kRight);
  ASSERT_TRUE(stayed.ok() && stayed->has_value());
  EXPECT_EQ((*stayed)->position, (Cell{1, 1}));
  // The next move starts from there; the input has ended.
  absl::StatusOr<std::optional<Measurement>> end = d.Next(Move::kRight);
  ASSERT_TRUE(end.ok());
  EXPECT_FALSE(end->has_value());
  EXPECT_EQ(prompts, (std::vector<Cell>{{1, 1},
                                        Neighbor({1, 1}, Move::kUp),
                                        Neighbor(Neighbor({1, 1}, Move::kUp), Move::kRight),
                                        {2, 1}}));
}

TEST(LineDetectorTest, ABadLineNamesItsNumberAndAnEmptyInputHasNoFirstMeasurement) {
  std::istringstream bad("25\n# fine\nlots\n");
  LineDetector d(bad, {0, 0}, 1.0);
  ASSERT_TRUE(d.First().ok());
  absl::StatusOr<std::optional<Measurement>> m = d.Next(Move::kUp);
  ASSERT_FALSE(m.ok());
  EXPECT_TRUE(absl::IsInvalidArgument(m.status()));
  EXPECT_EQ(m.status().message().rfind("line 3: ", 0), 0u) << m.status();
  EXPECT_NE(m.status().message().find("'lots'"), std::string_view::npos) << m.status();

  std::istringstream empty("# nothing yet\n");
  LineDetector e(empty, {0, 0}, 1.0);
  EXPECT_TRUE(absl::IsInvalidArgument(e.First().status()));
}

TEST(LineDetectorTest, ReplayedLinesComeFirstUnpromptedAndUnrecorded) {
  std::istringstream replay("# the log's header\n0,0 25 1\n0,1 27 1\n");
  std::istringstream in("31\n");
  std::vector<Cell> prompts;
  std::vector<Measurement> recorded;
  LineDetector d(in, {0, 0}, 1.0, [&prompts](Cell c) { prompts.push_back(c); });
  d.ReplayFirst(replay, "walk.log");
  d.RecordWith([&recorded](const Measurement& m) {
    recorded.push_back(m);
    return absl::OkStatus();
  });
  absl::StatusOr<Measurement> first = d.First();
  ASSERT_TRUE(first.ok());
  ASSERT_TRUE(d.Answered(*first).ok());
  absl::StatusOr<std::optional<Measurement>> up = d.Next(Move::kUp);
  ASSERT_TRUE(up.ok() && up->has_value()) << up.status();
  EXPECT_EQ((*up)->counts, 27.0);
  ASSERT_TRUE(d.Answered(**up).ok());
  EXPECT_TRUE(prompts.empty());
  // The replay is over: the input goes on from the last replayed node.
  absl::StatusOr<std::optional<Measurement>> right = d.Next(Move::kRight);
  ASSERT_TRUE(right.ok() && right->has_value()) << right.status();
  EXPECT_EQ((*right)->position, (Cell{1, 1}));
  EXPECT_EQ(prompts, (std::vector<Cell>{{1, 1}}));
  // Recorded once the planner has answered it, not before.
  EXPECT_TRUE(recorded.empty());
  ASSERT_TRUE(d.Answered(**right).ok());
  ASSERT_EQ(recorded.size(), 1u);
  EXPECT_EQ(recorded[0].position, (Cell{1, 1}));
  EXPECT_EQ(recorded[0].counts, 31.0);

  // A bad replayed line names the log and its line; a record that fails is an error.
  std::istringstream bad_replay("# the log's header\n0,0 25 1\nlots\n");
  std::istringstream more("40\n");
  LineDetector b(more, {0, 0}, 1.0);
  b.ReplayFirst(bad_replay, "walk.log");
  b.RecordWith([](const Measurement&) { return absl::UnavailableError("disk full"); });
  absl::StatusOr<Measurement> replayed = b.First();
  ASSERT_TRUE(replayed.ok());
  EXPECT_TRUE(b.Answered(*replayed).ok());
  absl::StatusOr<std::optional<Measurement>> m = b.Next(Move::kUp);
  EXPECT_EQ(m.status().message().rfind("walk.log line 3: ", 0), 0u) << m.status();
  m = b.Next(Move::kUp);
  ASSERT_TRUE(m.ok() && m->has_value()) << m.status();
  EXPECT_TRUE(absl::IsUnavailable(b.Answered(**m))) << m.status();
}

TEST(LineDetectorTest, ASearchThroughAPlannerEndsWithTheInput) {
  std::unique_ptr<planner::PlannerServer> server = testing::StartPlanner();
  PlannerClient client(MakeChannel(testing::Loopback(server->port())));
  // Four background measurements: the planner moves on after each, and the end of the input
  // ends the search with the planner's estimate.
  std::istringstream in("25\n24\n26\n25\n");
  LineDetector d(in, {0, 0}, 1.0);
  RemoteSearchOptions o;
  o.policy = "bayes";
  int answers = 0;
  absl::StatusOr<DetectorSearch> r =
      RunDetectorSearch(client, OneWallArea(), {0, 0}, d, o,
                        [&answers](const std::vector<Measurement>& path, const v1::Guidance& g) {
                          EXPECT_EQ(static_cast<int>(path.size()), g.steps() + 1);
                          EXPECT_FALSE(g.search_ended());
                          ++answers;
                        });
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(answers, 4);
  ASSERT_EQ(r->path.size(), 4u);
  EXPECT_EQ(r->path[0].position, (Cell{0, 0}));
  for (size_t i = 1; i < r->path.size(); ++i) {
    EXPECT_EQ(std::abs(r->path[i].position.x - r->path[i - 1].position.x) +
                  std::abs(r->path[i].position.y - r->path[i - 1].position.y),
              1);
  }
  EXPECT_EQ(r->started.policy(), "bayes");
  EXPECT_NE(r->last.next_move(), v1::MOVE_UNSPECIFIED);

  // A line the planner refuses (a node two moves away) is its error, and ends the session.
  std::istringstream far("25\n5,5 25\n");
  LineDetector jump(far, {0, 0}, 1.0);
  absl::StatusOr<DetectorSearch> refused =
      RunDetectorSearch(client, OneWallArea(), {0, 0}, jump, o);
  EXPECT_TRUE(absl::IsInvalidArgument(refused.status())) << refused.status();
}

}  // namespace
}  // namespace radsearch::client
