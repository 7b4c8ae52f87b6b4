#include "server/planner/model_registry.h"

#include <gtest/gtest.h>

#include <fstream>

#include "absl/strings/str_format.h"
#include "models/nn/binary_io.h"
#include "models/nn/model_file.h"
#include "models/sim/scenarios.h"
#include "tests/support/captured_log.h"
#include "tests/support/test_store.h"

namespace radsearch::planner {
namespace {

class ModelRegistryTest : public ::testing::Test {
 protected:
  void SetUp() override {
    store_dir_ = testing::ShippedStoreCopy(dir_.str() + "/store");
    net_ = *LoadDefaultModel();
  }
  std::unique_ptr<ModelRegistry> Make() {
    ModelRegistry::Options o;
    o.store_dir = store_dir_;
    o.poll_seconds = 0;
    absl::StatusOr<std::unique_ptr<ModelRegistry>> r = ModelRegistry::Create(o);
    EXPECT_TRUE(r.ok()) << r.status();
    return *std::move(r);
  }
  // `publisher_role`: the role recorded in "published_by"; empty: none recorded.
  ModelVersion Publish(const std::string& name, const std::vector<Area>& tagged,
                       const std::string& publisher_role = "") {
    nlohmann::json hashes = nlohmann::json::array();
    for (const Area& a : tagged) hashes.push_back(a.Hash());
    nlohmann::json metadata = {{"layout_hashes", hashes}};
    if (!publisher_role.empty()) {
      metadata["published_by"] = {{"name", "someone"}, {"role", publisher_role}};
    }
    absl::StatusOr<ModelVersion> v = ModelStore(store_dir_).Publish(name, net_, metadata);
    EXPECT_TRUE(v.ok()) << v.status();
    return *v;
  }
  testing::ScratchDir dir_;
  std::string store_dir_;
  nn::QNetwork net_ = *nn::QNetwork::Create(nn::NetworkSpec());
};

TEST_F(ModelRegistryTest, LoadsTheShippedModelAsDefault) {
  auto r = Make();
  ASSERT_EQ(r->List().size(), 1u);
  absl::StatusOr<std::shared_ptr<const LoadedModel>> m = r->Resolve("", 0, Area::Empty(10, 10));
  ASSERT_TRUE(m.ok());
  EXPECT_EQ((*m)->version.name, kDefaultModelName);
  EXPECT_EQ((*m)->version.version, 1);
  EXPECT_EQ(*r->Default(), *m);
}

TEST_F(ModelRegistryTest, NotFoundNamesWhatIsMissing) {
  auto r = Make();
  absl::StatusOr<std::shared_ptr<const LoadedModel>> m = r->Resolve("nope", 0, OneWallArea());
  EXPECT_TRUE(absl::IsNotFound(m.status()));
  m = r->Get(kDefaultModelName, 7);
  EXPECT_TRUE(absl::IsNotFound(m.status()));
  EXPECT_NE(m.status().message().find("loaded: 1"), std::string::npos) << m.status();
}

TEST_F(ModelRegistryTest, TaggedVersionsServeTheirLayoutsOnly) {
  auto r = Make();
  Publish(kDefaultModelName, {OneWallArea()});  // Version 2, tuned on one-wall.
  EXPECT_EQ(r->Refresh(), 1);
  // One-wall gets the tuned version; the empty area keeps the general version 1.
  EXPECT_EQ((*r->Resolve("", 0, OneWallArea()))->version.version, 2);
  EXPECT_EQ((*r->Resolve("", 0, Area::Empty(10, 10)))->version.version, 1);
  EXPECT_EQ((*r->Default())->version.version, 1);
  // Named versions are served as asked.
  EXPECT_EQ((*r->Resolve(kDefaultModelName, 2, Area::Empty(10, 10)))->version.version, 2);
  // A tagged model under another name is found by the layout when no model is named.
  Publish("dqn-trap2", {Area::Empty(9, 9)});
  r->Refresh();
  EXPECT_EQ((*r->Resolve("", 0, Area::Empty(9, 9)))->version.name, "dqn-trap2");
  EXPECT_EQ((*r->Resolve(kDefaultModelName, 0, Area::Empty(9, 9)))->version.version, 1);
  // A newer general version becomes the default.
  Publish(kDefaultModelName, {});
  r->Refresh();
  EXPECT_EQ((*r->Default())->version.version, 3);
  EXPECT_EQ((*r->Resolve("", 0, OneWallArea()))->version.version, 2);
}

TEST_F(ModelRegistryTest, OnlyAnOperatorsOrAdminsVersionIsChosenByItsLayout) {
  auto r = Make();
  Publish("mallory", {Area::Empty(10, 10)}, "detector");
  Publish("mallory", {Area::Empty(10, 10)}, "nonsense");
  r->Refresh();
  // Sessions that name no model keep the shipped one...
  EXPECT_EQ((*r->Resolve("", 0, Area::Empty(10, 10)))->version.name, kDefaultModelName);
  // ... and one that names it gets its newest version all the same, as a named model.
  EXPECT_EQ((*r->Resolve("mallory", 0, Area::Empty(10, 10)))->version.version, 2);
  Publish("ops-tuned", {Area::Empty(10, 10)}, "operator");
  r->Refresh();
  EXPECT_EQ((*r->Resolve("", 0, Area::Empty(10, 10)))->version.name, "ops-tuned");
}

TEST_F(ModelRegistryTest, CorruptVersionsAreSkippedAndNeverServed) {
  auto r = Make();
  const ModelVersion v = Publish(kDefaultModelName, {});
  {
    std::fstream f(v.dir + "/" + ModelStore::kWeightsFile,
                   std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(200);
    f.put('\x5a');
  }
  EXPECT_EQ(r->Refresh(), 0);
  EXPECT_EQ(r->List().size(), 1u);
  EXPECT_EQ((*r->Resolve("", 0, Area::Empty(10, 10)))->version.version, 1);
  EXPECT_TRUE(absl::IsNotFound(r->Get(kDefaultModelName, 2).status()));
}

// Replaces a published version's weights with `bytes`, checksummed in its metadata as
// Publish would: a file crafted by someone with write access to the store.
void Craft(const ModelVersion& v, const std::string& bytes) {
  std::ofstream(v.dir + "/" + ModelStore::kWeightsFile, std::ios::binary | std::ios::trunc)
      << bytes;
  nlohmann::json m = v.metadata;
  m["weights_fnv1a64"] = absl::StrFormat("%016x", nn::Checksum64(bytes));
  std::ofstream(v.dir + "/" + ModelStore::kMetadataFile, std::ios::trunc) << m.dump();
}

TEST_F(ModelRegistryTest, ACraftedModelFileIsSkippedAndLoggedNeverFatal) {
  // The header of a network of about 70 billion parameters (more than an int counts), with
  // valid checksums; and a header whose parameters the file does not hold.
  nn::NetworkSpec huge;
  huge.input_channels = 64;
  huge.input_height = huge.input_width = 130;
  huge.convs.assign(64, {1024, nn::Activation::kRelu, false});
  huge.dense = {{4096, nn::Activation::kRelu}};
  const std::string full = nn::SerializeModel(net_);
  nn::ByteWriter w;
  nn::WriteModelHeader(huge, &w);
  w.U64(huge.ParamCount());
  w.U64(nn::Checksum64(w.data()));
  Craft(Publish(kDefaultModelName, {}), w.data());
  Craft(Publish(kDefaultModelName, {}), full.substr(0, full.size() / 2));

  const testing::CapturedLog log;
  auto r = Make();  // Starts with them in the store.
  EXPECT_EQ(r->List().size(), 1u);
  EXPECT_EQ((*r->Default())->version.version, 1);
  EXPECT_NE(log.text().find("parameters, more than the 16777216 allowed"), std::string::npos)
      << log.text();
  EXPECT_NE(log.text().find("truncated"), std::string::npos) << log.text();
  // A poll neither reads them again nor logs them again.
  const std::string before = log.text();
  const std::int64_t read = r->versions_read();
  EXPECT_EQ(r->Refresh(), 0);
  EXPECT_EQ(r->versions_read(), read);
  EXPECT_EQ(log.text(), before);
}

TEST_F(ModelRegistryTest, APollReadsOnlyNewOrChangedVersions) {
  auto r = Make();
  EXPECT_EQ(r->versions_read(), 1);
  for (int i = 0; i < 3; ++i) r->Refresh();
  EXPECT_EQ(r->versions_read(), 1);
  const ModelVersion v = Publish(kDefaultModelName, {});
  EXPECT_EQ(r->Refresh(), 1);
  EXPECT_EQ(r->versions_read(), 2);
  // A published version whose files change is read again, and dropped when it no longer
  // holds.
  {
    std::fstream f(v.dir + "/" + ModelStore::kWeightsFile,
                   std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(200);
    f.put('\x5a');
  }
  std::filesystem::last_write_time(
      v.dir + "/" + ModelStore::kWeightsFile,
      std::filesystem::last_write_time(v.dir + "/" + ModelStore::kWeightsFile) +
          std::chrono::seconds(1));
  EXPECT_EQ(r->Refresh(), 0);
  EXPECT_EQ(r->versions_read(), 3);
  EXPECT_TRUE(absl::IsNotFound(r->Get(kDefaultModelName, 2).status()));
}

TEST_F(ModelRegistryTest, PollingPicksUpNewVersionsAndCallsBack) {
  ModelRegistry::Options o;
  o.store_dir = store_dir_;
  o.poll_seconds = 0.05;
  std::atomic<int> changes{0};
  o.on_change = [&changes] { ++changes; };
  auto r = *ModelRegistry::Create(o);
  Publish(kDefaultModelName, {});
  for (int i = 0; i < 200 && r->List().size() < 2; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_EQ(r->List().size(), 2u);
  EXPECT_GE(changes.load(), 1);
}

TEST_F(ModelRegistryTest, EmptyStoreIsAllowedButAMissingOneIsNot) {
  std::filesystem::create_directories(dir_.path() / "empty");
  ModelRegistry::Options o;
  o.store_dir = (dir_.path() / "empty").string();
  o.poll_seconds = 0;
  absl::StatusOr<std::unique_ptr<ModelRegistry>> r = ModelRegistry::Create(o);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE((*r)->empty());
  o.store_dir = (dir_.path() / "missing").string();
  EXPECT_TRUE(absl::IsNotFound(ModelRegistry::Create(o).status()));
}

}  // namespace
}  // namespace radsearch::planner
