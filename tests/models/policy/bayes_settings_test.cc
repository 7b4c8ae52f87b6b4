#include "models/policy/bayes_settings.h"

#include <gtest/gtest.h>

#include <set>

namespace radsearch {
namespace {

TEST(BayesSettingsTest, NoSettingsGiveTheDefaultOptions) {
  const BayesPolicy::Options d;
  const BayesPolicy::Options o = BayesOptionsFrom({});
  EXPECT_EQ(o.distance_power, d.distance_power);
  EXPECT_EQ(o.spread_weight, d.spread_weight);
  EXPECT_EQ(o.lookahead, d.lookahead);
  EXPECT_EQ(o.posterior.intensity_levels, d.posterior.intensity_levels);
  EXPECT_EQ(o.posterior.narrow_peaks, d.posterior.narrow_peaks);
  EXPECT_EQ(o.revisit_penalty, d.revisit_penalty);
  EXPECT_EQ(o.tour, d.tour);
  EXPECT_EQ(o.see_ratio, d.see_ratio);
  EXPECT_EQ(o.local_mass, d.local_mass);
  EXPECT_EQ(o.local_moves, d.local_moves);
  EXPECT_EQ(o.hidden_mass, d.hidden_mass);
}

TEST(BayesSettingsTest, EverySettingReachesItsField) {
  const BayesPolicy::Options o = BayesOptionsFrom({{"distance-power", 2.5},
                                                   {"power-signal-ratio", 0.7},
                                                   {"no-lookahead", 1},
                                                   {"spread-weight", 0.4},
                                                   {"spread-signal-ratio", 2.0},
                                                   {"strong-spread-weight", 0.05},
                                                   {"levels-sum", 1},
                                                   {"intensity-levels", 16},
                                                   {"intensity-prior-power", 1.0},
                                                   {"revisit-penalty", 0.9},
                                                   {"no-tour", 1},
                                                   {"see-ratio", 0.5},
                                                   {"local-mass", 0.4},
                                                   {"local-moves", 5},
                                                   {"hidden-mass", 0.6}});
  EXPECT_EQ(o.distance_power, 2.5);
  EXPECT_EQ(o.power_signal_ratio, 0.7);
  EXPECT_FALSE(o.lookahead);
  EXPECT_EQ(o.spread_weight, 0.4);
  EXPECT_EQ(o.spread_signal_ratio, 2.0);
  EXPECT_EQ(o.strong_spread_weight, 0.05);
  EXPECT_FALSE(o.posterior.narrow_peaks);
  EXPECT_EQ(o.posterior.intensity_levels, 16);
  EXPECT_EQ(o.posterior.intensity_prior_power, 1.0);
  EXPECT_EQ(o.revisit_penalty, 0.9);
  EXPECT_FALSE(o.tour);
  EXPECT_EQ(o.see_ratio, 0.5);
  EXPECT_EQ(o.local_mass, 0.4);
  EXPECT_EQ(o.local_moves, 5);
  EXPECT_EQ(o.hidden_mass, 0.6);
}

TEST(BayesSettingsTest, NamesAreUniqueAndEachHasHelpAndARange) {
  std::set<std::string> names;
  for (const PolicySetting& s : BayesSettings()) {
    EXPECT_TRUE(names.insert(s.name).second) << s.name;
    EXPECT_FALSE(s.help.empty()) << s.name;
    if (s.kind != PolicySetting::Kind::kFlag) {
      EXPECT_LT(s.min, s.max) << s.name;
    }
  }
  EXPECT_EQ(names.size(), 15u);
  // The ranges refuse what the policy cannot take.
  EXPECT_FALSE(CheckSettings("bayes", BayesSettings(), {{"distance-power", 0.5}}).ok());
  EXPECT_FALSE(CheckSettings("bayes", BayesSettings(), {{"intensity-levels", 1}}).ok());
}

}  // namespace
}  // namespace radsearch
