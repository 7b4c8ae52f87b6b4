#include "server/common/secure_random.h"

#include <gtest/gtest.h>

#include <set>

namespace radsearch::server {
namespace {

TEST(SecureRandomTest, GivesTwoHexDigitsPerByte) {
  absl::StatusOr<std::string> id = SecureRandomHex(16);
  ASSERT_TRUE(id.ok());
  EXPECT_EQ(id->size(), 32u);
  EXPECT_EQ(id->find_first_not_of("0123456789abcdef"), std::string::npos) << *id;
  EXPECT_EQ(*SecureRandomHex(0), "");
}

TEST(SecureRandomTest, IdsDoNotRepeatAndUseEveryDigit) {
  std::set<std::string> ids;
  std::set<char> digits;
  for (int i = 0; i < 10000; ++i) {
    const std::string id = *SecureRandomHex(16);
    ids.insert(id);
    digits.insert(id.begin(), id.end());
  }
  EXPECT_EQ(ids.size(), 10000u);
  EXPECT_EQ(digits.size(), 16u);
}

}  // namespace
}  // namespace radsearch::server
