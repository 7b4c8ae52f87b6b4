#include "models/nn/q_network.h"

#include <gtest/gtest.h>

#include <random>

namespace radsearch::nn {
namespace {

TEST(QNetworkTest, AuthorsNetworkShapeAndParameterCount) {
  absl::StatusOr<QNetwork> net = QNetwork::Create(NetworkSpec());
  ASSERT_TRUE(net.ok());
  // conv 27*8+8, conv 72*16+16, dense 576*16+16, 16*8+8, 8*4+4.
  EXPECT_EQ(net->param_count(), 224 + 1168 + 9232 + 136 + 36);
  EXPECT_EQ(net->input_size(), 432);
  EXPECT_EQ(net->num_actions(), 4);
}

TEST(QNetworkTest, BatchedForwardMatchesSingleForward) {
  QNetwork net = *QNetwork::Create(NetworkSpec());
  net.Init(3);
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<float> in(5 * 432);
  for (float& v : in) v = u(rng);
  QNetwork::Workspace batch_ws;
  QNetwork::Workspace one_ws;
  const std::vector<float> batched(net.Forward(in.data(), 5, &batch_ws),
                                   net.Forward(in.data(), 5, &batch_ws) + 20);
  for (int s = 0; s < 5; ++s) {
    const float* q = net.Forward(in.data() + s * 432, 1, &one_ws);
    for (int a = 0; a < 4; ++a) EXPECT_NEAR(batched[s * 4 + a], q[a], 1e-5) << s << " " << a;
  }
}

// The whole network's gradient against finite differences of L = sum(q .* r), in double
// precision through a small float network (few parameters, so every one is checked).
TEST(QNetworkTest, WholeNetworkGradientMatchesFiniteDifferences) {
  NetworkSpec spec;
  spec.input_height = 6;
  spec.input_width = 6;
  spec.convs = {{3, Activation::kRelu, true}, {4, Activation::kRelu, false}};
  spec.dense = {{5, Activation::kSigmoid}, {3, Activation::kSigmoid}};
  QNetwork net = *QNetwork::Create(spec);
  net.Init(7);
  for (float& p : net.params()) p += 0.05f;  // Move biases off zero.
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  const int kBatch = 2;
  std::vector<float> in(kBatch * net.input_size()), r(kBatch * 4);
  for (float& v : in) v = u(rng);
  for (float& v : r) v = u(rng);
  QNetwork::Workspace ws;
  auto loss = [&]() {
    const float* q = net.Forward(in.data(), kBatch, &ws);
    double l = 0.0;
    for (int i = 0; i < kBatch * 4; ++i) l += double(q[i]) * r[i];
    return l;
  };
  loss();
  std::vector<float> grads(net.param_count(), 0.0f);
  net.Backward(r.data(), &ws, grads.data());
  const float h = 1e-2f;
  for (int i = 0; i < net.param_count(); ++i) {
    const float keep = net.params()[i];
    net.params()[i] = keep + h;
    const double up = loss();
    net.params()[i] = keep - h;
    const double down = loss();
    net.params()[i] = keep;
    const double numeric = (up - down) / (2 * h);
    ASSERT_NEAR(grads[i], numeric, 2e-2 * std::max(1.0, std::abs(numeric))) << "param " << i;
  }
}

TEST(QNetworkTest, L2CoversDenseWeightsOnly) {
  QNetwork net = *QNetwork::Create(NetworkSpec());
  std::fill(net.params().begin(), net.params().end(), 1.0f);
  EXPECT_DOUBLE_EQ(net.L2Loss(), 0.5 * (576 * 16 + 16 * 8 + 8 * 4));
  std::vector<float> g(net.param_count(), 0.0f);
  net.AddL2Gradient(0.1f, g.data());
  EXPECT_FLOAT_EQ(g[0], 0.0f);           // First conv weight.
  EXPECT_FLOAT_EQ(g[224 + 1168], 0.1f);  // First dense weight.
}

TEST(QNetworkTest, CopiesShareLayersButNotParameters) {
  QNetwork a = *QNetwork::Create(NetworkSpec());
  a.Init(1);
  QNetwork b = a;
  b.params()[0] += 1.0f;
  EXPECT_NE(a.params()[0], b.params()[0]);
}

}  // namespace
}  // namespace radsearch::nn
