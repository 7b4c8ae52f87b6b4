#include "models/policy/policy_setting.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace radsearch {
namespace {

const std::vector<PolicySetting> kKnown = {
    {"weight", "a number", PolicySetting::Kind::kNumber, 0.0, 2.0},
    {"levels", "an integer", PolicySetting::Kind::kInteger, 2.0, 10.0},
    {"plain", "a flag", PolicySetting::Kind::kFlag},
};

TEST(PolicySettingTest, AcceptsKnownSettingsInRange) {
  EXPECT_TRUE(CheckSettings("p", kKnown, {}).ok());
  EXPECT_TRUE(CheckSettings("p", kKnown, {{"weight", 0.0}, {"levels", 10}, {"plain", 1}}).ok());
  EXPECT_TRUE(CheckSettings("p", kKnown, {{"weight", 2.0}}).ok());
}

TEST(PolicySettingTest, RefusesUnknownNamesAndNamesTheKnownOnes) {
  const absl::Status s = CheckSettings("p", kKnown, {{"wieght", 1.0}});
  EXPECT_TRUE(absl::IsInvalidArgument(s));
  EXPECT_EQ(s.message(),
            "policy 'p' takes no setting 'wieght'; its settings: weight, levels, plain");
  EXPECT_EQ(CheckSettings("q", {}, {{"x", 1.0}}).message(),
            "policy 'q' takes no setting 'x'; it takes none");
}

TEST(PolicySettingTest, RefusesValuesOutOfRange) {
  for (const PolicySettings& bad : std::vector<PolicySettings>{
           {{"weight", -0.1}},
           {{"weight", 2.5}},
           {{"weight", std::numeric_limits<double>::quiet_NaN()}},
           {{"weight", std::numeric_limits<double>::infinity()}},
           {{"levels", 1}},
           {{"levels", 3.5}},
           {{"plain", 0.0}},
       }) {
    const absl::Status s = CheckSettings("p", kKnown, bad);
    EXPECT_TRUE(absl::IsInvalidArgument(s)) << bad.begin()->first << " " << bad.begin()->second;
    EXPECT_NE(s.message().find(bad.begin()->first), std::string::npos) << s;
  }
}

TEST(PolicySettingTest, SettingOfSaysWhatWasGiven) {
  const PolicySettings given = {{"weight", 0.5}};
  EXPECT_EQ(SettingOf(given, "weight"), 0.5);
  EXPECT_FALSE(SettingOf(given, "levels").has_value());
}

}  // namespace
}  // namespace radsearch
