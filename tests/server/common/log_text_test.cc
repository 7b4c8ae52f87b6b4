#include "server/common/log_text.h"

#include <gtest/gtest.h>

namespace radsearch::server {
namespace {

TEST(LogTextTest, PrintableTextIsKept) {
  EXPECT_EQ(LogSafe("no live session 'abc'"), "no live session 'abc'");
}

TEST(LogTextTest, NothingCanEndTheLineOrForgeAnother) {
  const std::string forged = "bayes\n[2026-12-23 10:00:00.000] [info] session x ended\r\x1b[2J";
  const std::string safe = LogSafe(forged);
  EXPECT_EQ(safe.find('\n'), std::string::npos);
  EXPECT_EQ(safe.find('\r'), std::string::npos);
  EXPECT_EQ(safe, "bayes\\n[2026-12-23 10:00:00.000] [info] session x ended\\r\\x1b[2J");
  EXPECT_EQ(LogSafe(std::string("a\0b\\\t\xff", 6)), "a\\x00b\\\\\\t\\xff");
}

TEST(LogTextTest, LongTextIsCutSayingItsLength) {
  EXPECT_EQ(LogSafe(std::string(2000, 'x'), 4), "xxxx...(2000 bytes)");
  EXPECT_EQ(LogSafe(std::string(1024, 'y')).size(), 1024u);
  EXPECT_EQ(LogSafe(std::string(1025, 'y')), std::string(1024, 'y') + "...(1025 bytes)");
}

}  // namespace
}  // namespace radsearch::server
