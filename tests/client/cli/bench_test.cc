// radsearch bench: the binary against real servers on 127.0.0.1.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "tests/client/cli/cli_fixture.h"

namespace radsearch::client {
namespace {

TEST_F(RadsearchCliTest, BenchPrintsLatencyAndThroughput) {
  const Result r = Cli("bench --sessions 4 --seconds 0.3 --json" + planner_addr_);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["observations"].get<int>(), 0);
  EXPECT_EQ(j["errors"], 0);
  EXPECT_GT(j["observe_latency_us"]["p50"].get<double>(), 0.0);
}

}  // namespace
}  // namespace radsearch::client
