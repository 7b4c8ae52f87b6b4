// radsearch policies: the binary against real servers on 127.0.0.1.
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

TEST_F(RadsearchCliTest, PoliciesSayWhatEachTakes) {
  const Result r = Cli("policies --json" + planner_addr_);
  ASSERT_EQ(r.code, 0);
  const nlohmann::json policies = nlohmann::json::parse(r.out);
  EXPECT_GE(policies.size(), 6u);
  for (const nlohmann::json& p : policies) {
    EXPECT_EQ(p["takes_intensity_range"].get<bool>(), p["name"] == "bayes") << p;
    EXPECT_EQ(p["learns_background"].get<bool>(), p["name"] == "bayes" || p["name"] == "dqn") << p;
  }
  const Result text = Cli("policies" + planner_addr_);
  EXPECT_NE(text.out.find("bayes"), std::string::npos);
}

}  // namespace
}  // namespace radsearch::client
