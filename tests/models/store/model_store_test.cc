#include "models/store/model_store.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include "tests/support/scratch_dir.h"

namespace radsearch {
namespace {

class ModelStoreTest : public ::testing::Test {
 protected:
  void SetUp() override { net_.Init(4); }
  testing::ScratchDir scratch_;
  nn::QNetwork net_ = *nn::QNetwork::Create(nn::NetworkSpec());
};

TEST(NowIso8601Test, IsUtcToTheSecond) {
  const std::string t = NowIso8601();
  EXPECT_TRUE(std::regex_match(
      t, std::regex(R"(20[0-9]{2}-[01][0-9]-[0-3][0-9]T[0-2][0-9]:[0-5][0-9]:[0-6][0-9]Z)")))
      << t;
}

TEST_F(ModelStoreTest, PublishesIncreasingVersionsAndLoadsThem) {
  ModelStore store(scratch_.str());
  absl::StatusOr<ModelVersion> v1 = store.Publish("dqn", net_, {{"note", "first"}});
  ASSERT_TRUE(v1.ok()) << v1.status();
  EXPECT_EQ(v1->version, 1);
  net_.params()[0] += 1.0f;
  absl::StatusOr<ModelVersion> v2 = store.Publish("dqn", net_, {{"note", "second"}});
  ASSERT_TRUE(v2.ok());
  EXPECT_EQ(v2->version, 2);
  EXPECT_EQ(v2->metadata["note"], "second");
  EXPECT_EQ(v2->metadata["architecture"], "12x12x3 c8r p c16r d16s d8s d4");
  absl::StatusOr<ModelVersion> latest = store.Find("dqn");
  ASSERT_TRUE(latest.ok());
  EXPECT_EQ(latest->version, 2);
  absl::StatusOr<nn::QNetwork> loaded = store.Load(*latest);
  ASSERT_TRUE(loaded.ok());
  EXPECT_EQ(loaded->params(), net_.params());
  EXPECT_EQ(store.Find("dqn", 1)->version, 1);
  EXPECT_EQ(store.Find("dqn", 3).status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(store.Find("other").status().code(), absl::StatusCode::kNotFound);
  // No temporary folder is left behind.
  for (const auto& e : std::filesystem::directory_iterator(scratch_.path() / "dqn")) {
    EXPECT_NE(e.path().filename().string()[0], '.');
  }
}

TEST_F(ModelStoreTest, CorruptVersionsAreSkippedAndReported) {
  ModelStore store(scratch_.str());
  ASSERT_TRUE(store.Publish("dqn", net_, {}).ok());
  ASSERT_TRUE(store.Publish("dqn", net_, {}).ok());
  {
    std::fstream f(scratch_.path() / "dqn" / "2" / ModelStore::kWeightsFile,
                   std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(200);
    f.put('\x7f');
  }
  std::filesystem::create_directories(scratch_.path() / "dqn" / "3");  // No metadata at all.
  std::vector<std::string> problems;
  const std::vector<ModelVersion> all = store.List(&problems);
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].version, 1);
  EXPECT_EQ(problems.size(), 2u);
  EXPECT_EQ(store.Find("dqn")->version, 1);
  // What was skipped is said relative to the store: the message may reach a client.
  const absl::Status missing = store.Find("dqn", 2).status();
  EXPECT_TRUE(absl::IsNotFound(missing));
  EXPECT_EQ(missing.message().find(scratch_.str()), std::string::npos) << missing;
  EXPECT_NE(missing.message().find("no valid model dqn version 2 in the model store; skipped: "
                                   "<store>/dqn/2/model.rsqn: checksum does not match"),
            std::string::npos)
      << missing;
  // Files past their size bound are refused before they are read.
  std::ofstream(scratch_.path() / "dqn" / "1" / ModelStore::kMetadataFile, std::ios::app)
      << std::string(ModelStore::kMaxMetadataBytes, ' ');
  EXPECT_NE(store.Find("dqn").status().message().find("bytes, more than the 16777216 it may be"),
            std::string::npos)
      << store.Find("dqn").status();
  EXPECT_FALSE(ModelStore::ValidName("../x"));
  EXPECT_FALSE(store.Publish("../x", net_, {}).ok());
}

TEST_F(ModelStoreTest, LeftoversOfUnfinishedPublishesAreRemovedOnceTheyAreOld) {
  ModelStore store(scratch_.str());
  ASSERT_TRUE(store.Publish("dqn", net_, {}).ok());
  const auto old = scratch_.path() / "dqn" / ".publishing-7-1";
  const auto fresh = scratch_.path() / "dqn" / ".publishing-8-2";  // Another process's.
  std::filesystem::create_directories(old);
  std::filesystem::create_directories(fresh);
  std::filesystem::last_write_time(
      old, std::filesystem::file_time_type::clock::now() - std::chrono::minutes(5));
  EXPECT_EQ(store.RemoveUnfinishedPublishes(), 1);
  EXPECT_FALSE(std::filesystem::exists(old));
  EXPECT_TRUE(std::filesystem::exists(fresh));
  EXPECT_EQ(store.RemoveUnfinishedPublishes(std::chrono::seconds(0)), 1);
  EXPECT_EQ(store.List().size(), 1u);
}

TEST_F(ModelStoreTest, ModelNamesArePlainWordsThatNoShellOrCommandLineMisreads) {
  for (const char* good : {"dqn-10x10", "trap2.v2", "a", "A_b-9"}) {
    EXPECT_TRUE(ModelStore::ValidName(good)) << good;
  }
  for (const char* bad : {"", ".", "..", ".jobs", "-rf", "--help", "a/b", "a b", "\xc3\xa9"}) {
    EXPECT_FALSE(ModelStore::ValidName(bad)) << bad;
  }
  EXPECT_FALSE(ModelStore::ValidName(std::string(65, 'a')));
  const absl::StatusOr<ModelVersion> v = ModelStore(scratch_.str()).Publish("-rf", net_, {});
  EXPECT_TRUE(absl::IsInvalidArgument(v.status()));
  EXPECT_NE(v.status().message().find(kModelNameRule), std::string::npos) << v.status();
}

}  // namespace
}  // namespace radsearch
