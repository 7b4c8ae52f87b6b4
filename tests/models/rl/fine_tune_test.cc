#include "models/rl/fine_tune.h"

#include <gtest/gtest.h>

#include <fstream>

#include "models/sim/scenarios.h"
#include "tests/support/test_store.h"

namespace radsearch::rl {
namespace {

class FineTuneTest : public ::testing::Test {
 protected:
  FineTuneOptions Options() {
    FineTuneOptions o;
    o.store_dir = testing::ShippedStoreCopy(dir_.str() + "/store", kPaperModelName);
    o.base_model = kPaperModelName;
    o.layouts = {OneWallArea()};
    o.episodes = 40;
    o.work_dir = dir_.str() + "/work";
    o.job_id = "job-test";
    o.recipe = testing::TinyRecipe();
    o.threads = 1;
    o.eval_searches = 5;
    return o;
  }
  testing::ScratchDir dir_;
};

TEST_F(FineTuneTest, PublishesATaggedVersionWithItsEvaluation) {
  const FineTuneOptions o = Options();
  absl::StatusOr<FineTuneResult> r = FineTune(o);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->published.name, kPaperModelName);
  EXPECT_EQ(r->published.version, 2);
  const nlohmann::json& m = r->published.metadata;
  EXPECT_EQ(m["base"]["name"], kPaperModelName);
  EXPECT_EQ(m["base"]["version"], 1);
  EXPECT_EQ(m["layout_hashes"][0], OneWallArea().Hash());
  EXPECT_EQ(m["job_id"], "job-test");
  EXPECT_EQ(m["training"]["episodes"], 40);
  ASSERT_EQ(m["evaluation"].size(), 2u);  // The submitted layout, then the empty area.
  EXPECT_TRUE(m["evaluation"][0].contains("bayes"));
  EXPECT_EQ(m["evaluation"][0]["hash"], OneWallArea().Hash());
  EXPECT_TRUE(m["evaluation"][0].contains("base"));
  EXPECT_TRUE(m["evaluation"][0].contains("tuned"));
  // It loads back from the store, and the job that made it can be found.
  const ModelStore store(o.store_dir);
  EXPECT_TRUE(store.Load(r->published).ok());
  std::optional<ModelVersion> by_job = FindPublishedByJob(store, "job-test");
  ASSERT_TRUE(by_job.has_value());
  EXPECT_EQ(by_job->version, 2);
  EXPECT_FALSE(FindPublishedByJob(store, "job-other").has_value());
}

TEST_F(FineTuneTest, PublishesUnderAnotherName) {
  FineTuneOptions o = Options();
  o.output_model = "dqn-one-wall";
  absl::StatusOr<FineTuneResult> r = FineTune(o);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->published.name, "dqn-one-wall");
  EXPECT_EQ(r->published.version, 1);
}

TEST_F(FineTuneTest, StopsWhenAskedAndLeavesNothingPublished) {
  FineTuneOptions o = Options();
  o.should_stop = [] { return true; };
  absl::StatusOr<FineTuneResult> r = FineTune(o);
  EXPECT_TRUE(absl::IsCancelled(r.status())) << r.status();
  EXPECT_EQ(ModelStore(o.store_dir).List().size(), 1u);
}

TEST_F(FineTuneTest, RefusesBadRequests) {
  FineTuneOptions o = Options();
  o.layouts.clear();
  EXPECT_TRUE(absl::IsInvalidArgument(ValidateFineTune(o)));
  o = Options();
  o.layouts = {Area::Empty(12, 10)};
  const absl::Status big = ValidateFineTune(o);
  EXPECT_TRUE(absl::IsInvalidArgument(big));
  EXPECT_NE(big.message().find("at most 10 x 10"), std::string::npos) << big;
  o = Options();
  o.base_model = "no-such-model";
  EXPECT_TRUE(absl::IsNotFound(ValidateFineTune(o)));
  o = Options();
  o.base_version = 9;
  EXPECT_TRUE(absl::IsNotFound(ValidateFineTune(o)));
  o = Options();
  o.episodes = 0;
  EXPECT_TRUE(absl::IsInvalidArgument(ValidateFineTune(o)));
  o = Options();
  o.output_model = "../evil";
  EXPECT_TRUE(absl::IsInvalidArgument(ValidateFineTune(o)));
  EXPECT_TRUE(ValidateFineTune(Options()).ok());
}

