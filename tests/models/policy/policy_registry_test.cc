#include "models/policy/policy_registry.h"

#include <gtest/gtest.h>

#include <limits>

#include "models/policy/bayes_policy.h"

namespace radsearch {
namespace {

// The registry's bayes policy for `o`, reset for `setup` on `area`; null (and the test
// fails) when either step fails.
std::unique_ptr<BayesPolicy> ResetBayes(const PolicyOptions& o, const Area& area,
                                        const SearchSetup& setup = {}) {
  absl::StatusOr<std::unique_ptr<Policy>> p = PolicyRegistry::Global().Create("bayes", o);
  if (!p.ok()) {
    ADD_FAILURE() << p.status();
    return nullptr;
  }
  std::unique_ptr<BayesPolicy> bayes(static_cast<BayesPolicy*>(p->release()));
  if (absl::Status s = bayes->Reset(area, setup); !s.ok()) {
    ADD_FAILURE() << s;
    return nullptr;
  }
  return bayes;
}

TEST(PolicyRegistryTest, BuiltinsAreRegisteredByName) {
  const PolicyRegistry& r = PolicyRegistry::Global();
  for (const char* name : {"gradient", "uniform1", "uniform2", "uniform3", "oracle"}) {
    absl::StatusOr<std::unique_ptr<Policy>> p = r.Create(name);
    ASSERT_TRUE(p.ok()) << name << ": " << p.status();
    EXPECT_EQ((*p)->name(), name);
  }
  bool oracle_is_evaluation_only = false;
  for (const PolicyInfo& i : r.List()) {
    if (i.name == "oracle") oracle_is_evaluation_only = i.evaluation_only;
    EXPECT_FALSE(i.description.empty());
  }
  EXPECT_TRUE(oracle_is_evaluation_only);
}

TEST(PolicyRegistryTest, UnknownNameListsTheKnownOnes) {
  absl::StatusOr<std::unique_ptr<Policy>> p = PolicyRegistry::Global().Create("astar");
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.status().code(), absl::StatusCode::kNotFound);
  EXPECT_NE(p.status().message().find("gradient"), std::string::npos);
}

TEST(PolicyRegistryTest, RejectsBadOptions) {
  PolicyOptions o;
  o.settings["q"] = -1.0;
  EXPECT_EQ(PolicyRegistry::Global().Create("gradient", o).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(PolicyRegistryTest, RefusesASettingThePolicyDoesNotTake) {
  PolicyOptions o;
  o.settings["distance-power"] = 2.0;
  const absl::Status s = PolicyRegistry::Global().Create("gradient", o).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("takes no setting 'distance-power'; its settings: q"),
            std::string::npos)
      << s;
  EXPECT_TRUE(PolicyRegistry::Global().Create("bayes", o).ok());
  o.settings = {{"revisit-penalty", 0.3}};
  EXPECT_NE(PolicyRegistry::Global().Create("uniform1", o).status().message().find("it takes none"),
            std::string::npos);
}

TEST(PolicyRegistryTest, FindDescribesKnownPoliciesOnly) {
  const PolicyRegistry& r = PolicyRegistry::Global();
  ASSERT_NE(r.Find("dqn"), nullptr);
  EXPECT_TRUE(r.Find("dqn")->uses_model);
  EXPECT_TRUE(r.Find("oracle")->evaluation_only);
  EXPECT_EQ(r.Find("teleport"), nullptr);
}

TEST(PolicyRegistryTest, ServedNamesLeaveOutTheEvaluationOnlyOnes) {
  const PolicyRegistry& r = PolicyRegistry::Global();
  EXPECT_EQ(r.ServedNames(), "bayes, dqn, gradient, uniform1, uniform2, uniform3");
  EXPECT_EQ(r.ServedNames(true), "dqn");
  EXPECT_EQ(r.ServedNames(false), "bayes, gradient, uniform1, uniform2, uniform3");
}

TEST(PolicyRegistryTest, OnlyPosteriorPoliciesSayTheyKeepOne) {
  const Area area = Area::Empty(10, 10);
  for (const char* name : {"bayes", "gradient", "uniform1"}) {
    absl::StatusOr<std::unique_ptr<Policy>> p = PolicyRegistry::Global().Create(name, {});
    ASSERT_TRUE(p.ok()) << p.status();
    ASSERT_TRUE((*p)->Reset(area, {}).ok());
    EXPECT_EQ((*p)->KeepsPosterior(), std::string(name) == "bayes") << name;
  }
}

TEST(PolicyRegistryTest, BayesTakesItsPosteriorsIntensityOptions) {
  const Area area = Area::Empty(10, 10);
  for (const std::optional<bool> narrow : {std::optional<bool>{}, std::optional<bool>{false}}) {
    PolicyOptions o;
    if (narrow) o.settings["levels-sum"] = 1.0;
    const std::unique_ptr<BayesPolicy> bayes = ResetBayes(o, area);
    ASSERT_NE(bayes, nullptr);
    EXPECT_EQ(bayes->posterior().options().narrow_peaks, narrow.value_or(true));
  }
  PolicyOptions o;
  o.settings["intensity-levels"] = 16;
  const std::unique_ptr<BayesPolicy> bayes = ResetBayes(o, area);
  ASSERT_NE(bayes, nullptr);
  EXPECT_EQ(bayes->posterior().options().intensity_levels, 16);
  o.settings["intensity-levels"] = 1;
  EXPECT_EQ(PolicyRegistry::Global().Create("bayes", o).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(PolicyRegistryTest, BayesTakesItsLookahead) {
  const Area area = Area::Empty(10, 10);
  PolicyOptions o;
  std::unique_ptr<BayesPolicy> bayes = ResetBayes(o, area);
  ASSERT_NE(bayes, nullptr);
  EXPECT_TRUE(bayes->options().lookahead);
  o.settings["no-lookahead"] = 1.0;
  bayes = ResetBayes(o, area);
  ASSERT_NE(bayes, nullptr);
  EXPECT_FALSE(bayes->options().lookahead);
}

TEST(PolicyRegistryTest, BayesTakesItsIntensityPrior) {
  const Area area = Area::Empty(10, 10);
  PolicyOptions o;
  std::unique_ptr<BayesPolicy> bayes = ResetBayes(o, area);
  ASSERT_NE(bayes, nullptr);
  EXPECT_EQ(bayes->posterior().options().intensity_prior_power, BayesPolicy::kIntensityPriorPower);
  o.settings["intensity-prior-power"] = 1.0;
  bayes = ResetBayes(o, area);
  ASSERT_NE(bayes, nullptr);
  EXPECT_EQ(bayes->posterior().options().intensity_prior_power, 1.0);
  o.settings["intensity-prior-power"] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(PolicyRegistry::Global().Create("bayes", o).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(PolicyRegistryTest, BayesTakesItsIntensityRange) {
  const Area area = Area::Empty(10, 10);
  PolicyOptions o;
  std::unique_ptr<BayesPolicy> bayes = ResetBayes(o, area);
  ASSERT_NE(bayes, nullptr);
  EXPECT_EQ(bayes->posterior().options().min_intensity_cps, 10.0);
  EXPECT_EQ(bayes->posterior().options().max_intensity_cps, 1e8);
  o.min_intensity_cps = 300.0;
  o.max_intensity_cps = 800.0;
  bayes = ResetBayes(o, area);
  ASSERT_NE(bayes, nullptr);
  EXPECT_EQ(bayes->posterior().options().min_intensity_cps, 300.0);
  EXPECT_EQ(bayes->posterior().options().max_intensity_cps, 800.0);
  // One end alone keeps the other's default.
  o.max_intensity_cps.reset();
  bayes = ResetBayes(o, area);
  ASSERT_NE(bayes, nullptr);
  EXPECT_EQ(bayes->posterior().options().max_intensity_cps, 1e8);
  const double inf = std::numeric_limits<double>::infinity();
  for (const auto& [lo, hi] : {std::pair{800.0, 300.0}, std::pair{500.0, 500.0},
                               std::pair{0.0, 300.0}, std::pair{-5.0, 300.0}, std::pair{300.0, inf},
                               std::pair{std::numeric_limits<double>::quiet_NaN(), 300.0}}) {
    o.min_intensity_cps = lo;
    o.max_intensity_cps = hi;
    const absl::Status s = PolicyRegistry::Global().Create("bayes", o).status();
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << lo << " to " << hi;
    EXPECT_NE(s.message().find("intensity range"), std::string::npos) << s.message();
  }
  // A policy that does not model the intensity refuses a range, and names those that do.
  o.min_intensity_cps = 300.0;
  o.max_intensity_cps = 800.0;
  int refused = 0;
  for (const PolicyInfo& info : PolicyRegistry::Global().List()) {
    if (info.takes_intensity_range) continue;
    const absl::Status s = PolicyRegistry::Global().Create(info.name, o).status();
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << info.name;
    EXPECT_NE(s.message().find("takes no intensity range; policies that do: bayes"),
              std::string::npos)
        << s.message();
    ++refused;
  }
  EXPECT_GE(refused, 5);  // dqn, gradient, oracle, uniform1-3.
}

TEST(PolicyRegistryTest, OnlyAPolicyThatLearnsTheBackgroundTakesAnUncertaintyAboutIt) {
  const PolicyRegistry& r = PolicyRegistry::Global();
  int refused = 0;
  for (const PolicyInfo& info : r.List()) {
    EXPECT_TRUE(r.CheckBackgroundUncertainty(info.name, 0.0).ok()) << info.name;
    const absl::Status s = r.CheckBackgroundUncertainty(info.name, 0.2);
    if (info.learns_background) {
      EXPECT_TRUE(s.ok()) << info.name << ": " << s;
      continue;
    }
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << info.name;
    EXPECT_NE(s.message().find("takes the background as known; policies that learn it: bayes, dqn"),
              std::string::npos)
        << s.message();
    ++refused;
  }
  EXPECT_GE(refused, 5);
}

TEST(PolicyRegistryTest, BayesTakesItsRuleWeights) {
  // A weak and a strong measurement in the middle of a corridor (background 25 cps): the
  // first leaves the weak-signal weight in force, the second the strong-signal one.
  const Area area = Area::Empty(9, 2);
  PolicyOptions o;
  o.settings["spread-weight"] = 0.4;
  o.settings["strong-spread-weight"] = 0.7;
  for (const auto& [counts, weight] : {std::pair{30.0, 0.4}, std::pair{845.0, 0.7}}) {
    const std::unique_ptr<BayesPolicy> bayes = ResetBayes(o, area, {{4, 0}, std::nullopt, 1});
    ASSERT_NE(bayes, nullptr);
    SearchState s(area);
    ASSERT_TRUE(s.Observe({{4, 0}, counts, 1.0}).ok());
    EXPECT_EQ(bayes->SpreadWeight(s), weight) << counts << " counts";
  }
}

TEST(PolicyRegistryTest, BayesTakesItsDistancePower) {
  // A strong measurement in the middle of a corridor: the source is about 1.1 m to the left
  // or to the right, 3 or 5 moves from the corridor's end.
  const Area area = Area::Empty(9, 2);
  SearchState s(area);
  ASSERT_TRUE(s.Observe({{4, 0}, 845, 1.0}).ok());
  double score[2];
  int k = 0;
  for (double p : {1.0, 3.0}) {
    PolicyOptions o;
    o.settings["distance-power"] = p;
    const std::unique_ptr<BayesPolicy> bayes = ResetBayes(o, area, {{4, 0}, std::nullopt, 1});
    ASSERT_NE(bayes, nullptr);
    score[k++] = bayes->DistanceScore(s, {0, 0});
  }
  EXPECT_GT(score[1], score[0] + 0.1);  // The cube mean weighs the far candidate more.
  // With the limit far above the net signal (about 820 cps) the power does not apply: the
  // plain mean again.
  PolicyOptions high;
  high.settings["distance-power"] = 3.0;
  high.settings["power-signal-ratio"] = 100.0;
  const std::unique_ptr<BayesPolicy> gated = ResetBayes(high, area, {{4, 0}, std::nullopt, 1});
  ASSERT_NE(gated, nullptr);
  EXPECT_DOUBLE_EQ(gated->DistanceScore(s, {0, 0}), score[0]);
  PolicyOptions bad;
  bad.settings["distance-power"] = 0.5;
  EXPECT_EQ(PolicyRegistry::Global().Create("bayes", bad).status().code(),
            absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace radsearch
