#include "models/nn/model_file.h"

#include <gtest/gtest.h>

#include <cstring>

#include "tests/support/scratch_dir.h"

namespace radsearch::nn {
namespace {

class ModelFileTest : public ::testing::Test {
 protected:
  void SetUp() override { net_.Init(5); }
  radsearch::testing::ScratchDir scratch_;
  QNetwork net_ = *QNetwork::Create(NetworkSpec());
};

TEST_F(ModelFileTest, RoundTripIsBitIdentical) {
  const std::string path = (scratch_.path() / "m.rsqn").string();
  ASSERT_TRUE(SaveModel(net_, path).ok());
  absl::StatusOr<QNetwork> back = LoadModel(path);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->spec(), net_.spec());
  ASSERT_EQ(back->params().size(), net_.params().size());
  EXPECT_EQ(std::memcmp(back->params().data(), net_.params().data(), net_.params().size() * 4), 0);
  EXPECT_EQ(SerializeModel(*back), SerializeModel(net_));
}

TEST_F(ModelFileTest, RefusesCorruptOrTruncatedFiles) {
  const std::string good = SerializeModel(net_);
  struct Case {
    std::string bytes;
    std::string want;
  };
  std::string flipped = good;
  flipped[good.size() / 2] ^= 0x40;
  std::string version = good;
  version[4] = 9;
  std::string magic = good;
  magic[0] = 'X';
  const Case kCases[] = {
      {good.substr(0, good.size() - 3), "truncated"},
      {good.substr(0, 100), "truncated"},
      {good.substr(0, 6), "truncated"},
      {flipped, "checksum"},
      {version, "version 9"},
      {magic, "magic"},
      {good + "xx", "unexpected bytes"},
  };
  for (const Case& c : kCases) {
    absl::StatusOr<QNetwork> m = ParseModel(c.bytes, "test.rsqn");
    ASSERT_FALSE(m.ok()) << c.want;
    EXPECT_EQ(m.status().code(), absl::StatusCode::kDataLoss);
    EXPECT_NE(m.status().message().find(c.want), std::string::npos) << m.status();
    EXPECT_NE(m.status().message().find("test.rsqn"), std::string::npos);
  }
  EXPECT_EQ(LoadModel((scratch_.path() / "missing").string()).status().code(),
            absl::StatusCode::kNotFound);
}

}  // namespace
}  // namespace radsearch::nn