// A store with an untrained detector-window model, "nav" version 1, and a fine-tune of it
// small enough for a test.
class WindowFineTuneTest : public ::testing::Test {
 protected:
  FineTuneOptions Options() {
    FineTuneOptions o;
    o.store_dir = dir_.str() + "/store";
    if (ModelStore(o.store_dir).List().empty()) {
      nn::NetworkSpec spec = ImitationConfig().network;
      spec.move_features = 0;  // Untrained and without the path term: it wanders.
      nn::QNetwork net = *nn::QNetwork::Create(spec);
      net.Init(2);
      EXPECT_TRUE(ModelStore(o.store_dir).Publish("nav", net, nlohmann::json::object()).ok());
    }
    o.base_model = "nav";
    o.layouts = {
        *Area::FromLayoutText("........\n"
                              "..####..\n"
                              "........\n"
                              "........\n"
                              "...#....\n"
                              "...#....\n")};
    o.episodes = 96;  // 6 rounds of 16 searches.
    o.work_dir = dir_.str() + "/work";
    o.job_id = "job-window";
    o.window_recipe.scenarios.sizes = {8};
    o.window_recipe.validation_searches = 8;
    o.threads = 2;
    o.eval_searches = 40;
    return o;
  }
  testing::ScratchDir dir_;
};

TEST_F(WindowFineTuneTest, AcceptsLayoutsUpTo64x64) {
  FineTuneOptions o = Options();
  o.layouts = {Area::Empty(64, 64), Area::Empty(2, 2)};
  EXPECT_TRUE(ValidateFineTune(o).ok()) << ValidateFineTune(o);
  // No area has 65 nodes a side: the layout itself is refused, naming the bound.
  const absl::StatusOr<Area> too_big = Area::FromWalls(65, 65, {});
  ASSERT_FALSE(too_big.ok());
  EXPECT_NE(too_big.status().message().find("64"), std::string::npos) << too_big.status();
}

TEST_F(WindowFineTuneTest, AShortFineTuneImprovesTheModelOnItsLayoutAndComparesWithBayes) {
  const FineTuneOptions o = Options();
  absl::StatusOr<FineTuneResult> r = FineTune(o);
  ASSERT_TRUE(r.ok()) << r.status();
  const nlohmann::json& m = r->published.metadata;
  EXPECT_EQ(m["training"]["method"], "imitation of bayes (DAgger)");
  EXPECT_EQ(m["training"]["episodes"], 96);
  const nlohmann::json& row = m["evaluation"][0];
  EXPECT_EQ(row["hash"], o.layouts[0].Hash());
  ASSERT_TRUE(row.contains("base") && row.contains("tuned") && row.contains("bayes")) << row;
  // The untrained base wanders; the tuned model learned to search this layout.
  EXPECT_LT(row["tuned"]["mean_steps"].get<double>(), 0.8 * row["base"]["mean_steps"].get<double>())
      << row;
  const absl::StatusOr<nn::QNetwork> tuned = ModelStore(o.store_dir).Load(r->published);
  ASSERT_TRUE(tuned.ok()) << tuned.status();
  EXPECT_EQ(tuned->spec().view, nn::InputView::kDetectorWindow);
}

TEST(FineTuneRecipeTest, ReadsARecipeFileWithoutLayouts) {
  testing::ScratchDir dir;
  const std::string path = dir.str() + "/recipe.json";
  nlohmann::json j = FineTuneRecipe().ToJson();
  j.erase("layouts");
  std::ofstream(path) << j.dump();
  absl::StatusOr<TrainConfig> r = FineTuneRecipeFromFile(path);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_TRUE(r->layouts.empty());
  EXPECT_EQ(r->ToJson(), FineTuneRecipe().ToJson());
  j["layouts"] = {OneWallArea().ToLayoutText()};
  std::ofstream(path) << j.dump();
  EXPECT_TRUE(absl::IsInvalidArgument(FineTuneRecipeFromFile(path).status()));
  std::ofstream(path) << "{\"gamma\": 7}";
  EXPECT_TRUE(absl::IsInvalidArgument(FineTuneRecipeFromFile(path).status()));
  EXPECT_FALSE(FineTuneRecipeFromFile(dir.str() + "/missing.json").ok());
}

TEST(FineTuneRecipeTest, MatchesTheCommittedTrap2Config) {
  absl::StatusOr<TrainConfig> file = TrainConfig::FromFile(
      std::string(RADSEARCH_SOURCE_DIR) + "/models/rl/configs/finetune-trap2.json");
  ASSERT_TRUE(file.ok()) << file.status();
  TrainConfig recipe = FineTuneRecipe();
  recipe.layouts = file->layouts;
  EXPECT_EQ(recipe.ToJson(), file->ToJson());
}

}  // namespace
}  // namespace radsearch::rl
