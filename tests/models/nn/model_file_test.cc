#include "models/nn/model_file.h"

#include <gtest/gtest.h>

#include <cstring>

#include "models/nn/binary_io.h"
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

NetworkSpec WindowSpec() {
  NetworkSpec s;
  s.view = InputView::kDetectorWindow;
  s.input_channels = NetworkSpec::kDetectorWindowPlanes;
  s.input_width = s.input_height = 16;
  s.window_cell = 4;
  s.convs = {{8, Activation::kRelu, true}, {8, Activation::kRelu, true}};
  s.dense = {{16, Activation::kRelu}};
  return s;
}

std::uint32_t VersionOf(const std::string& bytes) {
  std::uint32_t v = 0;
  std::memcpy(&v, bytes.data() + 4, 4);
  return v;
}

TEST_F(ModelFileTest, ADetectorWindowModelRoundTripsAsVersion2) {
  QNetwork net = *QNetwork::Create(WindowSpec());
  net.Init(7);
  const std::string bytes = SerializeModel(net);
  EXPECT_EQ(VersionOf(bytes), 2u);
  absl::StatusOr<QNetwork> back = ParseModel(bytes, "w.rsqn");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->spec(), net.spec());
  EXPECT_EQ(back->spec().view, InputView::kDetectorWindow);
  EXPECT_EQ(back->spec().window_cell, 4);
  EXPECT_EQ(back->spec().max_area_width(), 64);
  // With the move feature's weight, the last parameter.
  NetworkSpec with = WindowSpec();
  with.move_features = 1;
  QNetwork f = *QNetwork::Create(with);
  f.Init(7);
  EXPECT_EQ(f.param_count(), net.param_count() + 1);
  EXPECT_EQ(f.MoveFeatureWeight(), QNetwork::kInitialMoveFeatureWeight);
  f.params().back() = -1.25f;
  absl::StatusOr<QNetwork> fb = ParseModel(SerializeModel(f), "f.rsqn");
  ASSERT_TRUE(fb.ok()) << fb.status();
  EXPECT_EQ(fb->spec().move_features, 1);
  EXPECT_EQ(fb->MoveFeatureWeight(), -1.25f);
  EXPECT_EQ(SerializeModel(*back), bytes);
  // A whole-area model is still written as version 1, which older releases read.
  EXPECT_EQ(VersionOf(SerializeModel(net_)), 1u);
}

TEST_F(ModelFileTest, AVersion2FileWithAnUnknownViewIsRefused) {
  QNetwork net = *QNetwork::Create(WindowSpec());
  ByteWriter w;
  WriteModelHeader(net.spec(), &w);
  std::string header = w.data();
  std::uint32_t view = 7;
  std::memcpy(header.data() + header.size() - 12, &view, 4);  // view, cell, move features
  ByteWriter file;
  file.Raw(header.data(), header.size());
  file.Floats(net.params());
  file.U64(Checksum64(file.data()));
  const absl::StatusOr<QNetwork> m = ParseModel(file.data(), "v.rsqn");
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.status().message().find("unknown input view"), std::string::npos) << m.status();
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

// A file with a valid checksum whose header describes `spec` and claims `count` parameters,
// none of which follow.
std::string CraftedHeader(const NetworkSpec& spec, std::uint64_t count) {
  ByteWriter w;
  WriteModelHeader(spec, &w);
  w.U64(count);
  w.U64(Checksum64(w.data()));
  return w.data();
}

TEST_F(ModelFileTest, AHugeArchitectureIsRefusedBeforeAnythingIsAllocated) {
  // 64 layers of 1024 filters on a 130 x 130 x 64 input, then 4096 units: about 70 billion
  // parameters, more than an int counts.
  NetworkSpec huge;
  huge.input_channels = 64;
  huge.input_height = huge.input_width = 130;
  huge.convs.assign(64, {1024, Activation::kRelu, false});
  huge.dense = {{4096, Activation::kRelu}};
  EXPECT_GT(huge.ParamCount(), std::int64_t{1} << 31);
  for (std::uint64_t claimed : {static_cast<std::uint64_t>(huge.ParamCount()), std::uint64_t{7}}) {
    absl::StatusOr<QNetwork> m = ParseModel(CraftedHeader(huge, claimed), "crafted.rsqn");
    ASSERT_FALSE(m.ok());
    EXPECT_EQ(m.status().code(), absl::StatusCode::kDataLoss);
    EXPECT_NE(m.status().message().find("parameters, more than the 16777216 allowed"),
              std::string::npos)
        << m.status();
  }
  // A spec within bounds whose header claims parameters the file does not hold.
  NetworkSpec wide;
  wide.dense = {{2048, Activation::kRelu}};
  wide.input_height = wide.input_width = 32;
  ASSERT_TRUE(wide.Validate().ok()) << wide.Validate();
  absl::StatusOr<QNetwork> m = ParseModel(CraftedHeader(wide, wide.ParamCount()), "wide.rsqn");
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.status().message().find("truncated in the parameters"), std::string::npos)
      << m.status();
}

TEST_F(ModelFileTest, TheSpecCountsTheParametersTheNetworkHas) {
  EXPECT_EQ(NetworkSpec().ParamCount(), net_.param_count());
  NetworkSpec big;
  big.input_height = big.input_width = 66;
  big.convs = {{32, Activation::kRelu, true}, {64, Activation::kRelu, true}};
  EXPECT_EQ(big.ParamCount(), QNetwork::Create(big)->param_count());
  EXPECT_EQ(big.LargestLayerOutput(), 66 * 66 * 32);
}

}  // namespace
}  // namespace radsearch::nn
