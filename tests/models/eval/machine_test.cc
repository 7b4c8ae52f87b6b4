#include "models/eval/machine.h"

#include <gtest/gtest.h>

namespace radsearch {
namespace {

TEST(MachineTest, NamesCoresAndSystem) {
  const std::string m = MachineDescription();
  EXPECT_NE(m.find("cores"), std::string::npos) << m;
  EXPECT_NE(m.find("Linux"), std::string::npos) << m;
}

}  // namespace
}  // namespace radsearch
