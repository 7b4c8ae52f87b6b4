#include "server/common/metrics.h"

#include <gtest/gtest.h>

#include <fstream>

#include "tests/support/http_get.h"
#include "tests/support/run_command.h"
#include "tests/support/scratch_dir.h"

namespace radsearch::server {
namespace {

// Whether Prometheus' own linter (promtool, Debian's prometheus package) accepts `text`.
::testing::AssertionResult PromtoolAccepts(const std::string& text) {
  radsearch::testing::ScratchDir dir;
  const std::string path = dir.str() + "/metrics.txt";
  std::ofstream(path) << text;
  const radsearch::testing::CommandResult r =
      radsearch::testing::RunCommand("promtool check metrics < " + path);
  if (r.code == 0) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "promtool: " << r.out << r.err << "\non:\n" << text;
}

TEST(MetricsTest, ServesCallsAndReadFamiliesThatPromtoolAccepts) {
  absl::StatusOr<std::unique_ptr<Metrics>> m = Metrics::Create("127.0.0.1:0", "test server");
  ASSERT_TRUE(m.ok()) << m.status();
  ASSERT_GT((*m)->port(), 0);
  (*m)->CountCall("radsearch.v1.SearchPlanner/Observe", "OK", 120e-6);
  (*m)->CountCall("radsearch.v1.SearchPlanner/Observe", "OK", 90e-6);
  (*m)->CountCall("radsearch.v1.SearchPlanner/Observe", "NOT_FOUND", 30e-6);
  int live = 3;
  (*m)->AddGauge("live_things", "Things alive, by kind", [&live] {
    return Samples{{{{"kind", "a"}}, double(live)}, {{{"kind", "b"}}, 1.0}};
  });
  (*m)->AddCounter("done_total", "Things done", [] { return Samples{{{}, 7.0}}; });
  live = 4;
  const std::string text = radsearch::testing::HttpGet((*m)->port(), "/metrics");
  EXPECT_NE(text.find("radsearch_grpc_calls_total{code=\"OK\",method=\"radsearch.v1.SearchPlanner/"
                      "Observe\"} 2"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("code=\"NOT_FOUND\""), std::string::npos);
  EXPECT_NE(text.find("radsearch_grpc_call_seconds_bucket{method=\"radsearch.v1.SearchPlanner/"
                      "Observe\",le=\"0.0001\"} 2"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("radsearch_live_things{kind=\"a\"} 4"), std::string::npos) << text;
  EXPECT_NE(text.find("# TYPE radsearch_done_total counter"), std::string::npos) << text;
  EXPECT_TRUE(PromtoolAccepts(text));
  (*m)->Clear();
  EXPECT_EQ((*m)->Text().find("live_things"), std::string::npos);
}

TEST(MetricsTest, OnlyKnownMethodsGetTheirOwnLabel) {
  EXPECT_EQ(MethodLabel("/radsearch.v1.SearchPlanner/Observe"),
            "radsearch.v1.SearchPlanner/Observe");
  EXPECT_EQ(MethodLabel("/radsearch.v1.Trainer/SubmitLayout"), "radsearch.v1.Trainer/SubmitLayout");
  EXPECT_EQ(MethodLabel("/grpc.health.v1.Health/Check"), "grpc.health.v1.Health/Check");
  for (const char* made_up : {"/radsearch.v1.SearchPlanner/Nope", "/x/y", "/a/b/c", "", "/",
                              "/radsearch.v1.SearchPlanner"}) {
    EXPECT_EQ(MethodLabel(made_up), "unknown") << made_up;
  }
  EXPECT_EQ(MethodLabel(nullptr), "unknown");
}

TEST(MetricsTest, ABadOrTakenAddressIsRefused) {
  EXPECT_TRUE(absl::IsInvalidArgument(Metrics::Create("no-port", "s").status()));
  absl::StatusOr<std::unique_ptr<Metrics>> first = Metrics::Create("127.0.0.1:0", "s");
  ASSERT_TRUE(first.ok());
  absl::StatusOr<std::unique_ptr<Metrics>> second =
      Metrics::Create("127.0.0.1:" + std::to_string((*first)->port()), "s");
  EXPECT_TRUE(absl::IsUnavailable(second.status())) << second.status();
}

TEST(MetricsTest, WithoutAnAddressItCountsAndServesNothing) {
  absl::StatusOr<std::unique_ptr<Metrics>> m = Metrics::Create("", "s");
  ASSERT_TRUE(m.ok());
  EXPECT_EQ((*m)->port(), 0);
  (*m)->CountCall("radsearch.v1.Trainer/GetJob", "OK", 0.001);
  EXPECT_NE((*m)->Text().find("radsearch.v1.Trainer/GetJob"), std::string::npos);
}

}  // namespace
}  // namespace radsearch::server
