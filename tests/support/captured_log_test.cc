#include "tests/support/captured_log.h"

#include <gtest/gtest.h>

namespace radsearch::testing {
namespace {

TEST(CapturedLogTest, CapturesEveryLevelAndGivesTheLoggerBack) {
  const std::shared_ptr<spdlog::logger> before = spdlog::default_logger();
  before->set_level(spdlog::level::warn);
  {
    const CapturedLog log;
    spdlog::debug("a {}", 1);
    spdlog::warn("b");
    EXPECT_EQ(log.text(), "[debug] a 1\n[warning] b\n");
  }
  EXPECT_EQ(spdlog::default_logger(), before);
  EXPECT_EQ(before->level(), spdlog::level::warn);
  before->set_level(spdlog::level::info);
}

}  // namespace
}  // namespace radsearch::testing
