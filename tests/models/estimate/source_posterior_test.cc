#include "models/estimate/source_posterior.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "models/sim/radiation_field.h"
#include "models/sim/random.h"
#include "models/sim/scenarios.h"

namespace radsearch {
namespace {

// One seeded 1 s measurement of the source at every free node.
void MeasureEveryFreeNode(SourcePosterior* post, Point source, double intensity_cps,
                          std::uint64_t seed) {
  const Area& area = post->area();
  const RadiationField field(area, source, intensity_cps, 25.0);
  Rng rng(seed);
  for (Cell c : area.FreeCells()) {
    post->Observe(
        {c, static_cast<double>(std::poisson_distribution<int>(field.Rate(c))(rng)), 1.0});
  }
}

TEST(SourcePosteriorTest, ConcentratesOnAKnownSource) {
  const Area area = Area::Empty(10, 10);
  SourcePosterior post(area, {});
  MeasureEveryFreeNode(&post, {6.3, 2.2}, 1000.0, 4);
  EXPECT_GT(post.NodeMass()[area.Index({6, 2})], 0.95);
  const SourceEstimate e = post.Estimate();
  EXPECT_TRUE(e.has_signal);
  EXPECT_NEAR(e.position.x, 6.3, 0.15);
  EXPECT_NEAR(e.position.y, 2.2, 0.15);
  EXPECT_NEAR(e.intensity_cps / 1000.0, 1.0, 0.25);
}

// Mean position error over seeded sources whose intensity lies `offset` levels above a
// level of the grid (about 1,000 to 2,000 cps), from noise-free counts on an L-shaped
// approach: up the column two nodes left of the source's node, then one node right.
double MeanErrorBetweenLevels(double offset, bool narrow_peaks) {
  const Area area = Area::Empty(10, 10);
  SourcePosteriorOptions o;
  o.narrow_peaks = narrow_peaks;
  const double step =
      std::log(o.max_intensity_cps / o.min_intensity_cps) / (o.intensity_levels - 1);
  Rng rng(7);
  double error = 0.0;
  int n = 0;
  for (int t = 0; t < 60; ++t) {
    const int k = 11 + t % 3;
    const double intensity = o.min_intensity_cps * std::exp(step * (k + offset));
    const Point s{2.2 + 5.6 * UniformReal(rng, 0, 1), 3.2 + 5.6 * UniformReal(rng, 0, 1)};
    const Cell node = NearestNode(s);
    if (std::fabs(s.x - node.x) > 0.35 || std::fabs(s.y - node.y) > 0.35) continue;
    SourcePosterior post(area, o);
    auto measure = [&](Cell c) {
      post.Observe({c, 25.0 + intensity * InverseSquareGain(area, c, s), 1.0});
    };
    for (int y = node.y - 3; y <= node.y; ++y) measure({node.x - 2, y});
    measure({node.x - 1, node.y});
    const SourceEstimate e = post.Estimate();
    error += std::hypot(e.position.x - s.x, e.position.y - s.y);
    ++n;
  }
  return error / n;
}

TEST(SourcePosteriorTest, AnIntensityBetweenTwoLevelsDoesNotBendThePosition) {
  // Thousands of counts pin the intensity far more finely than the grid's step: summed
  // over the levels, a source between two of them is placed where a level fits, not where
  // it is; integrated in closed form, as well as one on a level.
  const double on_level = MeanErrorBetweenLevels(0.0, true);
  const double between = MeanErrorBetweenLevels(0.5, true);
  const double on_level_summed = MeanErrorBetweenLevels(0.0, false);
  const double between_summed = MeanErrorBetweenLevels(0.5, false);
  std::printf(
      "mean position error: %.3f m on a level, %.3f m between two (summed: %.3f m, "
      "%.3f m)\n",
      on_level, between, on_level_summed, between_summed);
  EXPECT_LT(on_level, 0.06);
  EXPECT_LT(between, 0.06);
  EXPECT_GT(between_summed, 2.0 * between);
}

TEST(SourcePosteriorTest, NarrowPeaksAgreeWithAFineSum) {
  // With 2,000 levels (a step of 0.5 % in I, a few times finer than the peak) the sum over
  // levels is itself an accurate integral: the closed form on the default grid must give
  // the same posterior.
  const Area area = Area::Empty(6, 6);
  SourcePosteriorOptions fine;
  fine.intensity_levels = 2000;
  fine.narrow_peaks = false;
  SourcePosterior a(area, {});
  SourcePosterior b(area, fine);
  const Point source{2.3, 3.4};
  const RadiationField field(area, source, 1700.0, 25.0);
  Rng rng(3);
  for (const Cell c : {Cell{0, 0}, Cell{0, 1}, Cell{0, 2}, Cell{1, 2}, Cell{2, 2}, Cell{1, 3}}) {
    const double counts = std::poisson_distribution<int>(field.Rate(c))(rng);
    a.Observe({c, counts, 1.0});
    b.Observe({c, counts, 1.0});
  }
  const SourceEstimate ea = a.Estimate();
  const SourceEstimate eb = b.Estimate();
  std::printf(
      "closed form: (%.4f, %.4f) +- (%.4f, %.4f) m, %.1f +- %.1f cps; 2,000 levels: "
      "(%.4f, %.4f) +- (%.4f, %.4f) m, %.1f +- %.1f cps\n",
      ea.position.x, ea.position.y, ea.sigma_x, ea.sigma_y, ea.intensity_cps, ea.sigma_intensity,
      eb.position.x, eb.position.y, eb.sigma_x, eb.sigma_y, eb.intensity_cps, eb.sigma_intensity);
  EXPECT_NEAR(ea.position.x, eb.position.x, 0.1 * eb.sigma_x);
  EXPECT_NEAR(ea.position.y, eb.position.y, 0.1 * eb.sigma_y);
  EXPECT_NEAR(ea.sigma_x / eb.sigma_x, 1.0, 0.1);
  EXPECT_NEAR(ea.sigma_y / eb.sigma_y, 1.0, 0.1);
  EXPECT_NEAR(ea.intensity_cps, eb.intensity_cps, 0.1 * eb.sigma_intensity);
  EXPECT_NEAR(ea.sigma_intensity / eb.sigma_intensity, 1.0, 0.1);
}

TEST(SourcePosteriorTest, MassWithinADiscOfTheSource) {
  // A source at the corner of four nodes, 0.71 m from each: the posterior settles on one
  // grid position next to the corner, inside one node's square, yet the disc of 0.75 m
  // about three of the four nodes holds it (the fourth is 0.78 m from a grid position
  // 0.05 m inside the others' squares).
  const Area area = Area::Empty(10, 10);
  SourcePosterior post(area, {});
  EXPECT_NEAR(post.MassWithin({4.5, 4.5}, 100.0), 1.0, 1e-6);
  MeasureEveryFreeNode(&post, {3.5, 5.5}, 1000.0, 6);
  int in_reach = 0;
  int node_rule = 0;  // Nodes holding 95 % of the mass themselves.
  for (const Cell c : {Cell{3, 5}, Cell{4, 5}, Cell{3, 6}, Cell{4, 6}}) {
    if (post.MassWithin(CenterOf(c), 0.75) > 0.95) ++in_reach;
    if (post.NodeMass()[area.Index(c)] > 0.95) ++node_rule;
  }
  EXPECT_GE(in_reach, 3);
  EXPECT_LE(node_rule, 1);
  EXPECT_LT(post.MassWithin({2, 5}, 0.75), 0.01);
  EXPECT_NEAR(post.MassWithin({0, 0}, 100.0), 1.0, 1e-6);
}

TEST(SourcePosteriorTest, OccludedMeasurementsSayNothingAboutPositionsBehindTheWall) {
  // From (0, 0), every position right of the one-wall area's wall near the bottom is
  // hidden: however many counts are seen, their posterior ratios stay as they were.
  const Area area = OneWallArea();
  SourcePosterior post(area, {});
  const std::vector<double> before = post.NodeMass();
  post.Observe({{0, 0}, 60, 1.0});
  post.Observe({{0, 1}, 45, 1.0});
  const std::vector<double> after = post.NodeMass();
  const int a = area.Index({8, 1});
  const int b = area.Index({7, 2});
  EXPECT_NEAR(after[a] / after[b], before[a] / before[b], 1e-4);
  // While visible positions do change relative to hidden ones.
  const int c = area.Index({1, 1});
  EXPECT_GT(std::abs(after[c] / after[a] - before[c] / before[a]), 0.1);
}

// A survey team's background figure 28 % low: the counts left of one-wall's wall, where the
// source (behind it) adds nothing, all exceed it. Told b exactly, the posterior can only put
// the excess down to a source in view, and rules out the ground behind the wall; with the
// background uncertain it learns b from the counts and keeps that ground.
TEST(SourcePosteriorTest, AnUncertainBackgroundIsLearnedFromTheCounts) {
  const Area area = OneWallArea();
  const RadiationField field(area, {8.3, 2.2}, 1000.0, 25.0);
  std::vector<Measurement> walk;
  Rng rng(5);
  for (int y = 0; y <= 4; ++y) {
    for (int x = 0; x <= 4; ++x) {
      ASSERT_EQ(field.Rate({x, y}), 25.0);  // Hidden by the wall.
      walk.push_back({{x, y}, static_cast<double>(std::poisson_distribution<int>(25.0)(rng)), 1.0});
    }
  }
  auto mass_behind_the_wall = [&](double told_background, double uncertainty,
                                  double* background_mean) {
    SourcePosteriorOptions o;
    o.background_cps = told_background;
    o.background_uncertainty = uncertainty;
    SourcePosterior post(area, o);
    for (const Measurement& m : walk) post.Observe(m);
    if (background_mean != nullptr) *background_mean = post.BackgroundMean();
    double mass = 0.0;
    for (Cell c : area.FreeCells()) {
      if (c.x > 5 && c.y <= 5) mass += post.NodeMass()[area.Index(c)];
    }
    return mass;
  };
  double mean = 0.0;
  const double truth = mass_behind_the_wall(25.0, 0.0, &mean);
  EXPECT_EQ(mean, 25.0);
  EXPECT_GT(truth, 0.5);
  EXPECT_LT(mass_behind_the_wall(18.0, 0.0, nullptr), 0.01);
  const double learned = mass_behind_the_wall(18.0, 0.3, &mean);
  std::printf("behind the wall: %.3f told 25 cps, %.3f told 18 +- 30 %% (b %.2f)\n", truth, learned,
              mean);
  EXPECT_GT(learned, 0.8 * truth);
  EXPECT_NEAR(mean, 25.0, 2.5);
  // Told the true figure, an uncertain background costs little.
  EXPECT_GT(mass_behind_the_wall(25.0, 0.3, &mean), 0.8 * truth);
  EXPECT_NEAR(mean, 25.0, 2.5);

  // Where thousands of counts pin the source (the closed form of the intensity holds its
  // mass), b is still learned there.
  SourcePosteriorOptions o;
  o.background_uncertainty = 0.2;
  SourcePosterior strong(Area::Empty(10, 10), o);
  MeasureEveryFreeNode(&strong, {6.3, 2.2}, 20000.0, 4);
  EXPECT_GT(strong.NodeMass()[strong.area().Index({6, 2})], 0.95);
  EXPECT_NEAR(strong.BackgroundMean(), 25.0, 5.0);
  EXPECT_NEAR(strong.NodeBackgroundMean()[strong.area().Index({6, 2})], 25.0, 5.0);
}

// Counts from a single spot tell the source's distance only as far as they tell its
// intensity: 45 counts over a 25 cps background at (0, 0) fit 500 cps at 5 m as well as
// 2,000 cps at 10 m. Known to lie between 450 and 550 cps, the source's node lies 3.5 to
// 6.5 m away (0.99 of the mass; 0.28 with the default range).
TEST(SourcePosteriorTest, AKnownIntensityRangePinsTheDistance) {
  const Area area = Area::Empty(10, 10);
  auto mass_at_the_distance = [&](const SourcePosteriorOptions& o) {
    SourcePosterior post(area, o);
    for (int i = 0; i < 4; ++i) post.Observe({{0, 0}, 45, 1.0});
    double within = 0.0;
    for (Cell c : area.FreeCells()) {
      const double d = std::hypot(c.x, c.y);
      if (d >= 3.5 && d <= 6.5) within += post.NodeMass()[area.Index(c)];
    }
    return within;
  };
  SourcePosteriorOptions known;
  known.min_intensity_cps = 450.0;
  known.max_intensity_cps = 550.0;
  EXPECT_GT(mass_at_the_distance(known), 0.9);
  EXPECT_LT(mass_at_the_distance({}), 0.5);
}

TEST(SourcePosteriorTest, KnowsTheIntensityGivenEachNode) {
  const Area area = Area::Empty(10, 10);
  SourcePosterior post(area, {});
  MeasureEveryFreeNode(&post, {6.0, 2.0}, 1000.0, 7);
  const int j = area.Index({6, 2});
  EXPECT_NEAR(post.NodeIntensityMean()[j], 1000.0, 250.0);
  EXPECT_LT(std::sqrt(post.NodeIntensityVariance()[j]), 0.3 * post.NodeIntensityMean()[j]);
}

TEST(SourcePosteriorTest, HiddenNodesKeepThePriorIntensity) {
  const Area area = OneWallArea();
  SourcePosterior post(area, {});
  // The prior: the mean of the log-spaced grid, the same for every free node.
  const double prior_mean = post.NodeIntensityMean()[area.Index({1, 1})];
  const double prior_var = post.NodeIntensityVariance()[area.Index({1, 1})];
  EXPECT_GT(prior_mean, 1000.0);
  EXPECT_DOUBLE_EQ(post.NodeIntensityMean()[area.Index({8, 1})], prior_mean);
  EXPECT_EQ(post.NodeIntensityMean()[area.Index({5, 0})], 0.0);  // A wall holds no source.
  // Background-only counts at (0, 0) rule out strong sources in sight, not behind the wall.
  for (int i = 0; i < 5; ++i) post.Observe({{0, 0}, 25, 1.0});
  EXPECT_LT(post.NodeIntensityMean()[area.Index({1, 1})], 0.1 * prior_mean);
  EXPECT_NEAR(post.NodeIntensityMean()[area.Index({8, 1})], prior_mean, 1e-3 * prior_mean);
  EXPECT_NEAR(post.NodeIntensityVariance()[area.Index({8, 1})], prior_var, 1e-3 * prior_var);
}

// The largest relative error of a node's mass against a direct double-precision sum over
// the levels of prior(I) prod_m Poisson(y_m; t (b + I g_m)), prior(I) = I^prior_power. One
// position per node on a 64 x 64 area, so that the far weak hypotheses (I g / b down to
// 1e-4) count too.
double WorstNodeMassError(double prior_power) {
  const Area area = Area::Empty(64, 64);
  SourcePosteriorOptions o;
  o.spacing = 1.0;
  o.intensity_levels = 6;
  o.narrow_peaks = false;
  o.intensity_prior_power = prior_power;
  SourcePosterior post(area, o);
  const std::vector<Measurement> ms = {
      {{0, 0}, 31, 1.0}, {{1, 0}, 27, 1.0}, {{63, 63}, 19, 1.0}, {{20, 40}, 140, 2.0}};
  for (const Measurement& m : ms) post.Observe(m);
  std::vector<double> log_exact(static_cast<size_t>(area.num_nodes()));
  const double lo = std::log(o.min_intensity_cps);
  const double hi = std::log(o.max_intensity_cps);
  for (int j = 0; j < area.num_nodes(); ++j) {
    const Cell c = area.CellAt(j);
    std::vector<double> per_level;
    for (int k = 0; k < o.intensity_levels; ++k) {
      const double log_intensity = lo + (hi - lo) * k / (o.intensity_levels - 1);
      const double intensity = std::exp(log_intensity);
      double l = prior_power * log_intensity;
      for (const Measurement& m : ms) {
        const double mu = m.dwell_seconds *
                          (o.background_cps +
                           intensity * InverseSquareGain(area, m.position, {1.0 * c.x, 1.0 * c.y}));
        l += m.counts * std::log(mu) - mu;
      }
      per_level.push_back(l);
    }
    const double top = *std::max_element(per_level.begin(), per_level.end());
    double sum = 0.0;
    for (double l : per_level) sum += std::exp(l - top);
    log_exact[static_cast<size_t>(j)] = top + std::log(sum);
  }
  const double best = *std::max_element(log_exact.begin(), log_exact.end());
  double total = 0.0;
  for (double l : log_exact) total += std::exp(l - best);
  const std::vector<double>& mass = post.NodeMass();
  double worst = 0.0;
  for (size_t j = 0; j < log_exact.size(); ++j) {
    const double exact = std::exp(log_exact[j] - best) / total;
    worst = std::max(worst, std::abs(mass[j] - exact) / exact);
  }
  return worst;
}

TEST(SourcePosteriorTest, NodeMassesFollowTheExactPoissonLikelihood) {
  EXPECT_LT(WorstNodeMassError(0.0), 1e-3);  // Uniform over the levels.
  EXPECT_LT(WorstNodeMassError(1.0), 1e-3);  // Uniform in I.
}

TEST(SourcePosteriorTest, TheIntensityPriorWeighsTheLevels) {
  // Before any measurement every free node holds the prior's intensity mean:
  // sum_k I_k^(1 + a) / sum_k I_k^a over the log-spaced levels I_k.
  const Area area = Area::Empty(4, 4);
  for (const double a : {0.0, 0.5, 1.0}) {
    SourcePosteriorOptions o;
    o.intensity_prior_power = a;
    const SourcePosterior post(area, o);
    double weighted = 0.0;
    double total = 0.0;
    for (int k = 0; k < o.intensity_levels; ++k) {
      const double intensity =
          o.min_intensity_cps * std::pow(o.max_intensity_cps / o.min_intensity_cps,
                                         static_cast<double>(k) / (o.intensity_levels - 1));
      weighted += std::pow(intensity, 1.0 + a);
      total += std::pow(intensity, a);
    }
    EXPECT_NEAR(post.NodeIntensityMean()[area.Index({2, 1})], weighted / total,
                1e-4 * weighted / total)
        << "prior power " << a;
    EXPECT_NEAR(post.NodeMass()[area.Index({2, 1})], 1.0 / 16, 1e-6);
  }
}

TEST(SourcePosteriorTest, AboveTheKneeThePriorFalls) {
  // Levels 10 to 1e8 cps, the prior proportional to I^0.5 up to 1e5 cps and to I^-2 above:
  // the prior's intensity mean is that sum's, and most of its mass stays below the knee.
  const Area area = Area::Empty(4, 4);
  SourcePosteriorOptions o;
  o.max_intensity_cps = 1e8;
  o.intensity_levels = 32;
  o.intensity_prior_power = 0.5;
  o.intensity_prior_knee_cps = 1e5;
  o.intensity_prior_tail_power = 2.0;
  const SourcePosterior post(area, o);
  double weighted = 0.0;
  double total = 0.0;
  double above = 0.0;
  for (int k = 0; k < o.intensity_levels; ++k) {
    const double intensity = 10.0 * std::pow(1e7, static_cast<double>(k) / 31);
    const double w =
        intensity <= 1e5 ? std::pow(intensity / 1e5, 0.5) : std::pow(1e5 / intensity, 2.0);
    weighted += w * intensity;
    total += w;
    if (intensity > 1e5) above += w;
  }
  EXPECT_NEAR(post.NodeIntensityMean()[area.Index({2, 1})], weighted / total,
              1e-4 * weighted / total);
  EXPECT_LT(above / total, 0.3);  // About a quarter.
}

}  // namespace
}  // namespace radsearch
